#include "sweepskin/dual_quaternion_skinning.h"

#include "vertex_stream.h"

#include <cmath>

#include <glm/geometric.hpp>
#include <glm/matrix.hpp>

namespace sweepskin {
namespace {

using detail::load;
using detail::load_tangent;
using detail::store;
using detail::store_tangent;

// Normal transform of the blended scale/shear, as SkinningJob does it (unnormalized: the
// rotation that follows keeps lengths).
inline glm::vec3 transform_normal(const glm::mat3& m, const glm::vec3& n) {
    return detail::cofactor_normal(m, n);
}

// Rigid joints, the common case, are a rotation already (to float rounding) and need no
// decomposition.
bool is_rotation(const glm::mat3& m) {
    const glm::mat3 gram = glm::transpose(m) * m;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (!(std::abs(gram[c][r] - (c == r ? 1.0f : 0.0f)) <= 1e-5f)) return false;
    return glm::determinant(m) > 0.0f;
}

double frobenius(const glm::dmat3& m) {
    return std::sqrt(glm::dot(m[0], m[0]) + glm::dot(m[1], m[1]) + glm::dot(m[2], m[2]));
}

// Orthogonal factor Q of the polar decomposition m = Q * P of a nonsingular m, by Higham's
// scaled Newton iteration X <- (g X + (g X)^-T) / 2, g = sqrt(|X^-1|_F / |X|_F) (Higham 1986,
// "Computing the polar decomposition -- with applications"). It converges quadratically, in a
// handful of steps for the scales of real rigs.
glm::dmat3 orthogonal_polar_factor(glm::dmat3 x) {
    for (int step = 0; step < 32; ++step) {
        const glm::dmat3 inverse_transpose = glm::transpose(glm::inverse(x));
        const double g = std::sqrt(frobenius(inverse_transpose) / frobenius(x));
        const glm::dmat3 next = 0.5 * (g * x + inverse_transpose / g);
        const double change = frobenius(next - x);
        x = next;
        if (change <= 1e-10) break;
    }
    return x;
}

// A blended dual quaternion real + eps * dual, normalized, applied after the blended
// scale/shear s. The blend is unit only up to the normalization by |real| (the paper's
// approximate blending); its dual part need not be orthogonal to the real part, which the
// translation t = 2 * vec(dual * conj(real)) ignores by construction.
struct Blend {
    glm::quat real{0.0f, 0.0f, 0.0f, 0.0f};
    glm::quat dual{0.0f, 0.0f, 0.0f, 0.0f};
    glm::mat3 scale_shear{0.0f};

    void add(const DualQuaternion& q, float weight, bool flip) {
        const float signed_weight = flip ? -weight : weight;
        real += q.real * signed_weight;
        dual += q.dual * signed_weight;
        scale_shear += q.scale_shear * weight;
    }

