// Internal to the runtime: the SSE2 building blocks of the vertex kernels (skinning.cpp,
// section_blend.cpp): four vertices per step in structure-of-arrays form, one per lane.
#pragma once

#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sweepskin::detail {

constexpr size_t kFloat3 = 3 * sizeof(float);  // a packed float3 stream's stride

#if defined(__SSE2__)

// Each kernel is compiled a second time for AVX and picked at load time (an ifunc; GCC and
// Clang on glibc) where the CPU has it: the VEX encoding's three-operand forms and unaligned
// memory operands remove the register copies and separate loads that two-operand SSE needs
// (about +10% here). AVX alone has no FMA, so both versions round identically. flatten inlines
// every helper, which GCC's size heuristics otherwise leave as calls in these large kernels.
#if defined(__GNUC__) && defined(__x86_64__) && defined(__GLIBC__)
#define SWEEPSKIN_KERNEL __attribute__((target_clones("avx", "default"), flatten))
#elif defined(__GNUC__)
#define SWEEPSKIN_KERNEL __attribute__((flatten))
#else
#define SWEEPSKIN_KERNEL
#endif

// Three coordinates of four vertices.
struct Soa3 {
    __m128 x, y, z;
};

// Element (row, column) of four vertices' blended matrices. Only the 3x4 affine part is kept:
// the last row of a joint matrix does not reach a position or a normal.
struct Soa34 {
    __m128 m[3][4];
};

inline __m128 madd(__m128 a, __m128 b, __m128 c) {
    return _mm_add_ps(_mm_mul_ps(a, b), c);
}

// Exactly 12 bytes, so that interleaved attributes and neighbouring vertices are never touched
// (with movq/movss: the 8-byte accesses of _mm_loadl_epi64 are declared unaligned).
inline __m128 load3(const char* p) {
    const __m128 xy = _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(p)));
    return _mm_movelh_ps(xy, _mm_load_ss(reinterpret_cast<const float*>(p) + 2));
}
inline void store3(char* p, __m128 v) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(p), _mm_castps_si128(v));
    _mm_store_ss(reinterpret_cast<float*>(p) + 2, _mm_movehl_ps(v, v));
}

// Four consecutive vertices. A packed stream (stride 12, the common case) is read as the three
// 16-byte words x0y0z0x1 y1z1x2y2 z2x3y3z3 and shuffled to SoA, the AoS-to-SoA conversion of
// Intel's "3D Vector Normalization Using 256-Bit Intel AVX" at SSE width; other strides gather.
inline Soa3 load4(const char* p, size_t stride) {
    if (stride == kFloat3) {
        const auto* f = reinterpret_cast<const float*>(p);
        const __m128 a = _mm_loadu_ps(f), b = _mm_loadu_ps(f + 4), c = _mm_loadu_ps(f + 8);
        const __m128 t = _mm_shuffle_ps(b, c, _MM_SHUFFLE(2, 1, 3, 2));  // x2 y2 x3 y3
        const __m128 u = _mm_shuffle_ps(a, b, _MM_SHUFFLE(1, 0, 2, 1));  // y0 z0 y1 z1
        return {_mm_shuffle_ps(a, t, _MM_SHUFFLE(2, 0, 3, 0)),
                _mm_shuffle_ps(u, t, _MM_SHUFFLE(3, 1, 2, 0)),
                _mm_shuffle_ps(u, c, _MM_SHUFFLE(3, 0, 3, 1))};
    }
    __m128 v0 = load3(p), v1 = load3(p + stride), v2 = load3(p + 2 * stride),
           v3 = load3(p + 3 * stride);
    _MM_TRANSPOSE4_PS(v0, v1, v2, v3);
    return {v0, v1, v2};
}

