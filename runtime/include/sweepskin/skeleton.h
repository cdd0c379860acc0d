// The node hierarchy of a character: every node of the source scene in parent-first order, so
// one forward pass computes model-space matrices. Joints of a skin are nodes of this hierarchy.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <glm/mat4x4.hpp>

#include "sweepskin/export.h"
#include "sweepskin/span.h"
#include "sweepskin/transform.h"

namespace sweepskin {

struct SWEEPSKIN_RUNTIME_API Skeleton {
    std::vector<int32_t> parents;    // parents[i] < i, or -1 for a root
    std::vector<std::string> names;  // may be empty strings; not necessarily unique
    std::vector<Transform> rest;     // the stored local pose of each node (not the bind pose)

    size_t size() const { return parents.size(); }
    // Index of the first node with this name, or -1.
    int32_t find(std::string_view name) const;
    // True when parents are ordered and all three arrays have one entry per node.
    bool valid() const;
};

// models[i] = models[parents[i]] * to_matrix(locals[i]) (roots: root * locals[i]).
// Contract: locals.size == models.size == skeleton.size(). Returns false otherwise.
// No allocation; safe to call concurrently on distinct outputs.
SWEEPSKIN_RUNTIME_API bool local_to_model(const Skeleton& skeleton, Span<const Transform> locals,
                                          Span<glm::mat4> models,
                                          const glm::mat4& root = glm::mat4(1.0f));

}  // namespace sweepskin
