#include "sweepskin/skinning.h"

#include "simd.h"
#include "vertex_stream.h"

#include <cmath>
#include <cstring>

#include <glm/geometric.hpp>
#include <glm/gtc/type_ptr.hpp>

namespace sweepskin {
namespace {

using detail::kFloat3;
using detail::Window;

// True when every index is below `joints`. run() validates on every call, so this pass is
// vectorized: a saturating subtract of the largest valid index leaves a non-zero lane exactly
// where an index is out of range, and the lanes are OR-ed without a branch per element.
bool indices_in_range(const uint16_t* indices, size_t n, size_t joints) {
    if (joints > 0xFFFF) return true;  // every uint16_t is a valid index
    const uint16_t last = static_cast<uint16_t>(joints - 1);
    size_t i = 0;
    uint16_t over = 0;
#if defined(__SSE2__)
    const __m128i limit = _mm_set1_epi16(static_cast<short>(last));
    __m128i over4[4] = {_mm_setzero_si128(), _mm_setzero_si128(), _mm_setzero_si128(),
                        _mm_setzero_si128()};
    const auto* p = reinterpret_cast<const __m128i*>(indices);
    for (; i + 32 <= n; i += 32, p += 4)
        for (int k = 0; k < 4; ++k)
            over4[k] = _mm_or_si128(over4[k], _mm_subs_epu16(_mm_loadu_si128(p + k), limit));
    for (; i + 8 <= n; i += 8, ++p)
        over4[0] = _mm_or_si128(over4[0], _mm_subs_epu16(_mm_loadu_si128(p), limit));
    const __m128i any =
        _mm_or_si128(_mm_or_si128(over4[0], over4[1]), _mm_or_si128(over4[2], over4[3]));
    if (_mm_movemask_epi8(_mm_cmpeq_epi16(any, _mm_setzero_si128())) != 0xFFFF) return false;
#endif
    for (; i < n; ++i) over |= static_cast<uint16_t>(indices[i] > last);
    return over == 0;
}

}  // namespace

bool SkinningJob::validate() const {
    if (influences > 8 || joint_matrices.empty()) return false;
    if (vertex_count == 0) return true;
    if (!detail::streams_hold(*this, vertex_count)) return false;
    if (influences == 0) return true;
    const size_t n = vertex_count * influences;
    if (joint_indices.size < n || joint_weights.size < n) return false;
    return indices_in_range(joint_indices.data, n, joint_matrices.size);
}

#if defined(__SSE2__)
namespace {

using detail::cofactor_normal;
using detail::load4;
using detail::madd;
using detail::Soa3;
using detail::Soa34;
using detail::store4;
using detail::tangent_through;
using detail::TangentLanes;

// Four vertices per step in structure-of-arrays form (one vertex per SIMD lane), as in
// data-oriented skinning: each joint blend is done per vertex on 16-byte rows, then the four
// blended matrices are transposed so that transforming positions and normals is purely
// lane-wise. A vertex therefore gets the same bits in whichever lane or block it lands, and
// splitting a mesh into ranges cannot change the result.

// The streams as byte pointers; in_n is null when there are no normals, in_t when there are no
// tangents.
struct Streams {
    const char* in_p;
    size_t in_p_stride;
    const char* in_n;
    size_t in_n_stride;
    const char* in_t;
    size_t in_t_stride;
    char* out_p;
    size_t out_p_stride;
    char* out_n;
    size_t out_n_stride;
    char* out_t;
    size_t out_t_stride;
};

// What a kernel writes: positions, and normals, and tangents.
enum Attributes { kPositions, kNormals, kTangents };

// The four vertices of a step, lane i holding vertex at[i]: consecutive ones (within a run of
// a window) take load4/store4's packed path where a stream is packed; others (a step that spans
// runs) go lane by lane, one 12-byte access each. The arithmetic is the same either way.
struct Consecutive {
    size_t v;
    size_t operator[](size_t i) const { return v + i; }
};
struct Scattered {
    const size_t* v;  // four vertices
    size_t operator[](size_t i) const { return v[i]; }
};

inline Soa3 load_lanes(const char* base, size_t stride, Consecutive at) {
    return load4(base + at.v * stride, stride);
}
inline Soa3 load_lanes(const char* base, size_t stride, Scattered at) {
    return load4(base + at[0] * stride, base + at[1] * stride, base + at[2] * stride,
                 base + at[3] * stride);
}
inline void store_lanes(char* base, size_t stride, Consecutive at, const Soa3& s) {
    store4(base + at.v * stride, stride, s);
}
inline void store_lanes(char* base, size_t stride, Scattered at, const Soa3& s) {
    store4(base + at[0] * stride, base + at[1] * stride, base + at[2] * stride,
           base + at[3] * stride, s);
}

// Skins the vertices at[0..3]. All inputs are loaded before any output is stored, so in-place
// normals and tangents (out == in) read their own old values.
template <Attributes kAttributes, typename Lanes>
inline void skin4(const Soa34& s, const Streams& io, Lanes at) {
    const auto& m = s.m;
    const Soa3 p = load_lanes(io.in_p, io.in_p_stride, at);
    const Soa3 op = {madd(m[0][2], p.z, madd(m[0][1], p.y, madd(m[0][0], p.x, m[0][3]))),
                     madd(m[1][2], p.z, madd(m[1][1], p.y, madd(m[1][0], p.x, m[1][3]))),
                     madd(m[2][2], p.z, madd(m[2][1], p.y, madd(m[2][0], p.x, m[2][3])))};
    if constexpr (kAttributes == kPositions) {
        store_lanes(io.out_p, io.out_p_stride, at, op);
        return;
    }

    const Soa3 a0{m[0][0], m[1][0], m[2][0]}, a1{m[0][1], m[1][1], m[2][1]},
        a2{m[0][2], m[1][2], m[2][2]};
    const Soa3 n = load_lanes(io.in_n, io.in_n_stride, at);
    const Soa3 on = cofactor_normal(a0, a1, a2, n);
    if constexpr (kAttributes == kTangents) {
        // The handedness w rides along lane by lane, flipped where the matrix mirrors.
        alignas(16) float w[4], flip[4];
        for (size_t i = 0; i < 4; ++i)
            std::memcpy(&w[i], io.in_t + at[i] * io.in_t_stride + kFloat3, sizeof(float));
        const TangentLanes ot =
            tangent_through(a0, a1, a2, load_lanes(io.in_t, io.in_t_stride, at));
        _mm_store_ps(flip, _mm_xor_ps(_mm_load_ps(w), ot.w_flip));
        store_lanes(io.out_t, io.out_t_stride, at, ot.xyz);
        for (size_t i = 0; i < 4; ++i)
            std::memcpy(io.out_t + at[i] * io.out_t_stride + kFloat3, &flip[i], sizeof(float));
    }
    store_lanes(io.out_p, io.out_p_stride, at, op);
    store_lanes(io.out_n, io.out_n_stride, at, on);
}

// The last 1..3 vertices v[0..rest) run through the same four-lane code on a local packed copy
// (the blend of the last vertex fills the spare lanes), so they get exactly the bits a full step
// would give. Out of line: it runs once per call, and inlining it would double every kernel's
// code.
template <Attributes kAttributes>
[[gnu::noinline]] void skin_tail(const Soa34& s, const Streams& io, const size_t* v, size_t rest) {
    constexpr size_t kFloat4 = 4 * sizeof(float);
    alignas(16) float in_p[12] = {}, in_n[12] = {}, in_t[16] = {}, out_p[12], out_n[12], out_t[16];
    for (size_t i = 0; i < rest; ++i) {
        std::memcpy(in_p + 3 * i, io.in_p + v[i] * io.in_p_stride, kFloat3);
        if constexpr (kAttributes >= kNormals)
            std::memcpy(in_n + 3 * i, io.in_n + v[i] * io.in_n_stride, kFloat3);
        if constexpr (kAttributes == kTangents)
            std::memcpy(in_t + 4 * i, io.in_t + v[i] * io.in_t_stride, kFloat4);
    }
    const auto in = [](const float* f) { return reinterpret_cast<const char*>(f); };
    const auto out = [](float* f) { return reinterpret_cast<char*>(f); };
    const Streams local = {in(in_p),   kFloat3, in(in_n),   kFloat3, in(in_t),   kFloat4,
                           out(out_p), kFloat3, out(out_n), kFloat3, out(out_t), kFloat4};
    skin4<kAttributes>(s, local, Consecutive{0});
    for (size_t i = 0; i < rest; ++i) {
        std::memcpy(io.out_p + v[i] * io.out_p_stride, out_p + 3 * i, kFloat3);
        if constexpr (kAttributes >= kNormals)
            std::memcpy(io.out_n + v[i] * io.out_n_stride, out_n + 3 * i, kFloat3);
        if constexpr (kAttributes == kTangents)
            std::memcpy(io.out_t + v[i] * io.out_t_stride, out_t + 4 * i, kFloat4);
    }
}

// The window's vertices four to a step, in order and across its runs: step(Consecutive) within
// a run, step(Scattered) for four that span runs (a partial step costs a whole one, so a run's
// last vertices fill their step with the next run's first), and tail(v, rest) for the window's
// last 1..3, v[rest..4) repeating v[rest - 1].
template <typename Step, typename Tail>
inline void for_each_step(const Window& window, Step&& step, Tail&& tail) {
    size_t lanes[4], n = 0;  // a step that spans runs, its first n vertices so far
    window.for_each([&](size_t begin, size_t end) {
        size_t v = begin;
        if (n > 0) {
            while (n < 4 && v < end) lanes[n++] = v++;
            if (n < 4) return;
            step(Scattered{lanes});
            n = 0;
        }
        for (; v + 4 <= end; v += 4) step(Consecutive{v});
        while (v < end) lanes[n++] = v++;
    });
    if (n == 0) return;
    for (size_t i = n; i < 4; ++i) lanes[i] = lanes[n - 1];
    tail(lanes, n);
}

// w[k] in every lane, for k < count (at most 8). Groups of four are one load and pshufd, which
// (unlike shufps) does not overwrite its source, so SSE2 needs no register copies.
inline void splat_weights(const float* w, uint32_t count, __m128 (&wk)[8]) {
    uint32_t k = 0;
    for (; k + 4 <= count; k += 4) {
        const __m128i g = _mm_loadu_si128(reinterpret_cast<const __m128i*>(w + k));
        wk[k] = _mm_castsi128_ps(_mm_shuffle_epi32(g, _MM_SHUFFLE(0, 0, 0, 0)));
        wk[k + 1] = _mm_castsi128_ps(_mm_shuffle_epi32(g, _MM_SHUFFLE(1, 1, 1, 1)));
        wk[k + 2] = _mm_castsi128_ps(_mm_shuffle_epi32(g, _MM_SHUFFLE(2, 2, 2, 2)));
        wk[k + 3] = _mm_castsi128_ps(_mm_shuffle_epi32(g, _MM_SHUFFLE(3, 3, 3, 3)));
    }
    for (; k < count; ++k) wk[k] = _mm_set1_ps(w[k]);
}

// The joint matrices as rows of their 3x4 affine part, transposed once per run into a stack
// array: a blend then reads three aligned 16-byte rows per influence instead of four columns
// (the 3x4 bone-matrix layout of GPU skinning). 256 joints cover common skins in 12 KB.
class RowPalette {
  public:
    static constexpr size_t kMaxJoints = 256;