    // Skins vertex v of the job's streams. All-zero weights put the vertex at the origin, as an
    // all-zero LBS matrix does.
    void apply(const DualQuaternionSkinningJob& job, size_t v, bool normals, bool tangents) const {
        const float len2 = glm::dot(real, real);
        const float inv = len2 > 0.0f ? 1.0f / std::sqrt(len2) : 0.0f;
        const glm::vec3 r(real.x * inv, real.y * inv, real.z * inv);
        const float rw = len2 > 0.0f ? real.w * inv : 1.0f;
        const glm::vec3 d(dual.x * inv, dual.y * inv, dual.z * inv);
        const float dw = dual.w * inv;
        const glm::vec3 t = 2.0f * (rw * d - dw * r + glm::cross(r, d));
        // Rotation by the unit quaternion (rw, r): x + 2 r x (r x x + rw x).
        const auto rotate = [&](const glm::vec3& x) {
            return x + 2.0f * glm::cross(r, glm::cross(r, x) + rw * x);
        };
        // Normal and tangent first: they may be read in place.
        const glm::vec3 n = normals ? load(job.in_normals, v) : glm::vec3(0.0f);
        const glm::vec4 tangent = tangents ? load_tangent(job.in_tangents, v) : glm::vec4(0.0f);
        store(job.out_positions, v, rotate(scale_shear * load(job.in_positions, v)) + t);
        if (!normals) return;
        const glm::vec3 m = rotate(transform_normal(scale_shear, n));
        const float m2 = glm::dot(m, m);
        store(job.out_normals, v, m2 > 0.0f ? m / std::sqrt(m2) : n);
        if (!tangents) return;
        const glm::vec4 sheared = detail::transform_tangent(scale_shear, tangent);
        store_tangent(job.out_tangents, v, glm::vec4(rotate(glm::vec3(sheared)), sheared.w));
    }
};

}  // namespace

bool to_dual_quaternions(Span<const glm::mat4> matrices, Span<DualQuaternion> out) {
    if (out.size < matrices.size) return false;
    for (size_t i = 0; i < matrices.size; ++i) {
        const glm::mat4& m = matrices[i];
        const glm::mat3 m3(m);
        glm::mat3 rotation(1.0f);
        if (is_rotation(m3)) {
            rotation = m3;
        } else {
            const glm::dmat3 d3(m3);
            const double det = glm::determinant(d3);
            const double scale = frobenius(d3) / std::sqrt(3.0);
            // Singular (or not finite): no rotation can be told apart, so S carries all of M3.
            if (std::abs(det) > 1e-9 * scale * scale * scale) {
                const glm::dmat3 q = orthogonal_polar_factor(d3);
                // A mirroring M3 has an improper Q; -Q is a rotation (3x3), S takes the mirror.
                rotation = glm::mat3(det < 0.0 ? -q : q);
            }
        }
        DualQuaternion& q = out[i];
        q.real = glm::normalize(glm::quat_cast(rotation));
        q.dual = 0.5f * glm::quat(0.0f, m[3].x, m[3].y, m[3].z) * q.real;
        // From the quaternion's own (exactly orthogonal) matrix, so that R * S gives back M3.
        q.scale_shear = glm::transpose(glm::mat3_cast(q.real)) * m3;
    }
    return true;
}

bool DualQuaternionSkinningJob::validate() const {
    if (influences > 8 || joint_dual_quaternions.empty()) return false;
    if (vertex_count == 0) return true;
    if (!detail::streams_hold(*this, vertex_count)) return false;
    if (influences == 0) return true;
    const size_t n = vertex_count * influences;
    if (joint_indices.size < n || joint_weights.size < n) return false;
    for (size_t i = 0; i < n; ++i)
        if (joint_indices[i] >= joint_dual_quaternions.size) return false;
    return true;
}

bool DualQuaternionSkinningJob::run() const {
    if (!validate()) return false;
    const bool normals = in_normals.data != nullptr, tangents = in_tangents.data != nullptr;
    if (influences == 0) {
        Blend rigid;
        rigid.add(joint_dual_quaternions[0], 1.0f, false);
        for (size_t v = 0; v < vertex_count; ++v) rigid.apply(*this, v, normals, tangents);
        return true;
    }
    for (size_t v = 0; v < vertex_count; ++v) {
        const uint16_t* j = joint_indices.data + v * influences;
        const float* w = joint_weights.data + v * influences;
        // The hemisphere is that of the heaviest influence rather than the first: a zero-weight
        // first influence (padding) can sit between two nearby rotations and split them.
        uint32_t pivot = 0;
        for (uint32_t k = 1; k < influences; ++k)
            if (w[k] > w[pivot]) pivot = k;
        const glm::quat& reference = joint_dual_quaternions[j[pivot]].real;
        Blend blend;
        for (uint32_t k = 0; k < influences; ++k) {
            const DualQuaternion& q = joint_dual_quaternions[j[k]];
            blend.add(q, w[k], glm::dot(q.real, reference) < 0.0f);
        }
        blend.apply(*this, v, normals, tangents);
    }
    return true;
}

}  // namespace sweepskin
