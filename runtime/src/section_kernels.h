// Internal to the runtime: the sweep's vertex kernels (Hyun et al. §4.6) written once for any
// SIMD width. Each limb vertex moves with the two posed cross-sections around its rest plane, as
// in skinning with two influences, and its normal goes through the cofactor of the blended frame
// with the stretch across the planes in its third column (docs/design.md §5: normals of the
// deformed surface). In the seam bands the result is blended into the skinning about the ellipse's
// center. W is a register of lanes (simd.h: Sse; section_blend_avx.cpp: Avx) and Io<W> its
// memory side, which reads Io<W>::kBlocks BoundBlocks of four vertices at a time. Every lane
// does the same arithmetic at every width, so a vertex gets the same bits whichever runs it.
#pragma once

#include <cstddef>
#include <cstdint>

#include "simd.h"
#include "sweepskin/internal/sweep_math.h"
#include "sweepskin/internal/sweep_rig.h"
#include "vertex_stream.h"

namespace sweepskin::detail {

// The formulas' constants, shared with the scalar reference and sweep.comp (sweep_math.h).
using sweep_math::kLiftBends;
using sweep_math::kLiftGradientFloor;
using sweep_math::kLiftRamp;
using sweep_math::kLiftStart;
using sweep_math::kMinStretch;
using sweep_math::kSeamNormalFloor;
using sweep_math::kSeamRadiusFloor;
using sweep_math::kSeamTurnFloor;
using sweep_math::kSquash;
constexpr int kRows = 7;  // of four floats in a SectionTransform
static_assert(sizeof(SectionTransform) == 4 * kRows * sizeof(float),
              "the kernels read sections as rows of four floats");

#if defined(SWEEPSKIN_AVX_KERNELS)
// section_blend_avx.cpp: blend_sections and blend_seams eight lanes (two blocks) at a time, for
// 2 * pairs blocks. Only where the CPU has AVX.
void blend_section_pairs_avx(const SectionTransform* table, const SweepRig::BoundBlock* blocks,
                             size_t pairs, uint32_t first, uint32_t end, VertexOutput out_positions,
                             VertexOutput out_normals);
void blend_seam_pairs_avx(const SectionTransform* table, const SweepRig::SeamBlock* blocks,
                          size_t pairs, uint32_t first, uint32_t end, VertexOutput out_positions,
                          VertexOutput out_normals);
#endif

}  // namespace sweepskin::detail

#if defined(__SSE2__)