    explicit RowPalette(Span<const glm::mat4> joints) {
        for (size_t i = 0; i < joints.size; ++i) {
            const float* m = glm::value_ptr(joints[i]);
            __m128 c0 = _mm_loadu_ps(m), c1 = _mm_loadu_ps(m + 4), c2 = _mm_loadu_ps(m + 8),
                   c3 = _mm_loadu_ps(m + 12);
            _MM_TRANSPOSE4_PS(c0, c1, c2, c3);
            rows_[i][0] = c0, rows_[i][1] = c1, rows_[i][2] = c2;
        }
    }

    // Rows of sum_k w_k * M[j_k] (k < count) into out[0..2].
    void blend(const uint16_t* j, const float* w, uint32_t count, __m128 (&out)[4]) const {
        __m128 wk[8];
        splat_weights(w, count, wk);
        for (int r = 0; r < 3; ++r) out[r] = _mm_mul_ps(rows_[j[0]][r], wk[0]);
        for (uint32_t k = 1; k < count; ++k)
            for (int r = 0; r < 3; ++r) out[r] = madd(rows_[j[k]][r], wk[k], out[r]);
    }

    // Row r of vertex i is aos[i][r]; one 4x4 transpose per row.
    static Soa34 to_soa(const __m128 (&aos)[4][4]) {
        Soa34 s;
        for (int r = 0; r < 3; ++r) {
            __m128 a = aos[0][r], b = aos[1][r], c = aos[2][r], d = aos[3][r];
            _MM_TRANSPOSE4_PS(a, b, c, d);
            s.m[r][0] = a, s.m[r][1] = b, s.m[r][2] = c, s.m[r][3] = d;
        }
        return s;
    }

