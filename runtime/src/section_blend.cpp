// The sweep's vertex kernels (Hyun et al. §4.6): each limb vertex moves with the two posed
// cross-sections around its rest plane, as in skinning with two influences (the SoA layout of
// skinning.cpp, simd.h), and its normal goes through the cofactor of the blended frame with the
// stretch across the planes in its third column (DESIGN §5: normals of the deformed surface).
// In the seam bands the result is blended into the skinning about the ellipse's center.
#include "section_blend.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "simd.h"
#include "vertex_stream.h"

namespace sweepskin::detail {
namespace {

constexpr float kMinStretch = 1e-4f;  // a point behind the hinge line has no stretch to speak of

constexpr int kRows = 5;  // of four floats in a SectionTransform
static_assert(sizeof(SectionTransform) == 4 * kRows * sizeof(float) &&
                  sizeof(SweepRig::BoundVertex) == 32,
              "the kernels read sections as rows and vertices as two rows of four floats");

}  // namespace

SectionTransform interpolate_section(const SectionTransform* table,
                                     const SweepRig::BoundVertex& v) {
    const float* a = &table[v.section & ~SweepRig::kLowerBone].x.x;
    const float* b = a + 4 * kRows;
    float r[4 * kRows];
    for (int i = 0; i < 4 * kRows; ++i) r[i] = a[i] + v.weight * (b[i] - a[i]);
    SectionTransform t;
    std::memcpy(&t, r, sizeof(t));
    return t;
}

glm::vec3 point_on(const SectionTransform& t, const SweepRig::BoundVertex& v, bool* pressed) {
    bool unused;
    if (!pressed) pressed = &unused;
    const float stretch =
        std::max(t.stretch0 + t.stretch_x * v.q[0] + t.stretch_y * v.q[1], kMinStretch);
    const glm::vec3 p = t.origin + v.q[0] * t.x + v.q[1] * t.y + (v.q[2] * stretch) * t.normal;
    const float side = v.section & SweepRig::kLowerBone ? -1.0f : 1.0f;
    const glm::vec3 n = side * glm::vec3(t.contact);
    const float depth = side * (glm::dot(glm::vec3(t.contact), p) + t.contact.w);
    const float n2 = glm::dot(n, n);
    *pressed = depth > 0.0f && n2 > 0.0f;
    return *pressed ? p - (depth / n2 + t.contact_gap / std::sqrt(n2)) * n : p;
}

namespace {

glm::vec3 unit_or(const glm::vec3& a, float floor, const glm::vec3& otherwise) {
    const float len = glm::length(a);
    return len > floor ? a / len : otherwise;
}

}  // namespace

void blend_section(const SectionTransform& t, const SweepRig::BoundVertex& v, glm::vec3* p,
                   glm::vec3* n) {
    const float stretch =
        std::max(t.stretch0 + t.stretch_x * v.q[0] + t.stretch_y * v.q[1], kMinStretch);
    const glm::vec3 across = stretch * t.normal;
    bool pressed;
    *p = point_on(t, v, &pressed);
    const glm::vec3 rest(v.normal[0], v.normal[1], v.normal[2]);
    *n = unit_or(cofactor_normal(glm::mat3(t.x, t.y, across), rest), 0.0f, rest);
    const float side = v.section & SweepRig::kLowerBone ? -1.0f : 1.0f;
    if (pressed) *n = unit_or(side * glm::vec3(t.contact), 0.0f, *n);
}

#if defined(__SSE2__)

namespace {

inline __m128 dot(const Soa3& a, const Soa3& b) {
    return madd(a.z, b.z, madd(a.y, b.y, _mm_mul_ps(a.x, b.x)));
}
inline Soa3 scaled(const Soa3& a, __m128 s) {
    return {_mm_mul_ps(a.x, s), _mm_mul_ps(a.y, s), _mm_mul_ps(a.z, s)};
}
inline Soa3 plus(const Soa3& a, const Soa3& b) {
    return {_mm_add_ps(a.x, b.x), _mm_add_ps(a.y, b.y), _mm_add_ps(a.z, b.z)};
}
inline Soa3 minus(const Soa3& a, const Soa3& b) {
    return {_mm_sub_ps(a.x, b.x), _mm_sub_ps(a.y, b.y), _mm_sub_ps(a.z, b.z)};
}
inline __m128 lerp(__m128 a, __m128 b, __m128 w) {
    return madd(w, _mm_sub_ps(b, a), a);
}
inline Soa3 lerp(const Soa3& a, const Soa3& b, __m128 w) {
    return {lerp(a.x, b.x, w), lerp(a.y, b.y, w), lerp(a.z, b.z, w)};
}
// a / |a| where |a| > floor, else `otherwise`.
inline Soa3 unit_or(const Soa3& a, float floor, const Soa3& otherwise) {
    const __m128 len = _mm_sqrt_ps(dot(a, a));
    const __m128 ok = _mm_cmpgt_ps(len, _mm_set1_ps(floor));
    const Soa3 u = scaled(a, _mm_div_ps(_mm_set1_ps(1.0f), _mm_max_ps(len, _mm_set1_ps(floor))));
    const auto pick = [ok](__m128 x, __m128 y) {
        return _mm_or_ps(_mm_and_ps(ok, x), _mm_andnot_ps(ok, y));
    };
    return {pick(u.x, otherwise.x), pick(u.y, otherwise.y), pick(u.z, otherwise.z)};
}

// Four vertices' interpolated sections and their posed positions and normals, one per lane.
struct Lanes {
    Soa3 x, y, normal, origin;
    Soa3 p, n;
};

// Four bound vertices, one per lane (BoundBlock's lanes).
struct Bound4 {
    Soa3 q;
    __m128 weight;
    Soa3 normal;
    __m128 bits;  // the sections' bits (kLowerBone: the sign bit)
    const uint32_t* section;
};

inline Bound4 bound4(const SweepRig::BoundBlock& b) {
    return {{_mm_load_ps(b.q[0]), _mm_load_ps(b.q[1]), _mm_load_ps(b.q[2])},
            _mm_load_ps(b.weight),
            {_mm_load_ps(b.normal[0]), _mm_load_ps(b.normal[1]), _mm_load_ps(b.normal[2])},
            _mm_load_ps(reinterpret_cast<const float*>(b.section)),
            b.section};
}

inline Lanes blend4(const SectionTransform* table, const Bound4& v) {
    // rows[r][c]: element c of row r (x.xyz, stretch0; y.xyz, stretch_x; normal.xyz, stretch_y;
    // origin.xyz, contact_gap) of the four lanes' sections.
    __m128 rows[4][4];
    const uint32_t* bits = v.section;
    const uint32_t section = bits[0] & ~SweepRig::kLowerBone;
    if (((bits[1] ^ section) | (bits[2] ^ section) | (bits[3] ^ section)) << 1 == 0) {
        // One pair of sections for all four (the common case: a ring of vertices): each element
        // broadcast instead of four rows transposed, the same arithmetic per lane.
        const float* a = &table[section].x.x;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) {
                const __m128 ea = _mm_set1_ps(a[4 * r + c]);
                const __m128 eb = _mm_set1_ps(a[4 * (kRows + r) + c]);
                rows[r][c] = madd(v.weight, _mm_sub_ps(eb, ea), ea);
            }
    } else {
        alignas(16) float w[4];
        _mm_store_ps(w, v.weight);
        for (size_t i = 0; i < 4; ++i) {
            const float* a = &table[bits[i] & ~SweepRig::kLowerBone].x.x;
            const __m128 wi = _mm_set1_ps(w[i]);
            for (int r = 0; r < 4; ++r) {
                const __m128 ra = _mm_loadu_ps(a + 4 * r), rb = _mm_loadu_ps(a + 4 * (kRows + r));
                rows[r][i] = madd(wi, _mm_sub_ps(rb, ra), ra);
            }
        }
        for (int r = 0; r < 4; ++r)
            _MM_TRANSPOSE4_PS(rows[r][0], rows[r][1], rows[r][2], rows[r][3]);
    }
    Lanes l;
    l.x = {rows[0][0], rows[0][1], rows[0][2]}, l.y = {rows[1][0], rows[1][1], rows[1][2]};
    l.normal = {rows[2][0], rows[2][1], rows[2][2]};
    l.origin = {rows[3][0], rows[3][1], rows[3][2]};
    const Soa3& q = v.q;
    const __m128 stretch = _mm_max_ps(madd(rows[2][3], q.y, madd(rows[1][3], q.x, rows[0][3])),
                                      _mm_set1_ps(kMinStretch));
    const Soa3 across = {_mm_mul_ps(stretch, l.normal.x), _mm_mul_ps(stretch, l.normal.y),
                         _mm_mul_ps(stretch, l.normal.z)};
    l.p = {madd(q.z, across.x, madd(q.y, l.y.x, madd(q.x, l.x.x, l.origin.x))),
           madd(q.z, across.y, madd(q.y, l.y.y, madd(q.x, l.x.y, l.origin.y))),
           madd(q.z, across.z, madd(q.y, l.y.z, madd(q.x, l.x.z, l.origin.z)))};
    l.n = cofactor_normal4(l.x, l.y, across, v.normal);
    // Pressed against the bisector plane: onto it, facing along its normal. A limb's sections
    // share one plane (row 4, zero while no flesh can cross it), so it needs no interpolation.
    // The lower bone's vertices (kLowerBone: the sign bit of the section's bits) keep to its
    // other side.
    __m128 c[4];
    for (size_t i = 0; i < 4; ++i)
        c[i] = _mm_loadu_ps(&table[bits[i] & ~SweepRig::kLowerBone].contact.x);
    const __m128 zero = _mm_setzero_ps();
    const __m128 any = _mm_or_ps(_mm_or_ps(c[0], c[1]), _mm_or_ps(c[2], c[3]));
    if (_mm_movemask_ps(_mm_cmpneq_ps(any, zero)) == 0) return l;
    _MM_TRANSPOSE4_PS(c[0], c[1], c[2], c[3]);
    const __m128 side = _mm_and_ps(v.bits, _mm_set1_ps(-0.0f));
    const Soa3 contact = {_mm_xor_ps(c[0], side), _mm_xor_ps(c[1], side), _mm_xor_ps(c[2], side)};
    const __m128 depth = _mm_add_ps(dot(contact, l.p), _mm_xor_ps(c[3], side)),
                 n2 = dot(contact, contact);
    const __m128 pressed = _mm_and_ps(_mm_cmpgt_ps(depth, zero), _mm_cmpgt_ps(n2, zero));
    if (_mm_movemask_ps(pressed) != 0) {
        // Onto the plane, then contact_gap (rows[3][3]) further back.
        const __m128 safe = _mm_max_ps(n2, _mm_set1_ps(1e-30f));
        const __m128 push = _mm_and_ps(
            pressed,
            _mm_add_ps(_mm_div_ps(depth, safe), _mm_div_ps(rows[3][3], _mm_sqrt_ps(safe))));
        l.p = minus(l.p, scaled(contact, push));
        const Soa3 facing = unit_or(contact, 0.0f, l.n);
        const auto pick = [pressed](__m128 a, __m128 b) {
            return _mm_or_ps(_mm_and_ps(pressed, a), _mm_andnot_ps(pressed, b));
        };
        l.n = {pick(facing.x, l.n.x), pick(facing.y, l.n.y), pick(facing.z, l.n.z)};
    }
    return l;
}

char* at(VertexOutput out, uint32_t i) {
    return reinterpret_cast<char*>(out.data) + i * out.stride;
}

// Lanes 0..n-1 of `s` to elements local[0..n-1] of `out`: four consecutive elements as one
// block (the common case: limb vertices come in runs), others one by one, skipping those
// outside [first, end).
inline void scatter(const Soa3& s, const uint32_t local[4], size_t n, VertexOutput out,
                    uint32_t first = 0, uint32_t end = ~0u) {
    if (n == 4 && local[1] == local[0] + 1 && local[2] == local[0] + 2 &&
        local[3] == local[0] + 3 && local[0] >= first && local[3] < end) {
        store4(at(out, local[0]), out.stride, s);
        return;
    }
    __m128 v[4] = {s.x, s.y, s.z, _mm_setzero_ps()};
    _MM_TRANSPOSE4_PS(v[0], v[1], v[2], v[3]);
    for (size_t i = 0; i < n; ++i)
        if (local[i] >= first && local[i] < end) store3(at(out, local[i]), v[i]);
}

// Elements local[0..3] of `out` as lanes.
inline Soa3 gather(const uint32_t local[4], VertexOutput out) {
    __m128 v[4];
    for (int i = 0; i < 4; ++i) v[i] = load3(at(out, local[i]));
    _MM_TRANSPOSE4_PS(v[0], v[1], v[2], v[3]);
    return {v[0], v[1], v[2]};
}

}  // namespace

