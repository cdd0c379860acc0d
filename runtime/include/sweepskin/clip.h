// Skeletal animation clips with glTF 2.0 sampling semantics (step, linear with short-path slerp,
// cubic Hermite spline), sampled into local transforms and morph weights.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/span.h"
#include "sweepskin/transform.h"

namespace sweepskin {

enum class Interpolation : uint8_t { step, linear, cubic_spline };
enum class ChannelPath : uint8_t { translation, rotation, scale, weights };

struct Channel {
    int32_t node = -1;  // skeleton node animated
    ChannelPath path = ChannelPath::translation;
    Interpolation interpolation = Interpolation::linear;
    // Components per key: 3 (translation, scale), 4 (rotation, x y z w), or the morph target count.
    uint32_t components = 3;
    // For path == weights: first index of the node's morph weights in the flat weight array.
    uint32_t weights_offset = 0;
    std::vector<float> times;  // strictly increasing, seconds
    // times.size() * components floats; for cubic_spline three times that, per key in the
    // order in-tangent, value, out-tangent (as glTF stores them).
    std::vector<float> values;
};

struct Clip {
    std::string name;
    float start = 0.0f;     // first key time of any channel
    float duration = 0.0f;  // last key time minus start
    std::vector<Channel> channels;
};

// Writes the clip's value at `time` (seconds, clamped to each channel's keys) into the locals
// and morph weights it animates; entries it does not animate are left as they are.
// Contract: every channel's node < locals.size and its weights fit in `weights`; channels that
// do not are skipped. No allocation, thread-safe on distinct outputs.
SWEEPSKIN_RUNTIME_API void sample(const Clip& clip, float time, Span<Transform> locals,
                                  Span<float> weights);

}  // namespace sweepskin