  private:
    __m128 rows_[kMaxJoints][3];
};

// Larger skins blend the column-major glm matrices where they are: four columns per influence.
class ColumnPalette {
  public:
    explicit ColumnPalette(Span<const glm::mat4> joints) : joints_(glm::value_ptr(joints[0])) {}

    // Columns of sum_k w_k * M[j_k] (k < count) into out[0..3]; the w lanes are never read.
    void blend(const uint16_t* j, const float* w, uint32_t count, __m128 (&out)[4]) const {
        __m128 wk[8];
        splat_weights(w, count, wk);
        const float* m = joints_ + 16 * size_t(j[0]);
        for (int c = 0; c < 4; ++c) out[c] = _mm_mul_ps(_mm_loadu_ps(m + 4 * c), wk[0]);
        for (uint32_t k = 1; k < count; ++k) {
            m = joints_ + 16 * size_t(j[k]);
            for (int c = 0; c < 4; ++c) out[c] = madd(_mm_loadu_ps(m + 4 * c), wk[k], out[c]);
        }
    }

    // Column c of vertex i is aos[i][c]; one 4x4 transpose per column, its w row dropped.
    static Soa34 to_soa(const __m128 (&aos)[4][4]) {
        Soa34 s;
        for (int c = 0; c < 4; ++c) {
            __m128 x = aos[0][c], y = aos[1][c], z = aos[2][c], w = aos[3][c];
            _MM_TRANSPOSE4_PS(x, y, z, w);
            s.m[0][c] = x, s.m[1][c] = y, s.m[2][c] = z;
        }
        return s;
    }