SWEEPSKIN_KERNEL void blend_sections(const SectionTransform* table,
                                     const SweepRig::BoundBlock* blocks, size_t count,
                                     uint32_t first, uint32_t end, VertexOutput out_positions,
                                     VertexOutput out_normals) {
    for (size_t b = 0; b < count; ++b) {
        const Lanes l = blend4(table, bound4(blocks[b]));
        scatter(l.p, blocks[b].local, 4, out_positions, first, end);
        if (out_normals.data) scatter(l.n, blocks[b].local, 4, out_normals, first, end);
    }
}

SWEEPSKIN_KERNEL void blend_seams(const SectionTransform* table, const SweepRig::SeamBlock* blocks,
                                  size_t count, uint32_t first, uint32_t end,
                                  VertexOutput out_positions, VertexOutput out_normals) {
    const Soa3 zero = {_mm_setzero_ps(), _mm_setzero_ps(), _mm_setzero_ps()};
    for (size_t b = 0; b < count; ++b) {
        const SweepRig::SeamBlock& block = blocks[b];
        const uint32_t* local = block.bound.local;
        // Lanes outside the range (a block across a job's edge) read an element inside it: the
        // element they name may be another job's to write.
        uint32_t inside[4], some = local[3];
        for (int i = 3; i >= 0; --i)
            if (local[i] >= first && local[i] < end) some = local[i];
        for (int i = 0; i < 4; ++i)
            inside[i] = local[i] >= first && local[i] < end ? local[i] : some;
        const Lanes l = blend4(table, bound4(block.bound));
        const __m128 w = _mm_load_ps(block.seam);
        // About the ellipse's center: along its axis and radius linearly, around it by the
        // shorter turn, so that the surface keeps its girth across the band.
        const Soa3 center = plus(l.origin, plus(scaled(l.x, _mm_load_ps(block.center_x)),
                                                scaled(l.y, _mm_load_ps(block.center_y))));
        const Soa3 axis = unit_or(l.normal, 0.0f, zero);
        const Soa3 from = minus(gather(inside, out_positions), center), to = minus(l.p, center);
        const __m128 a0 = dot(from, axis), a1 = dot(to, axis);
        const Soa3 e0 = minus(from, scaled(axis, a0)), e1 = minus(to, scaled(axis, a1));
        const __m128 r0 = _mm_sqrt_ps(dot(e0, e0)), r1 = _mm_sqrt_ps(dot(e1, e1));
        const __m128 tiny = _mm_set1_ps(1e-20f), one = _mm_set1_ps(1.0f);
        const Soa3 around = unit_or(lerp(scaled(e0, _mm_div_ps(one, _mm_max_ps(r0, tiny))),
                                         scaled(e1, _mm_div_ps(one, _mm_max_ps(r1, tiny))), w),
                                    1e-6f, zero);
        const Soa3 p =
            plus(center, plus(scaled(axis, lerp(a0, a1, w)), scaled(around, lerp(r0, r1, w))));
        scatter(p, local, 4, out_positions, first, end);
        if (out_normals.data)
            scatter(unit_or(lerp(gather(inside, out_normals), l.n, w), 1e-20f, l.n), local, 4,
                    out_normals, first, end);
    }
}

