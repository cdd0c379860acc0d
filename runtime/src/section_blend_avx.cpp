// The sweep's vertex kernels (section_kernels.h) eight lanes wide, two BoundBlocks per step, and
// its section table (section_table.h) eight entries per step.
// Built with -mavx and entered only where the CPU has AVX (section_blend.cpp checks). AVX has no
// fused multiply-add, so every lane rounds as SSE's four do; what AVX brings is twice the lanes
// per instruction for the arithmetic, which dominates these kernels once the vertex data is in
// structure-of-arrays form. Memory goes through SSE's helpers a half (one block) at a time.
#include <immintrin.h>

#include "section_blend.h"
#include "section_kernels.h"
#include "section_table.h"

namespace sweepskin::detail {
namespace {

struct Avx {
    using V = __m256;
    using Mask = __m256;
    static constexpr int kLanes = 8;
    static V set1(float a) { return _mm256_set1_ps(a); }
    static V zero() { return _mm256_setzero_ps(); }
    static V add(V a, V b) { return _mm256_add_ps(a, b); }
    static V sub(V a, V b) { return _mm256_sub_ps(a, b); }
    static V mul(V a, V b) { return _mm256_mul_ps(a, b); }
    static V div(V a, V b) { return _mm256_div_ps(a, b); }
    static V sqrt(V a) { return _mm256_sqrt_ps(a); }
    static V round(V a) { return _mm256_cvtepi32_ps(_mm256_cvtps_epi32(a)); }
    static V min(V a, V b) { return _mm256_min_ps(a, b); }
    static V max(V a, V b) { return _mm256_max_ps(a, b); }
    // The predicates of SSE's cmpgt and cmplt.
    static V greater(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_GT_OS); }
    static V less(V a, V b) { return _mm256_cmp_ps(a, b, _CMP_LT_OS); }
    static V bit_and(V a, V b) { return _mm256_and_ps(a, b); }
    static V bit_xor(V a, V b) { return _mm256_xor_ps(a, b); }
    static V select(V mask, V a, V b) {
        return _mm256_or_ps(_mm256_and_ps(mask, a), _mm256_andnot_ps(mask, b));
    }
    static bool any(V mask) { return _mm256_movemask_ps(mask) != 0; }
    static bool all(V mask) { return _mm256_movemask_ps(mask) == 0xFF; }
};

inline __m256 join(__m128 low, __m128 high) {
    return _mm256_insertf128_ps(_mm256_castps128_ps256(low), high, 1);
}
inline __m128 low(__m256 v) {
    return _mm256_castps256_ps128(v);
}
inline __m128 high(__m256 v) {
    return _mm256_extractf128_ps(v, 1);
}
inline Soa3 half(const Vec3<Avx>& v, int h) {
    return h == 0 ? Soa3{low(v.x), low(v.y), low(v.z)} : Soa3{high(v.x), high(v.y), high(v.z)};
}
// out[c] element i = in[i] element c, within each half.
inline void transpose_halves(const __m256 (&in)[4], __m256 (&out)[4]) {
    const __m256 t0 = _mm256_unpacklo_ps(in[0], in[1]), t1 = _mm256_unpacklo_ps(in[2], in[3]);
    const __m256 t2 = _mm256_unpackhi_ps(in[0], in[1]), t3 = _mm256_unpackhi_ps(in[2], in[3]);
    out[0] = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    out[1] = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    out[2] = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    out[3] = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}

}  // namespace