namespace sweepskin::detail {
namespace {  // internal linkage, as in simd.h: built for several instruction sets

// a / |a| where |a| > floor, else `otherwise`.
template <class W>
Vec3<W> unit_or(const Vec3<W>& a, float floor, const Vec3<W>& otherwise) {
    const auto len = W::sqrt(dot(a, a));
    const auto ok = W::greater(len, W::set1(floor));
    const Vec3<W> u = scaled(a, W::div(W::set1(1.0f), W::max(len, W::set1(floor))));
    return select<W>(ok, u, otherwise);
}

// SSE's memory side, which wider registers use a half at a time.

// rows[r][c]: element c of row r (x.xyz, stretch0; y.xyz, stretch_x; normal.xyz, stretch_y;
// origin.xyz, extras) of four lanes' sections, each its table entry section[i] and the next
// blended by weight: four rows per lane transposed.
inline void transposed_rows(const SectionTransform* table, const uint32_t section[4], __m128 weight,
                            __m128 rows[4][4]) {
    alignas(16) float w[4];
    _mm_store_ps(w, weight);
    for (size_t i = 0; i < 4; ++i) {
        const float* a = &table[section[i] & ~SweepRig::kLowerBone].x.x;
        const __m128 wi = _mm_set1_ps(w[i]);
        for (int r = 0; r < 4; ++r) {
            const __m128 ra = _mm_loadu_ps(a + 4 * r), rb = _mm_loadu_ps(a + 4 * (kRows + r));
            rows[r][i] = madd(wi, _mm_sub_ps(rb, ra), ra);
        }
    }
    for (int r = 0; r < 4; ++r) _MM_TRANSPOSE4_PS(rows[r][0], rows[r][1], rows[r][2], rows[r][3]);
}

// The contact planes of four lanes' sections as lanes (x, y, z, w); false, leaving c alone,
// where all four are zero (no flesh can cross them).
inline bool transposed_contacts(const SectionTransform* table, const uint32_t section[4],
                                __m128 c[4]) {
    __m128 row[4];
    for (size_t i = 0; i < 4; ++i)
        row[i] = _mm_loadu_ps(&table[section[i] & ~SweepRig::kLowerBone].contact.x);
    const __m128 any = _mm_or_ps(_mm_or_ps(row[0], row[1]), _mm_or_ps(row[2], row[3]));
    if (_mm_movemask_ps(_mm_cmpneq_ps(any, _mm_setzero_ps())) == 0) return false;
    _MM_TRANSPOSE4_PS(row[0], row[1], row[2], row[3]);
    for (int k = 0; k < 4; ++k) c[k] = row[k];
    return true;
}

// Row `row` of four lanes' sections, each its table entry section[i] and the next blended by
// weight, as lanes (element k of the row in out[k]); false, leaving out alone, where the elements
// in the movemask `elements` are zero in every entry read: the lift rows (rho0, rho_x, rho_y,
// weight) outside every bend fan, the detail rows (SectionTransform::detail) without controls.
inline bool transposed_row(const SectionTransform* table, const uint32_t section[4], __m128 weight,
                           int row, int elements, __m128 out[4]) {
    __m128 a[4], b[4];
    for (size_t i = 0; i < 4; ++i) {
        const float* p = &table[section[i] & ~SweepRig::kLowerBone].x.x + 4 * row;
        a[i] = _mm_loadu_ps(p), b[i] = _mm_loadu_ps(p + 4 * kRows);
    }
    const __m128 any = _mm_or_ps(_mm_or_ps(_mm_or_ps(a[0], a[1]), _mm_or_ps(a[2], a[3])),
                                 _mm_or_ps(_mm_or_ps(b[0], b[1]), _mm_or_ps(b[2], b[3])));
    if ((_mm_movemask_ps(_mm_cmpneq_ps(any, _mm_setzero_ps())) & elements) == 0) return false;
    alignas(16) float w[4];
    _mm_store_ps(w, weight);
    for (size_t i = 0; i < 4; ++i) a[i] = madd(_mm_set1_ps(w[i]), _mm_sub_ps(b[i], a[i]), a[i]);
    _MM_TRANSPOSE4_PS(a[0], a[1], a[2], a[3]);
    for (int k = 0; k < 4; ++k) out[k] = a[k];
    return true;
}
constexpr int kLiftRow = 5, kDetailRow = 6;

// Whether a block's lanes are four consecutive elements, all in [first, end). Its locals
// increase, and only a list's last block repeats one (in its spare lanes, the last), so a span
// of three with the last two apart has neither a gap nor a repeat.
inline bool packed_in(const uint32_t local[4], uint32_t first, uint32_t end) {
    return local[3] - local[0] == 3 && local[2] != local[3] && local[0] >= first && local[3] < end;
}

// Lanes of `s` to elements local[0..3] of `out`, those in [first, end) only: four consecutive
// elements as one block where `packed` (packed_in; the common case: limb vertices come in runs),
// others one by one.
inline void scatter4(const Soa3& s, const uint32_t local[4], bool packed, VertexOutput out,
                     uint32_t first, uint32_t end) {
    if (packed) {
        store4(vertex_bytes(out, local[0]), out.stride, s);
        return;
    }
    __m128 v[4] = {s.x, s.y, s.z, _mm_setzero_ps()};
    _MM_TRANSPOSE4_PS(v[0], v[1], v[2], v[3]);
    for (size_t i = 0; i < 4; ++i)
        if (local[i] >= first && local[i] < end) store3(vertex_bytes(out, local[i]), v[i]);
}

// Elements local[0..3] of `out` as lanes.
inline Soa3 gather4(const uint32_t local[4], VertexOutput out) {
    __m128 v[4];
    for (int i = 0; i < 4; ++i) v[i] = load3(vertex_bytes(out, local[i]));
    _MM_TRANSPOSE4_PS(v[0], v[1], v[2], v[3]);
    return {v[0], v[1], v[2]};
}

template <class W>
struct Io;

template <>
struct Io<Sse> {
    static constexpr int kBlocks = 1;
    // A field of the first block; `stride` floats on to the next block's.
    static __m128 load(const float* p, size_t /*stride*/) { return _mm_load_ps(p); }
    // The lanes' sections are the blocks' (BoundBlock::section), section[k] block k's four.
    static void rows(const SectionTransform* table, const uint32_t* const section[1], __m128 weight,
                     __m128 rows[4][4]) {
        transposed_rows(table, section[0], weight, rows);
    }
    static bool contacts(const SectionTransform* table, const uint32_t* const section[1],
                         __m128 c[4]) {
        return transposed_contacts(table, section[0], c);
    }
    // transposed_row's rows of the lanes' sections.
    static bool row(const SectionTransform* table, const uint32_t* const section[1], __m128 weight,
                    int row, int elements, __m128 out[4]) {
        return transposed_row(table, section[0], weight, row, elements, out);
    }
    static void scatter(const Soa3& s, const uint32_t* const local[1], const bool packed[1],
                        VertexOutput out, uint32_t first, uint32_t end) {
        scatter4(s, local[0], packed[0], out, first, end);
    }
    static Soa3 gather(const uint32_t* const local[1], VertexOutput out) {
        return gather4(local[0], out);
    }
};

// W::kLanes bound vertices, one per lane (the BoundBlocks' lanes, one block after another).
template <class W>
struct Bound {
    Vec3<W> q;
    typename W::V weight;
    Vec3<W> normal;
    // BoundVertex::detail's two rows in the first block, the next block's `stride` floats on:
    // read only where a section keeps detail under the shape controls.
    const float* detail[2];
    size_t stride;
    typename W::V bits;                       // the sections' bits (kLowerBone: the sign bit)
    const uint32_t* section[Io<W>::kBlocks];  // each block's BoundBlock::section
    bool shared;  // every lane's section is one entry (the one pair of sections to blend)
};

// The vertices of Io<W>::kBlocks blocks, `stride` bytes apart.
template <class W>
Bound<W> load_bound(const SweepRig::BoundBlock& first, size_t stride) {
    const size_t s = stride / sizeof(float);
    Bound<W> v;
    const auto load = [s](const float* p) { return Io<W>::load(p, s); };
    v.q = {load(first.q[0]), load(first.q[1]), load(first.q[2])};
    v.weight = load(first.weight);
    v.normal = {load(first.normal[0]), load(first.normal[1]), load(first.normal[2])};
    v.detail[0] = first.detail[0], v.detail[1] = first.detail[1], v.stride = s;
    v.bits = load(reinterpret_cast<const float*>(first.section));
    // Shared where each block's entries, kLowerBone aside, equal the first lane's.
    const __m128i entry = _mm_set1_epi32(int(~SweepRig::kLowerBone));
    const __m128i entry0 = _mm_and_si128(_mm_set1_epi32(int(first.section[0])), entry);
    const char* block = reinterpret_cast<const char*>(&first);
    v.shared = true;
    for (int b = 0; b < Io<W>::kBlocks; ++b) {
        v.section[b] = reinterpret_cast<const SweepRig::BoundBlock*>(block + b * stride)->section;
        const __m128i entries =
            _mm_and_si128(_mm_load_si128(reinterpret_cast<const __m128i*>(v.section[b])), entry);
        v.shared &= _mm_movemask_epi8(_mm_cmpeq_epi32(entries, entry0)) == 0xFFFF;
    }
    return v;
}

// q and the rest normal with the flesh near the hinge line lifted off it, where the lanes' lift
// rows (rho0, rho_x, rho_y, weight) say: sweep_math.h's `lifted` rearranged for the lanes (the
// move as w (lifted - rho), the slope from lifted itself), which rounds differently
// (section_kernels_test compares the two).
template <class W>
void lift(const typename W::V (&row)[4], Vec3<W>* q, Vec3<W>* normal) {
    using V = typename W::V;
    const V start = W::set1(kLiftStart);
    const V rho = madd<W>(row[2], q->y, madd<W>(row[1], q->x, row[0]));
    const auto lifting = W::bit_and(W::greater(row[3], W::zero()), W::less(rho, start));
    if (!W::any(lifting)) return;
    const V lifted = W::div(W::set1(kLiftStart * kLiftStart), W::sub(W::add(start, start), rho));
    const V slope = W::mul(W::mul(lifted, lifted), W::set1(1.0f / (kLiftStart * kLiftStart)));
    const V inverse_g2 = W::div(
        W::set1(1.0f),
        W::max(madd<W>(row[1], row[1], W::mul(row[2], row[2])), W::set1(kLiftGradientFloor)));
    const V move = W::mul(W::mul(row[3], W::sub(lifted, rho)), inverse_g2);
    const V along =
        W::sub(W::div(W::set1(1.0f), madd<W>(row[3], W::sub(slope, W::set1(1.0f)), W::set1(1.0f))),
               W::set1(1.0f));
    const V turn =
        W::mul(W::mul(along, madd<W>(row[2], normal->y, W::mul(row[1], normal->x))), inverse_g2);
    q->x = W::select(lifting, madd<W>(move, row[1], q->x), q->x);
    q->y = W::select(lifting, madd<W>(move, row[2], q->y), q->y);
    normal->x = W::select(lifting, madd<W>(turn, row[1], normal->x), normal->x);
    normal->y = W::select(lifting, madd<W>(turn, row[2], normal->y), normal->y);
}

// The lanes' interpolated sections and their posed positions and normals.
template <class W>
struct Lanes {
    Vec3<W> x, y, normal, origin;
    Vec3<W> p, n;
};

template <class W>
Lanes<W> blend(const SectionTransform* table, const Bound<W>& v) {
    using V = typename W::V;
    // rows[r][c]: element c of row r of the lanes' sections (transposed_rows).
    V rows[4][4];
    if (v.shared) {
        // One pair of sections for all lanes (a ring of vertices: every block of the synthetic
        // limbs, 5 % of mannequiny's eight-lane steps in mesh order): each element broadcast
        // instead of the rows transposed, the same arithmetic per lane.
        const float* a = &table[v.section[0][0] & ~SweepRig::kLowerBone].x.x;
        for (int r = 0; r < 4; ++r)
            for (int c = 0; c < 4; ++c) {
                const V ea = W::set1(a[4 * r + c]), eb = W::set1(a[4 * (kRows + r) + c]);
                rows[r][c] = madd<W>(v.weight, W::sub(eb, ea), ea);
            }
    } else {
        Io<W>::rows(table, v.section, v.weight, rows);
    }
    Lanes<W> l;
    l.x = {rows[0][0], rows[0][1], rows[0][2]}, l.y = {rows[1][0], rows[1][1], rows[1][2]};
    l.normal = {rows[2][0], rows[2][1], rows[2][2]};
    l.origin = {rows[3][0], rows[3][1], rows[3][2]};
    // Contact planes, lifts and detail kept from the controls only where some lane's blend of
    // `extras` (rows[3][3]) says so.
    const bool extras = W::any(W::greater(rows[3][3], W::zero()));
    Vec3<W> q = v.q, rest_normal = v.normal;
    V extra_row[4];
    if (extras && Io<W>::row(table, v.section, v.weight, kDetailRow, 3, extra_row)) {
        q.x = madd<W>(extra_row[0], Io<W>::load(v.detail[0], v.stride), q.x);
        q.y = madd<W>(extra_row[1], Io<W>::load(v.detail[1], v.stride), q.y);
    }
    if (extras && Io<W>::row(table, v.section, v.weight, kLiftRow, 8, extra_row))
        lift<W>(extra_row, &q, &rest_normal);
    const V stretch = W::max(madd<W>(rows[2][3], q.y, madd<W>(rows[1][3], q.x, rows[0][3])),
                             W::set1(kMinStretch));
    const Vec3<W> across = scaled(l.normal, stretch);
    l.p = {madd<W>(q.z, across.x, madd<W>(q.y, l.y.x, madd<W>(q.x, l.x.x, l.origin.x))),
           madd<W>(q.z, across.y, madd<W>(q.y, l.y.y, madd<W>(q.x, l.x.y, l.origin.y))),
           madd<W>(q.z, across.z, madd<W>(q.y, l.y.z, madd<W>(q.x, l.x.z, l.origin.z)))};
    l.n = cofactor_normal(l.x, l.y, across, rest_normal);
    // Pressed against the bisector plane: back behind it, facing along its normal. A limb's
    // sections share one plane (row 4, zero while no flesh can cross it), so it needs no
    // interpolation. The lower bone's vertices (kLowerBone: the sign bit of the section's bits)
    // keep to its other side.
    V c[4];
    if (!extras || !Io<W>::contacts(table, v.section, c)) return l;
    const V side = W::bit_and(v.bits, W::set1(-0.0f));
    const Vec3<W> contact = {W::bit_xor(c[0], side), W::bit_xor(c[1], side),
                             W::bit_xor(c[2], side)};
    const V depth = W::add(dot(contact, l.p), W::bit_xor(c[3], side)), n2 = dot(contact, contact);
    const V pressed = W::bit_and(W::greater(depth, W::zero()), W::greater(n2, W::zero()));
    if (W::any(pressed)) {
        // Mirrored back across the plane and squashed (kSquash), then the gap (the plane's
        // unit) further back. Selected rather than pushed by zero elsewhere, which could turn a
        // -0 into +0 and make a lane's bits depend on its neighbours.
        // n2 is floored only for the lanes not pressed, which may have no plane and whose push
        // is not selected: a pressed lane's plane, in units of the gap, is far above the floor,
        // so the scalar formula has none.
        const V push = W::div(madd<W>(W::set1(1.0f + kSquash), depth, W::set1(1.0f)),
                              W::max(n2, W::set1(1e-30f)));
        l.p = select<W>(pressed, minus(l.p, scaled(contact, push)), l.p);
        l.n = select<W>(pressed, unit_or(contact, 0.0f, l.n), l.n);
    }
    return l;
}

// blend_sections over blocks [0, count) of `blocks`, count a multiple of Io<W>::kBlocks.
template <class W>
SWEEPSKIN_FLATTEN void blend_section_blocks(const SectionTransform* table,
                                            const SweepRig::BoundBlock* blocks, size_t count,
                                            uint32_t first, uint32_t end,
                                            VertexOutput out_positions, VertexOutput out_normals) {
    constexpr int kBlocks = Io<W>::kBlocks;
    for (size_t b = 0; b + kBlocks <= count; b += kBlocks) {
        const Lanes<W> l = blend(table, load_bound<W>(blocks[b], sizeof(SweepRig::BoundBlock)));
        const uint32_t* local[kBlocks];
        bool packed[kBlocks];
        for (int k = 0; k < kBlocks; ++k)
            local[k] = blocks[b + k].local, packed[k] = packed_in(local[k], first, end);
        Io<W>::scatter(l.p, local, packed, out_positions, first, end);
        if (out_normals.data) Io<W>::scatter(l.n, local, packed, out_normals, first, end);
    }
}

// blend_seams over seam blocks [0, count), count a multiple of Io<W>::kBlocks.
template <class W>
SWEEPSKIN_FLATTEN void blend_seam_blocks(const SectionTransform* table,
                                         const SweepRig::SeamBlock* blocks, size_t count,
                                         uint32_t first, uint32_t end, VertexOutput out_positions,
                                         VertexOutput out_normals) {
    using V = typename W::V;
    constexpr int kBlocks = Io<W>::kBlocks;
    constexpr size_t kStride = sizeof(SweepRig::SeamBlock);
    const Vec3<W> zero = {W::zero(), W::zero(), W::zero()};
    const auto load = [](const float* p) { return Io<W>::load(p, kStride / sizeof(float)); };
    for (size_t b = 0; b + kBlocks <= count; b += kBlocks) {
        const SweepRig::SeamBlock& block = blocks[b];
        const uint32_t* local[kBlocks];
        const uint32_t* inside_local[kBlocks];
        bool packed[kBlocks];
        for (int k = 0; k < kBlocks; ++k) {
            local[k] = inside_local[k] = blocks[b + k].bound.local;
            packed[k] = packed_in(local[k], first, end);
        }
        // Lanes outside the range (blocks across a job's edge) read an element inside it: the
        // element they name may be another job's to write. Blocks with no lane inside are left.
        // Locals increase across a list's blocks, so its ends tell whether all are inside.
        uint32_t inside[kBlocks][4];
        if (local[0][0] < first || local[kBlocks - 1][3] >= end) {
            const auto in_range = [first, end](uint32_t i) { return i >= first && i < end; };
            bool any = false;
            uint32_t some = 0;
            for (int k = 0; k < kBlocks; ++k)
                for (int i = 0; i < 4; ++i)
                    if (in_range(local[k][i])) any = true, some = local[k][i];
            if (!any) continue;
            for (int k = 0; k < kBlocks; ++k) {
                for (int i = 0; i < 4; ++i)
                    inside[k][i] = in_range(local[k][i]) ? local[k][i] : some;
                inside_local[k] = inside[k];
            }
        }
        const Lanes<W> l = blend(table, load_bound<W>(block.bound, kStride));
        const V w = load(block.seam);
        // About the ellipse's center: along its axis and radius linearly, around it by the
        // shorter turn, so that the surface keeps its girth across the band.
        const Vec3<W> center = plus(
            l.origin, plus(scaled(l.x, load(block.center_x)), scaled(l.y, load(block.center_y))));
        const Vec3<W> axis = unit_or(l.normal, 0.0f, zero);
        const Vec3<W> from = minus(Io<W>::gather(inside_local, out_positions), center);
        const Vec3<W> to = minus(l.p, center);
        const V a0 = dot(from, axis), a1 = dot(to, axis);
        const Vec3<W> e0 = minus(from, scaled(axis, a0)), e1 = minus(to, scaled(axis, a1));
        const V r0 = W::sqrt(dot(e0, e0)), r1 = W::sqrt(dot(e1, e1));
        const V tiny = W::set1(kSeamRadiusFloor), one = W::set1(1.0f);
        const Vec3<W> around = unit_or(lerp(scaled(e0, W::div(one, W::max(r0, tiny))),
                                            scaled(e1, W::div(one, W::max(r1, tiny))), w),
                                       kSeamTurnFloor, zero);
        const Vec3<W> p = plus(
            center, plus(scaled(axis, lerp<W>(a0, a1, w)), scaled(around, lerp<W>(r0, r1, w))));
        Io<W>::scatter(p, local, packed, out_positions, first, end);
        if (out_normals.data)
            Io<W>::scatter(unit_or(lerp(Io<W>::gather(inside_local, out_normals), l.n, w),
                                   kSeamNormalFloor, l.n),
                           local, packed, out_normals, first, end);
    }
}

}  // namespace
}  // namespace sweepskin::detail

#endif  // __SSE2__
