// The sweep's vertex kernels (section_kernels.h) and section table (section_table.h) at SSE's
// width, or AVX's where the CPU has it, and the kernels' formulas in scalar form, one vertex at a
// time (the rig's binding, the volume option, inspection, and CPUs without SSE2; their roundings
// differ from the kernels').
#include "section_blend.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>

#include "section_kernels.h"
#include "section_table.h"
#include "vertex_stream.h"

namespace sweepskin::detail {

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

namespace {

glm::vec3 unit_or(const glm::vec3& a, float floor, const glm::vec3& otherwise) {
    const float len = glm::length(a);
    return len > floor ? a / len : otherwise;
}

// The lift of plane coordinates q (SectionTransform::lift): the distance rho from the hinge line
// below kLiftStart becomes kLiftStart^2 / (2 kLiftStart - rho), which keeps the value and slope
// at kLiftStart and stays positive, eased in by the lift's weight w; q moves along rho's
// gradient. rho' = rho + w (lifted - rho) rises with rho (its slope 1 + w (lifted' - 1) > 0).
struct Lift {
    bool active = false;
    glm::vec2 gradient{0.0f};
    float g2 = 1.0f, rho = 0.0f, lifted = 0.0f, slope = 1.0f;  // slope: of rho' in rho
};

Lift lift_at(const SectionTransform& t, const glm::vec2& q) {
    Lift l;
    l.rho = t.lift.x + t.lift.y * q.x + t.lift.z * q.y;
    if (!(t.lift.w > 0.0f && l.rho < kLiftStart)) return l;
    l.active = true;
    l.gradient = {t.lift.y, t.lift.z};
    l.g2 = std::max(glm::dot(l.gradient, l.gradient), 1e-30f);
    l.lifted = l.rho + t.lift.w * (kLiftStart * kLiftStart / (2.0f * kLiftStart - l.rho) - l.rho);
    const float f = kLiftStart / (2.0f * kLiftStart - l.rho);
    l.slope = 1.0f + t.lift.w * (f * f - 1.0f);
    return l;
}

glm::vec3 place(const SectionTransform& t, const glm::vec3& q, bool lower, bool* pressed) {
    const float stretch = std::max(t.stretch0 + t.stretch_x * q.x + t.stretch_y * q.y, kMinStretch);
    const glm::vec3 p = t.origin + q.x * t.x + q.y * t.y + (q.z * stretch) * t.normal;
    const float side = lower ? -1.0f : 1.0f;
    const glm::vec3 n = side * glm::vec3(t.contact);
    const float depth = side * (glm::dot(glm::vec3(t.contact), p) + t.contact.w);
    const float n2 = glm::dot(n, n);
    *pressed = depth > 0.0f && n2 > 0.0f;
    return *pressed ? p - (((1.0f + kSquash) * depth + 1.0f) / n2) * n : p;
}

}  // namespace

Lifted lifted(const SectionTransform& t, const SweepRig::BoundVertex& v) {
    // The detail kept at its size under the controls first (SectionTransform::detail).
    Lifted out{{v.q[0] + t.detail.x * v.detail[0], v.q[1] + t.detail.y * v.detail[1], v.q[2]},
               {v.normal[0], v.normal[1], v.normal[2]}};
    const Lift l = lift_at(t, out.q);
    if (!l.active) return out;
    const glm::vec2 move = ((l.lifted - l.rho) / l.g2) * l.gradient;
    out.q.x += move.x, out.q.y += move.y;
    // The normal through the inverse transpose of I + (slope - 1) g g^T / |g|^2.
    const glm::vec2 turn = ((1.0f / l.slope - 1.0f) *
                            (l.gradient.x * out.normal.x + l.gradient.y * out.normal.y) / l.g2) *
                           l.gradient;
    out.normal.x += turn.x, out.normal.y += turn.y;
    return out;
}

glm::vec2 unlifted(const SectionTransform& t, const glm::vec2& c) {
    Lift l = lift_at(t, c);
    if (!l.active) return c;
    // rho' is convex in rho and at least rho: Newton's steps from rho' itself descend onto
    // the root. Below what a full lift can reach (rho' <= 0) the nearest reachable is taken.
    const float target = t.lift.w < 1.0f ? l.rho : std::max(l.rho, 1e-3f * kLiftStart);
    float rho = target;
    for (int i = 0; i < 32; ++i) {
        const glm::vec2 q = c + ((rho - l.rho) / l.g2) * l.gradient;
        const Lift at = lift_at(t, q);
        const float step = (at.lifted - target) / at.slope;
        rho -= step;
        if (!(std::abs(step) > 1e-7f * kLiftStart)) break;
    }
    return c + ((rho - l.rho) / l.g2) * l.gradient;
}

glm::vec3 unlifted_normal(const SectionTransform& t, const glm::vec2& q, const glm::vec3& n) {
    const Lift l = lift_at(t, q);
    if (!l.active) return n;
    const glm::vec2 turn =
        ((l.slope - 1.0f) * (l.gradient.x * n.x + l.gradient.y * n.y) / l.g2) * l.gradient;
    return {n.x + turn.x, n.y + turn.y, n.z};
}

glm::vec3 point_on(const SectionTransform& t, const SweepRig::BoundVertex& v, bool* pressed) {
    bool unused;
    return place(t, lifted(t, v).q, v.section & SweepRig::kLowerBone, pressed ? pressed : &unused);
}

void blend_section(const SectionTransform& t, const SweepRig::BoundVertex& v, glm::vec3* p,
                   glm::vec3* n) {
    const Lifted l = lifted(t, v);
    const float stretch =
        std::max(t.stretch0 + t.stretch_x * l.q.x + t.stretch_y * l.q.y, kMinStretch);
    const glm::vec3 across = stretch * t.normal;
    const bool lower = v.section & SweepRig::kLowerBone;
    bool pressed;
    *p = place(t, l.q, lower, &pressed);
    *n = unit_or(cofactor_normal(glm::mat3(t.x, t.y, across), l.normal), 0.0f, l.normal);
    if (pressed) *n = unit_or((lower ? -1.0f : 1.0f) * glm::vec3(t.contact), 0.0f, *n);
}

glm::vec3 seam_point(const SectionTransform& t, float center_x, float center_y, float seam,
                     const glm::vec3& skinned, const glm::vec3& swept) {
    const glm::vec3 center = t.origin + center_x * t.x + center_y * t.y;
    const glm::vec3 axis = unit_or(t.normal, 0.0f, glm::vec3(0.0f));
    const glm::vec3 from = skinned - center, to = swept - center;
    const float a0 = glm::dot(from, axis), a1 = glm::dot(to, axis);
    const glm::vec3 e0 = from - a0 * axis, e1 = to - a1 * axis;
    const float r0 = glm::length(e0), r1 = glm::length(e1);
    const glm::vec3 around =
        unit_or(glm::mix(e0 / std::max(r0, 1e-20f), e1 / std::max(r1, 1e-20f), seam), 1e-6f,
                glm::vec3(0.0f));
    return center + glm::mix(a0, a1, seam) * axis + glm::mix(r0, r1, seam) * around;
}

#if defined(__SSE2__)

namespace {

#if defined(SWEEPSKIN_AVX_KERNELS)
const bool kAvx = __builtin_cpu_supports("avx");  // once, at load time: no check per frame
bool wide = kAvx;
#endif

template <class Block>
using Kernel = void (*)(const SectionTransform*, const Block*, size_t, uint32_t, uint32_t,
                        VertexOutput, VertexOutput);

inline const uint32_t* locals(const SweepRig::BoundBlock& b) {
    return b.local;
}
inline const uint32_t* locals(const SweepRig::SeamBlock& b) {
    return b.bound.local;
}

// Pairs of blocks eight lanes wide where the CPU has AVX, else four lanes wide. An odd last block
// pairs with the one before it, all of whose lanes the range then leaves out (locals increase
// along a list), so that a frame runs no four-lane kernel: another copy of the kernel's code in
// the instruction cache, which the skinning and the two kernels of a primitive overflow.
template <class Block>
void run_blocks(Kernel<Block> pairs_avx, Kernel<Block> blocks_sse, const SectionTransform* table,
                const Block* blocks, size_t count, uint32_t first, uint32_t end,
                VertexOutput out_positions, VertexOutput out_normals) {
#if defined(SWEEPSKIN_AVX_KERNELS)
    if (wide && count > 1) {
        pairs_avx(table, blocks, count / 2, first, end, out_positions, out_normals);
        if (count % 2 == 1)
            pairs_avx(table, blocks + count - 2, 1, std::max(first, locals(blocks[count - 1])[0]),
                      end, out_positions, out_normals);
        return;
    }
#else
    (void)pairs_avx;
#endif
    blocks_sse(table, blocks, count, first, end, out_positions, out_normals);
}

#if !defined(SWEEPSKIN_AVX_KERNELS)
constexpr Kernel<SweepRig::BoundBlock> blend_section_pairs_avx = nullptr;
constexpr Kernel<SweepRig::SeamBlock> blend_seam_pairs_avx = nullptr;
#endif

}  // namespace

void set_kernel_lanes(int lanes) {
#if defined(SWEEPSKIN_AVX_KERNELS)
    wide = kAvx && lanes == 8;
#else
    (void)lanes;
#endif
}

int kernel_lanes() {
#if defined(SWEEPSKIN_AVX_KERNELS)
    return wide ? 8 : 4;
#else
    return 4;
#endif
}

void blend_sections(const SectionTransform* table, const SweepRig::BoundBlock* blocks, size_t count,
                    uint32_t first, uint32_t end, VertexOutput out_positions,
                    VertexOutput out_normals) {
    run_blocks<SweepRig::BoundBlock>(blend_section_pairs_avx, blend_section_blocks<Sse>, table,
                                     blocks, count, first, end, out_positions, out_normals);
}

void blend_seams(const SectionTransform* table, const SweepRig::SeamBlock* blocks, size_t count,
                 uint32_t first, uint32_t end, VertexOutput out_positions,
                 VertexOutput out_normals) {
    run_blocks<SweepRig::SeamBlock>(blend_seam_pairs_avx, blend_seam_blocks<Sse>, table, blocks,
                                    count, first, end, out_positions, out_normals);
}

void fill_table(const TableLimb& t, const SweepRig::RestSection* rest, SectionTransform* out) {
#if defined(SWEEPSKIN_AVX_KERNELS)
    if (wide) return fill_table_avx(t, rest, out);
#endif
    fill_table_lanes<Sse>(t, rest, out);
}

#else  // portable scalar fallback: the same formulas one vertex at a time

void set_kernel_lanes(int) {}
int kernel_lanes() {
    return 1;
}

void fill_table(const TableLimb& t, const SweepRig::RestSection* rest, SectionTransform* out) {
    fill_table_lanes<Scalar>(t, rest, out);
}

namespace {

float* at(VertexOutput out, uint32_t i) {
    return reinterpret_cast<float*>(reinterpret_cast<char*>(out.data) + i * out.stride);
}

}  // namespace

void blend_sections(const SectionTransform* table, const SweepRig::BoundBlock* blocks, size_t count,
                    uint32_t first, uint32_t end, VertexOutput out_positions,
                    VertexOutput out_normals) {
    for (size_t b = 0; b < count; ++b)
        for (int lane = 0; lane < 4; ++lane) {
            const uint32_t local = blocks[b].local[lane];
            if (local < first || local >= end) continue;
            const SweepRig::BoundVertex v = blocks[b].vertex(uint32_t(lane));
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
            const SweepRig::BoundVertex v = block.bound.vertex(uint32_t(lane));
            const float seam = block.seam[lane];
            const SectionTransform t = interpolate_section(table, v);
            glm::vec3 p, n;
            blend_section(t, v, &p, &n);
            float* po = at(out_positions, local);
            p = seam_point(t, block.center_x[lane], block.center_y[lane], seam,
                           glm::vec3(po[0], po[1], po[2]), p);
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