#else  // portable scalar fallback: the same arithmetic one vertex at a time

namespace {

float* at(VertexOutput out, uint32_t i) {
    return reinterpret_cast<float*>(reinterpret_cast<char*>(out.data) + i * out.stride);
}

// Lane `lane` of a block as a bound vertex.
SweepRig::BoundVertex lane_vertex(const SweepRig::BoundBlock& b, int lane) {
    SweepRig::BoundVertex v;
    for (int c = 0; c < 3; ++c) v.q[c] = b.q[c][lane], v.normal[c] = b.normal[c][lane];
    v.weight = b.weight[lane], v.section = b.section[lane];
    return v;
}

}  // namespace

void blend_sections(const SectionTransform* table, const SweepRig::BoundBlock* blocks, size_t count,
                    uint32_t first, uint32_t end, VertexOutput out_positions,
                    VertexOutput out_normals) {
    for (size_t b = 0; b < count; ++b)
        for (int lane = 0; lane < 4; ++lane) {
            const uint32_t local = blocks[b].local[lane];
            if (local < first || local >= end) continue;
            const SweepRig::BoundVertex v = lane_vertex(blocks[b], lane);
            glm::vec3 p, n;
            blend_section(interpolate_section(table, v), v, &p, &n);
            std::memcpy(at(out_positions, local), &p.x, kFloat3);
            if (out_normals.data) std::memcpy(at(out_normals, local), &n.x, kFloat3);
        }
}