namespace {

template <>
struct Io<Avx> {
    static constexpr int kBlocks = 2;
    static __m256 load(const float* p, size_t stride) {
        return join(_mm_load_ps(p), _mm_load_ps(p + stride));
    }
    // transposed_rows for eight lanes at once: lane i and lane i + 4 share a register (a row of
    // each in one half, loaded in place), so the blend and the in-half transpose take one
    // instruction per two lanes and the halves need no joining. Two SSE transposes and their
    // join were half the shuffles of a step, in a kernel bound by them (the kernel's share of
    // mannequiny's frame against skinning's 17.3 -> 14.6 %). The same arithmetic per lane as SSE's.
    static void rows(const SectionTransform* table, const uint32_t* const section[2], __m256 weight,
                     __m256 rows[4][4]) {
        const float* a[8];
        for (int i = 0; i < 8; ++i)
            a[i] = &table[section[i / 4][i % 4] & ~SweepRig::kLowerBone].x.x;
        const __m256 w[4] = {_mm256_permute_ps(weight, 0x00), _mm256_permute_ps(weight, 0x55),
                             _mm256_permute_ps(weight, 0xAA), _mm256_permute_ps(weight, 0xFF)};
        for (int r = 0; r < 4; ++r) {
            __m256 v[4];
            for (int i = 0; i < 4; ++i) {
                const __m256 ra = join(_mm_loadu_ps(a[i] + 4 * r), _mm_loadu_ps(a[i + 4] + 4 * r));
                const __m256 rb = join(_mm_loadu_ps(a[i] + 4 * (kRows + r)),
                                       _mm_loadu_ps(a[i + 4] + 4 * (kRows + r)));
                v[i] = madd<Avx>(w[i], _mm256_sub_ps(rb, ra), ra);
            }
            transpose_halves(v, rows[r]);
        }
    }
    static bool contacts(const SectionTransform* table, const uint32_t* const section[2],
                         __m256 c[4]) {
        __m128 lo[4] = {}, hi[4] = {};
        const bool any_low = transposed_contacts(table, section[0], lo);
        const bool any_high = transposed_contacts(table, section[1], hi);
        if (!any_low && !any_high) return false;
        for (int k = 0; k < 4; ++k) c[k] = join(lo[k], hi[k]);
        return true;
    }
    static bool row(const SectionTransform* table, const uint32_t* const section[2], __m256 weight,
                    int row, int elements, __m256 out[4]) {
        __m128 lo[4] = {}, hi[4] = {};
        const bool any_low = transposed_row(table, section[0], low(weight), row, elements, lo);
        const bool any_high = transposed_row(table, section[1], high(weight), row, elements, hi);
        if (!any_low && !any_high) return false;
        for (int k = 0; k < 4; ++k) out[k] = join(lo[k], hi[k]);
        return true;
    }
    static void scatter(const Vec3<Avx>& s, const uint32_t* const local[2], const bool packed[2],
                        VertexOutput out, uint32_t first, uint32_t end) {
        scatter4(half(s, 0), local[0], packed[0], out, first, end);
        scatter4(half(s, 1), local[1], packed[1], out, first, end);
    }
    static Vec3<Avx> gather(const uint32_t* const local[2], VertexOutput out) {
        const Soa3 a = gather4(local[0], out), b = gather4(local[1], out);
        return {join(a.x, b.x), join(a.y, b.y), join(a.z, b.z)};
    }
};

// Records i and i + 4 share a register (one per half), so that a 4 x 4 transpose within the halves
// turns eight records into four registers of fields and back: one shuffle per two records where
// SSE's transposes of each half and their joins took three.
template <>
struct Records<Avx> {
    static void load(const float* p, __m256 (&row)[4]) {
        __m256 r[4];
        for (int i = 0; i < 4; ++i)
            r[i] = join(_mm_loadu_ps(p + 4 * i), _mm_loadu_ps(p + 16 + 4 * i));
        transpose_halves(r, row);
    }
    static void store(__m256 a, __m256 b, __m256 c, __m256 d, float* p, size_t stride) {
        const __m256 fields[4] = {a, b, c, d};
        __m256 r[4];
        transpose_halves(fields, r);
        for (int i = 0; i < 4; ++i) {
            _mm_storeu_ps(p + i * stride, low(r[i]));
            _mm_storeu_ps(p + (4 + i) * stride, high(r[i]));
        }
    }
};

}  // namespace

void fill_table_avx(const TableLimb& t, const SweepRig::RestSection* rest, SectionTransform* out) {
    fill_table_lanes<Avx>(t, rest, out);
}

SWEEPSKIN_FLATTEN void blend_section_pairs_avx(const SectionTransform* table,
                                               const SweepRig::BoundBlock* blocks, size_t pairs,
                                               uint32_t first, uint32_t end,
                                               VertexOutput out_positions,
                                               VertexOutput out_normals) {
    blend_section_blocks<Avx>(table, blocks, 2 * pairs, first, end, out_positions, out_normals);
}

SWEEPSKIN_FLATTEN void blend_seam_pairs_avx(const SectionTransform* table,
                                            const SweepRig::SeamBlock* blocks, size_t pairs,
                                            uint32_t first, uint32_t end,
                                            VertexOutput out_positions, VertexOutput out_normals) {
    blend_seam_blocks<Avx>(table, blocks, 2 * pairs, first, end, out_positions, out_normals);
}

}  // namespace sweepskin::detail
