// The sweep's vertex kernels (section_kernels.h) and section table (section_table.h) at SSE's
// width, or AVX's where the CPU has it, and the scalar reference: the formulas of sweep_math.h one
// vertex at a time (the rig's binding, the volume option, inspection, and CPUs without SSE2),
// which sweep.comp runs too; their roundings differ from the kernels'.
#include "section_blend.h"

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "section_kernels.h"
#include "section_table.h"
#include "sweepskin/internal/sweep_math.h"

namespace sweepskin::detail {

namespace {

// The rows of a section as the shared formulas (sweep_math.h) and GLSL read them.
static_assert(sizeof(sweep_math::Section) == sizeof(SectionTransform) &&
                  offsetof(SectionTransform, contact) == 16 * sizeof(float) &&
                  offsetof(SectionTransform, detail) == 24 * sizeof(float),
              "sweep_math::Section is SectionTransform's layout");
sweep_math::Section rows_of(const SectionTransform& t) {
    sweep_math::Section rows;
    std::memcpy(&rows, &t, sizeof(rows));
    return rows;
}

glm::vec3 rest_q(const SweepRig::BoundVertex& v) {
    return {v.q[0], v.q[1], v.q[2]};
}
glm::vec2 detail_offset(const SweepRig::BoundVertex& v) {
    return {v.detail[0], v.detail[1]};
}
glm::vec3 rest_normal(const SweepRig::BoundVertex& v) {
    return {v.normal[0], v.normal[1], v.normal[2]};
}
bool on_lower_bone(const SweepRig::BoundVertex& v) {
    return v.section & SweepRig::kLowerBone;
}

}  // namespace

SectionTransform interpolate_section(const SectionTransform* table,
                                     const SweepRig::BoundVertex& v) {
    const SectionTransform* a = &table[v.section & ~SweepRig::kLowerBone];
    const sweep_math::Section rows =
        sweep_math::interpolated(rows_of(a[0]), rows_of(a[1]), v.weight);
    SectionTransform t;
    std::memcpy(&t, &rows, sizeof(t));
    return t;
}

Lifted lifted(const SectionTransform& t, const SweepRig::BoundVertex& v) {
    return sweep_math::lifted(t.lift, t.detail, rest_q(v), detail_offset(v), rest_normal(v));
}

glm::vec2 unlifted(const SectionTransform& t, const glm::vec2& c) {
    return sweep_math::unlifted(t.lift, c);
}

glm::vec3 unlifted_normal(const SectionTransform& t, const glm::vec2& q, const glm::vec3& n) {
    return sweep_math::unlifted_normal(t.lift, q, n);
}

float stretch_at(const SectionTransform& t, const glm::vec3& q) {
    return sweep_math::stretch_at(rows_of(t), q);
}

glm::vec3 point_on(const SectionTransform& t, const SweepRig::BoundVertex& v, bool* pressed) {
    const sweep_math::Placed at = sweep_math::placed(rows_of(t), lifted(t, v).q, on_lower_bone(v));
    if (pressed) *pressed = at.pressed;
    return at.p;
}

void blend_section(const SectionTransform& t, const SweepRig::BoundVertex& v, glm::vec3* p,
                   glm::vec3* n) {
    const sweep_math::Swept posed = sweep_math::swept(rows_of(t), rest_q(v), detail_offset(v),
                                                      rest_normal(v), on_lower_bone(v));
    *p = posed.p, *n = posed.n;
}

glm::vec3 seam_point(const SectionTransform& t, float center_x, float center_y, float seam,
                     const glm::vec3& skinned, const glm::vec3& swept) {
    return sweep_math::seam_point(rows_of(t), {center_x, center_y}, seam, skinned, swept);
}

namespace {

// Calls f(block, lane, list index, local) for each lane of `count` blocks (of `Block`, whose
// BoundBlock `bound(block)` gives) with its vertex in [first, end), once per vertex: a spare lane
// repeats the one before it.
template <typename Block, typename Bound, typename F>
void for_each_lane(const Block* blocks, size_t count, uint32_t first, uint32_t end, Bound&& bound,
                   F&& f) {
    for (size_t b = 0; b < count; ++b) {
        const SweepRig::BoundBlock& block = bound(blocks[b]);
        for (uint32_t lane = 0; lane < 4; ++lane) {
            const uint32_t local = block.local[lane];
            if (local < first || local >= end || (lane > 0 && local == block.local[lane - 1]))
                continue;
            f(b, lane, 4 * b + lane, local);
        }
    }
}

glm::vec3 normal_at(const VertexOutput& out, uint32_t local) {
    const float* f = vertex_at(out, local);
    return {f[0], f[1], f[2]};
}

}  // namespace

void blend_swept_tangents(const SectionTransform* table, const SweepRig::BoundBlock* blocks,
                          const glm::vec4* tangents, size_t count, uint32_t first, uint32_t end,
                          VertexOutput out_normals, VertexOutput out_tangents) {
    for_each_lane(
        blocks, count, first, end, [](const SweepRig::BoundBlock& b) -> auto& { return b; },
        [&](size_t b, uint32_t lane, size_t index, uint32_t local) {
            const SweepRig::BoundVertex v = blocks[b].vertex(lane);
            const glm::vec4 t = sweep_math::swept_tangent(
                rows_of(interpolate_section(table, v)), rest_q(v), detail_offset(v),
                tangents[index], normal_at(out_normals, local));
            std::memcpy(vertex_at(out_tangents, local), &t.x, sizeof(t));
        });
}

void blend_seam_tangents(const SectionTransform* table, const SweepRig::SeamBlock* blocks,
                         const glm::vec4* tangents, size_t count, uint32_t first, uint32_t end,
                         VertexOutput out_normals, VertexOutput out_tangents) {
    for_each_lane(
        blocks, count, first, end, [](const SweepRig::SeamBlock& b) -> auto& { return b.bound; },
        [&](size_t b, uint32_t lane, size_t index, uint32_t local) {
            const SweepRig::BoundVertex v = blocks[b].bound.vertex(lane);
            const glm::vec3 n = normal_at(out_normals, local);
            const glm::vec4 swept =
                sweep_math::swept_tangent(rows_of(interpolate_section(table, v)), rest_q(v),
                                          detail_offset(v), tangents[index], n);
            float* skinned = vertex_at(out_tangents, local);
            const glm::vec4 t = sweep_math::seam_tangent(
                glm::vec3(skinned[0], skinned[1], skinned[2]), swept, blocks[b].seam[lane], n);
            std::memcpy(skinned, &t.x, sizeof(t));
        });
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
            std::memcpy(vertex_at(out_positions, local), &p.x, kFloat3);
            if (out_normals.data) std::memcpy(vertex_at(out_normals, local), &n.x, kFloat3);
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
            float* po = vertex_at(out_positions, local);
            p = seam_point(t, block.center_x[lane], block.center_y[lane], seam,
                           glm::vec3(po[0], po[1], po[2]), p);
            std::memcpy(po, &p.x, kFloat3);
            if (out_normals.data) {
                float* no = vertex_at(out_normals, local);
                n = sweep_math::seam_normal(glm::vec3(no[0], no[1], no[2]), n, seam);
                std::memcpy(no, &n.x, kFloat3);
            }
        }
}

#endif

}  // namespace sweepskin::detail