  private:
    const float* joints_;
};

// kInfluences is the influence count, or kAnyCount for job.influences read at run time.
constexpr uint32_t kAnyCount = 0;

template <uint32_t kInfluences, Attributes kAttributes, typename Palette>
SWEEPSKIN_KERNEL void skin_blended(const SkinningJob& job, const Streams& io,
                                   const Window& window) {
    // Local copies: the output stores could alias the job as far as the compiler knows, and the
    // palette on this frame is addressed off the stack pointer, without a base register.
    const Palette palette(job.joint_matrices);
    const uint16_t* const joints = job.joint_indices.data;
    const float* const weights = job.joint_weights.data;
    const uint32_t influences = kInfluences != kAnyCount ? kInfluences : job.influences;
    // The blended matrices of vertices at[0..3].
    const auto blend4 = [&](auto at) {
        __m128 aos[4][4];
        for (size_t i = 0; i < 4; ++i)
            palette.blend(joints + at[i] * influences, weights + at[i] * influences, influences,
                          aos[i]);
        return Palette::to_soa(aos);
    };
    for_each_step(
        window, [&](auto at) { skin4<kAttributes>(blend4(at), io, at); },
        [&](const size_t* v, size_t rest) {
            skin_tail<kAttributes>(blend4(Scattered{v}), io, v, rest);
        });
}

// influences == 0: one matrix for every vertex, broadcast to SoA once.
template <Attributes kAttributes>
SWEEPSKIN_KERNEL void skin_rigid(const SkinningJob& job, const Streams& io, const Window& window) {
    const glm::mat4& m = job.joint_matrices[0];
    Soa34 s;
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c) s.m[r][c] = _mm_set1_ps(m[c][r]);
    for_each_step(
        window, [&](auto at) { skin4<kAttributes>(s, io, at); },
        [&](const size_t* v, size_t rest) { skin_tail<kAttributes>(s, io, v, rest); });
}

template <Attributes kAttributes>
void skin(const SkinningJob& job, const Streams& io, const Window& window) {
    // Kernels specialized for the common counts (glTF's JOINTS_0 and JOINTS_0/1 give 4 and 8)
    // unroll the blend, which a run-time loop makes 15-25% slower; 5 to 7 influences and skins
    // beyond the stack palette share such a loop, to bound the code size.
    if (job.influences == 0) return skin_rigid<kAttributes>(job, io, window);
    if (job.joint_matrices.size > RowPalette::kMaxJoints)
        return skin_blended<kAnyCount, kAttributes, ColumnPalette>(job, io, window);
    switch (job.influences) {
        case 1:
            return skin_blended<1, kAttributes, RowPalette>(job, io, window);
        case 2:
            return skin_blended<2, kAttributes, RowPalette>(job, io, window);
        case 3:
            return skin_blended<3, kAttributes, RowPalette>(job, io, window);
        case 4:
            return skin_blended<4, kAttributes, RowPalette>(job, io, window);
        case 8:
            return skin_blended<8, kAttributes, RowPalette>(job, io, window);
        default:
            return skin_blended<kAnyCount, kAttributes, RowPalette>(job, io, window);
    }
}

}  // namespace

