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
    return *pressed ? p - ((1.0f + kSquash) * depth / n2 + t.contact_gap / std::sqrt(n2)) * n : p;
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

#if defined(SWEEPSKIN_AVX_KERNELS)
const bool kAvx = __builtin_cpu_supports("avx");  // once, at load time: no check per frame
bool wide = kAvx;
#endif

template <class Block>
using Kernel = void (*)(const SectionTransform*, const Block*, size_t, uint32_t, uint32_t,
                        VertexOutput, VertexOutput);

// Pairs of blocks eight lanes wide where the CPU has AVX, the rest (or all) four lanes wide.
template <class Block>
void run_blocks(Kernel<Block> pairs_avx, Kernel<Block> blocks_sse, const SectionTransform* table,
                const Block* blocks, size_t count, uint32_t first, uint32_t end,
                VertexOutput out_positions, VertexOutput out_normals) {
#if defined(SWEEPSKIN_AVX_KERNELS)
    if (wide) {
        const size_t pairs = count / 2;
        pairs_avx(table, blocks, pairs, first, end, out_positions, out_normals);
        blocks += 2 * pairs, count -= 2 * pairs;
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