void blend_seams(const SectionTransform* table, const SweepRig::SeamBlock* blocks, size_t count,
                 uint32_t first, uint32_t end, VertexOutput out_positions,
                 VertexOutput out_normals) {
    for (size_t b = 0; b < count; ++b)
        for (int lane = 0; lane < 4; ++lane) {
            const SweepRig::SeamBlock& block = blocks[b];
            const uint32_t local = block.bound.local[lane];
            // A spare lane repeats the previous one, which has written its result already.
            if (local < first || local >= end || (lane > 0 && local == block.bound.local[lane - 1]))
                continue;
            const SweepRig::BoundVertex v = lane_vertex(block.bound, lane);
            const float seam = block.seam[lane];
            const SectionTransform t = interpolate_section(table, v);
            glm::vec3 p, n;
            blend_section(t, v, &p, &n);
            const glm::vec3 center =
                t.origin + block.center_x[lane] * t.x + block.center_y[lane] * t.y;
            const glm::vec3 axis = unit_or(t.normal, 0.0f, glm::vec3(0.0f));
            float* po = at(out_positions, local);
            const glm::vec3 from = glm::vec3(po[0], po[1], po[2]) - center, to = p - center;
            const float a0 = glm::dot(from, axis), a1 = glm::dot(to, axis);
            const glm::vec3 e0 = from - a0 * axis, e1 = to - a1 * axis;
            const float r0 = glm::length(e0), r1 = glm::length(e1);
            const glm::vec3 around =
                unit_or(glm::mix(e0 / std::max(r0, 1e-20f), e1 / std::max(r1, 1e-20f), seam), 1e-6f,
                        glm::vec3(0.0f));
            p = center + glm::mix(a0, a1, seam) * axis + glm::mix(r0, r1, seam) * around;
            std::memcpy(po, &p.x, kFloat3);
            if (out_normals.data) {
                float* no = at(out_normals, local);
                n = unit_or(glm::mix(glm::vec3(no[0], no[1], no[2]), n, seam), 1e-20f, n);
                std::memcpy(no, &n.x, kFloat3);
            }
        }
}

#endif

}  // namespace sweepskin::detail