namespace detail {

bool skin_window(const SkinningJob& job, const Window& window) {
    if (!job.validate()) return false;
    if (job.vertex_count == 0) return true;
    const auto in = [](const VertexInput& s) { return reinterpret_cast<const char*>(s.data); };
    const auto out = [](const VertexOutput& s) { return reinterpret_cast<char*>(s.data); };
    const Streams io = {in(job.in_positions),   job.in_positions.stride,  in(job.in_normals),
                        job.in_normals.stride,  in(job.in_tangents),      job.in_tangents.stride,
                        out(job.out_positions), job.out_positions.stride, out(job.out_normals),
                        job.out_normals.stride, out(job.out_tangents),    job.out_tangents.stride};
    if (io.in_t)
        skin<kTangents>(job, io, window);
    else if (io.in_n)
        skin<kNormals>(job, io, window);
    else
        skin<kPositions>(job, io, window);
    return true;
}

}  // namespace detail

#else  // portable scalar fallback

namespace {

using detail::load;
using detail::load_tangent;
using detail::store;
using detail::store_tangent;

inline glm::vec3 transform_normal(const glm::mat3& m, const glm::vec3& n) {
    const glm::vec3 r = detail::cofactor_normal(m, n);
    const float len2 = glm::dot(r, r);
    return len2 > 0.0f ? r / std::sqrt(len2) : n;
}

}  // namespace

namespace detail {

bool skin_window(const SkinningJob& job, const Window& window) {
    if (!job.validate()) return false;
    const bool normals = job.in_normals.data != nullptr;
    const bool tangents = job.in_tangents.data != nullptr;
    const uint32_t influences = job.influences;
    window.for_each([&](size_t begin, size_t end) {
        for (size_t v = begin; v < end; ++v) {
            glm::mat4 m = job.joint_matrices[0];
            if (influences > 0) {
                const uint16_t* j = job.joint_indices.data + v * influences;
                const float* w = job.joint_weights.data + v * influences;
                m = job.joint_matrices[j[0]] * w[0];
                for (uint32_t k = 1; k < influences; ++k) m += job.joint_matrices[j[k]] * w[k];
            }
            const glm::vec3 n = normals ? load(job.in_normals, v) : glm::vec3(0.0f);
            const glm::vec4 t = tangents ? load_tangent(job.in_tangents, v) : glm::vec4(0.0f);
            store(job.out_positions, v, glm::vec3(m * glm::vec4(load(job.in_positions, v), 1.0f)));
            if (normals) store(job.out_normals, v, transform_normal(glm::mat3(m), n));
            if (tangents)
                store_tangent(job.out_tangents, v, detail::transform_tangent(glm::mat3(m), t));
        }
    });
    return true;
}

}  // namespace detail

#endif

bool SkinningJob::run() const {
    const VertexRange all = {0, uint32_t(vertex_count)};
    return detail::skin_window(*this, {{&all, 1}, 0, vertex_count});
}

}  // namespace sweepskin