inline void store4(char* p, size_t stride, const Soa3& s) {
    const __m128 xy_lo = _mm_unpacklo_ps(s.x, s.y);  // x0 y0 x1 y1
    const __m128 xy_hi = _mm_unpackhi_ps(s.x, s.y);  // x2 y2 x3 y3
    if (stride == kFloat3) {
        auto* f = reinterpret_cast<float*>(p);
        const __m128 zx = _mm_shuffle_ps(s.z, s.x, _MM_SHUFFLE(1, 1, 0, 0));     // z0 z0 x1 x1
        const __m128 yz = _mm_shuffle_ps(s.y, s.z, _MM_SHUFFLE(1, 1, 1, 1));     // y1 y1 z1 z1
        const __m128 zxy = _mm_shuffle_ps(s.z, xy_hi, _MM_SHUFFLE(3, 2, 3, 2));  // z2 z3 x3 y3
        _mm_storeu_ps(f, _mm_shuffle_ps(xy_lo, zx, _MM_SHUFFLE(2, 0, 1, 0)));
        _mm_storeu_ps(f + 4, _mm_shuffle_ps(yz, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));
        _mm_storeu_ps(f + 8, _mm_shuffle_ps(zxy, zxy, _MM_SHUFFLE(1, 3, 2, 0)));
        return;
    }
    const __m128 z_lo = _mm_unpacklo_ps(s.z, s.z), z_hi = _mm_unpackhi_ps(s.z, s.z);
    store3(p, _mm_movelh_ps(xy_lo, z_lo));
    store3(p + stride, _mm_movehl_ps(z_lo, xy_lo));
    store3(p + 2 * stride, _mm_movelh_ps(xy_hi, z_hi));
    store3(p + 3 * stride, _mm_movehl_ps(z_hi, xy_hi));
}

inline Soa3 cross(const Soa3& a, const Soa3& b) {
    const auto sub_mul = [](__m128 p, __m128 q, __m128 r, __m128 s) {
        return _mm_sub_ps(_mm_mul_ps(p, q), _mm_mul_ps(r, s));
    };
    return {sub_mul(a.y, b.z, a.z, b.y), sub_mul(a.z, b.x, a.x, b.z), sub_mul(a.x, b.y, a.y, b.x)};
}

// The unit normal n through the 3x3 matrix of columns a0, a1, a2: its cofactor matrix (det times
// the inverse transpose) has the columns a1 x a2, a2 x a0, a0 x a1, so
//   r = nx (a1 x a2) + ny (a2 x a0) + nz (a0 x a1) = a2 x (ny a0 - nx a1) + nz (a0 x a1),
// which needs two cross products instead of three, and det = a2 . (a0 x a1) comes free.
// Negated where the matrix mirrors (det < 0) so that it stays outward; a degenerate matrix keeps
// n. Full precision sqrt and divide rather than rsqrtps, whose approximation differs between
// vendors.
inline Soa3 cofactor_normal4(const Soa3& a0, const Soa3& a1, const Soa3& a2, const Soa3& n) {
    const Soa3 u = {_mm_sub_ps(_mm_mul_ps(n.y, a0.x), _mm_mul_ps(n.x, a1.x)),
                    _mm_sub_ps(_mm_mul_ps(n.y, a0.y), _mm_mul_ps(n.x, a1.y)),
                    _mm_sub_ps(_mm_mul_ps(n.y, a0.z), _mm_mul_ps(n.x, a1.z))};
    const Soa3 a01 = cross(a0, a1), a2u = cross(a2, u);
    const Soa3 r = {madd(n.z, a01.x, a2u.x), madd(n.z, a01.y, a2u.y), madd(n.z, a01.z, a2u.z)};
    const __m128 det = madd(a2.z, a01.z, madd(a2.y, a01.y, _mm_mul_ps(a2.x, a01.x)));
    const __m128 len2 = madd(r.z, r.z, madd(r.y, r.y, _mm_mul_ps(r.x, r.x)));
    const __m128 zero = _mm_setzero_ps();
    const __m128 flip = _mm_and_ps(_mm_cmplt_ps(det, zero), _mm_set1_ps(-0.0f));
    const __m128 scale = _mm_xor_ps(_mm_div_ps(_mm_set1_ps(1.0f), _mm_sqrt_ps(len2)), flip);
    const Soa3 on = {_mm_mul_ps(r.x, scale), _mm_mul_ps(r.y, scale), _mm_mul_ps(r.z, scale)};
    const __m128 valid = _mm_cmpgt_ps(len2, zero);
    if (_mm_movemask_ps(valid) == 0xF) return on;
    const auto pick = [valid](__m128 a, __m128 b) {
        return _mm_or_ps(_mm_and_ps(valid, a), _mm_andnot_ps(valid, b));
    };
    return {pick(on.x, n.x), pick(on.y, n.y), pick(on.z, n.z)};
}

#endif  // __SSE2__

}  // namespace sweepskin::detail
