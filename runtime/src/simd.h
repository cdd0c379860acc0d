// Internal to the runtime: the SSE2 building blocks of the vertex kernels (skinning.cpp,
// section_kernels.h): four vertices per step in structure-of-arrays form, one per lane, and the
// lane traits (Scalar, Sse) through which the sweep's kernels and section table
// (section_frames.h, section_table.h) are written for any width.
#pragma once

#include <cmath>
#include <cstddef>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace sweepskin::detail {

constexpr size_t kFloat3 = 3 * sizeof(float);  // a packed float3 stream's stride

// Internal linkage: section_blend_avx.cpp includes this built for AVX, and an out-of-line copy of
// a helper (a debug build inlines nothing) must never stand in for the SSE2 one elsewhere.
namespace {

// One lane: code written for any width (section_frames.h) runs on plain floats, the reference
// and the fallback without SSE2.
struct Scalar {
    using V = float;
    using Mask = bool;
    static constexpr int kLanes = 1;
    static V set1(float a) { return a; }
    static V zero() { return 0.0f; }
    static V add(V a, V b) { return a + b; }
    static V sub(V a, V b) { return a - b; }
    static V mul(V a, V b) { return a * b; }
    static V div(V a, V b) { return a / b; }
    static V sqrt(V a) { return std::sqrt(a); }
    static V round(V a) { return std::nearbyint(a); }  // to nearest, ties to even
    static V min(V a, V b) { return a < b ? a : b; }
    static V max(V a, V b) { return a > b ? a : b; }
    static bool greater(V a, V b) { return a > b; }
    static bool less(V a, V b) { return a < b; }
    static V select(bool mask, V a, V b) { return mask ? a : b; }
    static bool any(bool mask) { return mask; }
    static bool all(bool mask) { return mask; }
};

// Three coordinates of W::kLanes vertices.
template <class W>
struct Vec3 {
    typename W::V x, y, z;
};

template <class W>
typename W::V madd(typename W::V a, typename W::V b, typename W::V c) {
    return W::add(W::mul(a, b), c);
}

template <class W>
Vec3<W> cross(const Vec3<W>& a, const Vec3<W>& b) {
    const auto sub_mul = [](auto p, auto q, auto r, auto s) {
        return W::sub(W::mul(p, q), W::mul(r, s));
    };
    return {sub_mul(a.y, b.z, a.z, b.y), sub_mul(a.z, b.x, a.x, b.z), sub_mul(a.x, b.y, a.y, b.x)};
}

template <class W>
typename W::V dot(const Vec3<W>& a, const Vec3<W>& b) {
    return madd<W>(a.z, b.z, madd<W>(a.y, b.y, W::mul(a.x, b.x)));
}
template <class W>
Vec3<W> scaled(const Vec3<W>& a, typename W::V s) {
    return {W::mul(a.x, s), W::mul(a.y, s), W::mul(a.z, s)};
}
template <class W>
Vec3<W> plus(const Vec3<W>& a, const Vec3<W>& b) {
    return {W::add(a.x, b.x), W::add(a.y, b.y), W::add(a.z, b.z)};
}
template <class W>
Vec3<W> minus(const Vec3<W>& a, const Vec3<W>& b) {
    return {W::sub(a.x, b.x), W::sub(a.y, b.y), W::sub(a.z, b.z)};
}
template <class W>
typename W::V lerp(typename W::V a, typename W::V b, typename W::V w) {
    return madd<W>(w, W::sub(b, a), a);
}
template <class W>
Vec3<W> lerp(const Vec3<W>& a, const Vec3<W>& b, typename W::V w) {
    return {lerp<W>(a.x, b.x, w), lerp<W>(a.y, b.y, w), lerp<W>(a.z, b.z, w)};
}
template <class W>
Vec3<W> select(typename W::Mask mask, const Vec3<W>& a, const Vec3<W>& b) {
    return {W::select(mask, a.x, b.x), W::select(mask, a.y, b.y), W::select(mask, a.z, b.z)};
}

// flatten inlines every helper, which GCC's size heuristics otherwise leave as calls in large
// kernels written with these traits.
#if defined(__GNUC__)
#define SWEEPSKIN_FLATTEN __attribute__((flatten))
#else
#define SWEEPSKIN_FLATTEN
#endif

#if defined(__SSE2__)

// Each skinning kernel is compiled a second time for AVX and picked at load time (an ifunc; GCC
// and Clang on glibc) where the CPU has it: the VEX encoding's three-operand forms and unaligned
// memory operands remove the register copies and separate loads that two-operand SSE needs
// (about +10% here). AVX alone has no FMA, so both versions round identically. They are flattened
// too (SWEEPSKIN_FLATTEN alone: the sweep's kernels, which pick their width themselves).
// ThreadSanitizer builds keep one version: GCC instruments the ifunc's resolver, which runs while
// the program is relocated, before the sanitizer's runtime is up, and crashes there. So does
// clang (the fuzz build), which does not combine target_clones with flatten.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__GLIBC__) && \
    !defined(__SANITIZE_THREAD__)
#define SWEEPSKIN_KERNEL __attribute__((target_clones("avx", "default"), flatten))
#elif defined(__GNUC__)
#define SWEEPSKIN_KERNEL __attribute__((flatten))
#else
#define SWEEPSKIN_KERNEL
#endif

// Operations on one register of lanes, for the kernels written once for any width (Vec3 below;
// section_kernels.h): SSE's four lanes here, AVX's eight in section_blend_avx.cpp.
struct Sse {
    using V = __m128;
    using Mask = __m128;
    static constexpr int kLanes = 4;
    static V set1(float a) { return _mm_set1_ps(a); }
    static V zero() { return _mm_setzero_ps(); }
    static V add(V a, V b) { return _mm_add_ps(a, b); }
    static V sub(V a, V b) { return _mm_sub_ps(a, b); }
    static V mul(V a, V b) { return _mm_mul_ps(a, b); }
    static V div(V a, V b) { return _mm_div_ps(a, b); }
    static V sqrt(V a) { return _mm_sqrt_ps(a); }
    static V round(V a) { return _mm_cvtepi32_ps(_mm_cvtps_epi32(a)); }  // |a| < 2^31
    static V min(V a, V b) { return _mm_min_ps(a, b); }
    static V max(V a, V b) { return _mm_max_ps(a, b); }
    static V greater(V a, V b) { return _mm_cmpgt_ps(a, b); }
    static V less(V a, V b) { return _mm_cmplt_ps(a, b); }
    static V bit_and(V a, V b) { return _mm_and_ps(a, b); }
    static V bit_xor(V a, V b) { return _mm_xor_ps(a, b); }
    static V select(V mask, V a, V b) {
        return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
    }
    static bool any(V mask) { return _mm_movemask_ps(mask) != 0; }
    static bool all(V mask) { return _mm_movemask_ps(mask) == 0xF; }
};

using Soa3 = Vec3<Sse>;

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

// Four vertices anywhere, lane by lane: one 12-byte access each and a transpose.
inline Soa3 load4(const char* p0, const char* p1, const char* p2, const char* p3) {
    __m128 v0 = load3(p0), v1 = load3(p1), v2 = load3(p2), v3 = load3(p3);
    _MM_TRANSPOSE4_PS(v0, v1, v2, v3);
    return {v0, v1, v2};
}
inline void store4(char* p0, char* p1, char* p2, char* p3, const Soa3& s) {
    const __m128 xy_lo = _mm_unpacklo_ps(s.x, s.y);  // x0 y0 x1 y1
    const __m128 xy_hi = _mm_unpackhi_ps(s.x, s.y);  // x2 y2 x3 y3
    const __m128 z_lo = _mm_unpacklo_ps(s.z, s.z), z_hi = _mm_unpackhi_ps(s.z, s.z);
    store3(p0, _mm_movelh_ps(xy_lo, z_lo));
    store3(p1, _mm_movehl_ps(z_lo, xy_lo));
    store3(p2, _mm_movelh_ps(xy_hi, z_hi));
    store3(p3, _mm_movehl_ps(z_hi, xy_hi));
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
    return load4(p, p + stride, p + 2 * stride, p + 3 * stride);
}

inline void store4(char* p, size_t stride, const Soa3& s) {
    if (stride == kFloat3) {
        const __m128 xy_lo = _mm_unpacklo_ps(s.x, s.y);  // x0 y0 x1 y1
        const __m128 xy_hi = _mm_unpackhi_ps(s.x, s.y);  // x2 y2 x3 y3
        auto* f = reinterpret_cast<float*>(p);
        const __m128 zx = _mm_shuffle_ps(s.z, s.x, _MM_SHUFFLE(1, 1, 0, 0));     // z0 z0 x1 x1
        const __m128 yz = _mm_shuffle_ps(s.y, s.z, _MM_SHUFFLE(1, 1, 1, 1));     // y1 y1 z1 z1
        const __m128 zxy = _mm_shuffle_ps(s.z, xy_hi, _MM_SHUFFLE(3, 2, 3, 2));  // z2 z3 x3 y3
        _mm_storeu_ps(f, _mm_shuffle_ps(xy_lo, zx, _MM_SHUFFLE(2, 0, 1, 0)));
        _mm_storeu_ps(f + 4, _mm_shuffle_ps(yz, xy_hi, _MM_SHUFFLE(1, 0, 2, 0)));
        _mm_storeu_ps(f + 8, _mm_shuffle_ps(zxy, zxy, _MM_SHUFFLE(1, 3, 2, 0)));
        return;
    }
    store4(p, p + stride, p + 2 * stride, p + 3 * stride, s);
}

// The unit normal n through the 3x3 matrix of columns a0, a1, a2: its cofactor matrix (det times
// the inverse transpose) has the columns a1 x a2, a2 x a0, a0 x a1, so
//   r = nx (a1 x a2) + ny (a2 x a0) + nz (a0 x a1) = a2 x (ny a0 - nx a1) + nz (a0 x a1),
// which needs two cross products instead of three, and det = a2 . (a0 x a1) comes free.
// Negated where the matrix mirrors (det < 0) so that it stays outward; a degenerate matrix keeps
// n. Full precision sqrt and divide rather than rsqrtps, whose approximation differs between
// vendors.
template <class W>
Vec3<W> cofactor_normal(const Vec3<W>& a0, const Vec3<W>& a1, const Vec3<W>& a2, const Vec3<W>& n) {
    const Vec3<W> u = {W::sub(W::mul(n.y, a0.x), W::mul(n.x, a1.x)),
                       W::sub(W::mul(n.y, a0.y), W::mul(n.x, a1.y)),
                       W::sub(W::mul(n.y, a0.z), W::mul(n.x, a1.z))};
    const Vec3<W> a01 = cross(a0, a1), a2u = cross(a2, u);
    const Vec3<W> r = {madd<W>(n.z, a01.x, a2u.x), madd<W>(n.z, a01.y, a2u.y),
                       madd<W>(n.z, a01.z, a2u.z)};
    const auto det = madd<W>(a2.z, a01.z, madd<W>(a2.y, a01.y, W::mul(a2.x, a01.x)));
    const auto len2 = madd<W>(r.z, r.z, madd<W>(r.y, r.y, W::mul(r.x, r.x)));
    const auto flip = W::bit_and(W::less(det, W::zero()), W::set1(-0.0f));
    const auto scale = W::bit_xor(W::div(W::set1(1.0f), W::sqrt(len2)), flip);
    const Vec3<W> on = {W::mul(r.x, scale), W::mul(r.y, scale), W::mul(r.z, scale)};
    const auto valid = W::greater(len2, W::zero());
    if (W::all(valid)) return on;
    return {W::select(valid, on.x, n.x), W::select(valid, on.y, n.y), W::select(valid, on.z, n.z)};
}

// A tangent's xyz through the 3x3 matrix of columns a0, a1, a2, unit (a degenerate matrix keeps
// t), and -0.0 in the lanes where the matrix mirrors, to flip their w with (transform_tangent in
// vertex_stream.h is the formula).
struct TangentLanes {
    Soa3 xyz;
    __m128 w_flip;
};
inline TangentLanes tangent_through(const Soa3& a0, const Soa3& a1, const Soa3& a2, const Soa3& t) {
    const Soa3 r = plus(plus(scaled(a0, t.x), scaled(a1, t.y)), scaled(a2, t.z));
    const __m128 det = dot(a2, cross(a0, a1));
    const __m128 len2 = dot(r, r);
    const __m128 valid = Sse::greater(len2, Sse::zero());
    const Soa3 unit = scaled(r, Sse::div(Sse::set1(1.0f), Sse::sqrt(len2)));
    return {select<Sse>(valid, unit, t),
            Sse::bit_and(Sse::bit_and(Sse::less(det, Sse::zero()), valid), Sse::set1(-0.0f))};
}

#endif  // __SSE2__

}  // namespace

}  // namespace sweepskin::detail
