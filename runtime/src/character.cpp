#include "sweepskin/character.h"

#include <cstdint>

#include "sweepskin/clip.h"
#include "sweepskin/internal/sweep_rig.h"
#include "vertex_stream.h"

namespace sweepskin {
namespace {

// Calls f(instance, primitive, first, count) for the part of each primitive inside the character's
// vertices [first, first + count), in order, with its index among the scene's primitives.
template <typename F>
bool for_each_part(const Scene& scene, size_t first, size_t count, F&& f) {
    size_t start = 0, index = 0;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p, ++index) {
            const size_t n = mesh.primitives[p].positions.size();
            const size_t begin = std::max(first, start), end = std::min(first + count, start + n);
            if (begin < end && !f(i, p, index, begin - start, end - begin)) return false;
            start += n;
        }
    }
    return true;
}

// Whether vertices [first, first + count) of a primitive laid out as `o` write every float
// aligned and inside `size` bytes (the buffer's own alignment checked by the caller).
bool fits(const OutputPrimitive& o, size_t first, size_t count, size_t size) {
    const size_t last = first + count - 1;
    const auto inside = [&](size_t attribute) {
        constexpr size_t kFloat3 = 3 * sizeof(float);
        // offset + last * stride + attribute + 12 <= size, without overflow.
        if (attribute % 4 != 0 || o.offset > size || attribute > size - o.offset ||
            size - o.offset - attribute < kFloat3)
            return false;
        return o.stride == 0 ? last == 0
                             : last <= (size - o.offset - attribute - kFloat3) / o.stride;
    };
    return o.stride % 4 == 0 && o.offset % 4 == 0 && inside(o.position) &&
           (o.normal == kNoAttribute || inside(o.normal)) &&
           (o.tangent == kNoAttribute ||
            (o.normal != kNoAttribute && inside(o.tangent) && inside(o.tangent + 4)));
}

// The stream of one attribute of a primitive laid out as `o` in `size` bytes at `output` (after
// fits()), its size what lies from its first vertex on.
VertexOutput stream(void* output, size_t size, const OutputPrimitive& o, size_t attribute) {
    if (attribute == kNoAttribute) return {nullptr, o.stride};
    return {reinterpret_cast<float*>(static_cast<char*>(output) + o.offset + attribute), o.stride,
            size - o.offset - attribute};
}
detail::VertexOutputs streams(void* output, size_t size, const OutputPrimitive& o) {
    return {stream(output, size, o, o.position), stream(output, size, o, o.normal),
            stream(output, size, o, o.tangent)};
}

SweepJob sweep_job(const Character& c, const SweepState* frame, size_t instance, size_t primitive,
                   size_t first, size_t count, void* output, size_t size,
                   const OutputPrimitive& o) {
    SweepJob job;
    job.asset = c.asset, job.rig = c.rig.get(), job.pose = &c.pose, job.state = frame;
    job.instance = instance, job.primitive = primitive, job.first = first, job.count = count;
    const detail::VertexOutputs out = streams(output, size, o);
    job.out_positions = out.positions, job.out_normals = out.normals;
    job.out_tangents = out.tangents;
    return job;
}

}  // namespace

bool make_character(const SweepAsset& asset, std::shared_ptr<const SweepRig> rig, Deformer deformer,
                    Character* out, std::string* error) {
    if (deformer == Deformer::sweep && !rig) {
        *error = "the sweep deformer needs the asset's rig (make_sweep_rig)";
        return false;
    }
    Character c;
    c.asset = &asset;
    c.rig = std::move(rig);
    c.deformer = deformer;
    c.pose = make_pose(asset.scene);
    c.shape = make_sweep_shape(asset);
    *out = std::move(c);
    return true;
}

bool set_deformer(Character& character, Deformer deformer) {
    if (deformer == Deformer::sweep && !character.rig) return false;
    character.deformer = deformer;
    return true;
}

void pose_clip(Character& character, int32_t clip, float time) {
    const Scene& scene = character.asset->scene;
    set_rest_pose(scene, character.pose);
    if (clip >= 0 && size_t(clip) < scene.clips.size())
        sample(scene.clips[size_t(clip)], time, character.pose.locals, character.pose.weights);
}

bool update_character(Character& character, SweepState* frame) {
    const SweepAsset& asset = *character.asset;
    character.pose.dual_quaternions = character.deformer == Deformer::dqs;
    update_matrices(asset.scene, character.pose);
    if (character.deformer != Deformer::sweep) return true;
    if (!character.rig || !frame) return false;
    update_sweep(asset, *character.rig, character.pose, character.shape, *frame);
    return true;
}

std::vector<OutputPrimitive> interleaved_layout(const Scene& scene, size_t stride, size_t position,
                                                size_t normal, size_t tangent) {
    std::vector<OutputPrimitive> out;
    size_t offset = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives) {
            out.push_back({offset, stride, position, normal, tangent});
            offset += prim.positions.size() * stride;
        }
    return out;
}

std::vector<OutputPrimitive> planar_layout(const Scene& scene) {
    constexpr size_t kFloat3 = 3 * sizeof(float);
    std::vector<OutputPrimitive> out = interleaved_layout(scene, kFloat3, 0, 0);
    for (OutputPrimitive& o : out) o.normal = vertex_count(scene) * kFloat3;
    return out;
}

bool CharacterJob::validate() const {
    // An empty range writes nothing, so it needs no buffer (a character without vertices).
    if (!character || !character->asset || (!output && count > 0) ||
        reinterpret_cast<uintptr_t>(output) % alignof(float) != 0)
        return false;
    const Character& c = *character;
    const Scene& scene = c.asset->scene;
    if (c.pose.models.size() != scene.skeleton.size() ||
        (c.deformer == Deformer::dqs && !c.pose.dual_quaternions) ||
        (c.deformer == Deformer::sweep && (!c.rig || !frame)))
        return false;
    size_t primitives = 0, vertices = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& prim : scene.meshes[inst.mesh].primitives)
            ++primitives, vertices += prim.positions.size();
    if (layout.size != primitives || first > vertices || count > vertices - first) return false;
    return for_each_part(
        scene, first, count, [&](size_t i, size_t p, size_t index, size_t begin, size_t n) {
            return fits(layout[index], begin, n, output_size) &&
                   (c.deformer != Deformer::sweep ||
                    sweep_job(c, frame, i, p, begin, n, output, output_size, layout[index])
                        .validate());
        });
}

bool CharacterJob::run() const {
    if (!validate()) return false;
    const Character& c = *character;
    const Scene& scene = c.asset->scene;
    return for_each_part(
        scene, first, count, [&](size_t i, size_t p, size_t index, size_t begin, size_t n) {
            const OutputPrimitive& o = layout[index];
            if (c.deformer == Deformer::sweep)
                return sweep_job(c, frame, i, p, begin, n, output, output_size, o).run();
            return detail::deform_range(scene, c.pose, c.deformer, i, p, begin, n,
                                        streams(output, output_size, o));
        });
}

bool deform_character(const Character& character, const SweepState* frame,
                      Span<const OutputPrimitive> layout, void* output, size_t output_size) {
    CharacterJob job;
    job.character = &character, job.frame = frame;
    job.count = character.asset ? vertex_count(character.asset->scene) : 0;
    job.layout = layout, job.output = output, job.output_size = output_size;
    return job.run();
}

}  // namespace sweepskin
