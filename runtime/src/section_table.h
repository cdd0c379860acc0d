// Internal to the runtime: one limb's per-frame section table (SectionTransform, sweep_deformer.h)
// W::kLanes consecutive entries at a time: the posed planes (section_frames.h) with the limb's
// controls and volume bulge folded in. section_blend.cpp runs it at SSE's width, or AVX's where
// the CPU has it (section_blend_avx.cpp); every lane does the same arithmetic at every width.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstring>

#include "section_frames.h"
#include "section_kernels.h"
#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin::detail {

// How the twist widening counts a twisted span's loss (fill_table_lanes): with the diagonals of its
// split quads, as the sweep draws by default; with the rings' own edges only; not at all. The
// volume option eases the first toward the others where it overshoots the limb's volume.
enum class Widening : uint8_t { diagonals, rings, none };

// What one limb's table is made from, besides its rest sections: plain numbers (see PlaneBasis).
struct TableLimb {
    PlaneBasis basis;
    LimbControls controls;
    float bulge = 0.0f;  // the volume option's gain
    Widening widening = Widening::diagonals;
    float scale[2] = {1, 1};           // LimbPose::scale
    float axis[3] = {0, 0, 0};         // LimbPose::bend_axis
    float contact[4] = {0, 0, 0, 0};   // SectionTransform::contact
    float to_unit = 0.0f;              // 1 / the fan's distance from the hinge line to the skeleton
    float arc[kSectionsPerLimb] = {};  // each entry's rest arc length
    const float* share = nullptr;      // kSectionsPerLimb: SweepRig::twist_shares
    const SweepRig::TwistChords* twist_chords = nullptr;  // kSectionsPerLimb
    const float* twist_diagonals = nullptr;  // kSectionsPerLimb: those the twist's way turns
};

// The whole table of one limb: `rest` and `out` hold kSectionsPerLimb entries. Eight lanes where
// the CPU has AVX and set_kernel_lanes (section_blend.h) allows them, else four (one without
// SSE2); the entries get the same bits at every width.
void fill_table(const TableLimb& t, const SweepRig::RestSection* rest, SectionTransform* out);
#if defined(SWEEPSKIN_AVX_KERNELS)
void fill_table_avx(const TableLimb& t, const SweepRig::RestSection* rest, SectionTransform* out);
#endif

namespace {

// How W's lanes meet memory: W records of four floats, one per lane, read as four registers
// (field f of every lane in row[f]), and written back `stride` floats apart.
template <class W>
struct Records;

template <>
struct Records<Scalar> {
    static void load(const float* p, float (&row)[4]) { std::memcpy(row, p, sizeof(row)); }
    static void store(float a, float b, float c, float d, float* p, size_t) {
        p[0] = a, p[1] = b, p[2] = c, p[3] = d;
    }
};

#if defined(__SSE2__)
template <>
struct Records<Sse> {
    static void load(const float* p, __m128 (&row)[4]) {
        __m128 a = _mm_loadu_ps(p), b = _mm_loadu_ps(p + 4), c = _mm_loadu_ps(p + 8),
               d = _mm_loadu_ps(p + 12);
        _MM_TRANSPOSE4_PS(a, b, c, d);
        row[0] = a, row[1] = b, row[2] = c, row[3] = d;
    }
    static void store(__m128 a, __m128 b, __m128 c, __m128 d, float* p, size_t stride) {
        _MM_TRANSPOSE4_PS(a, b, c, d);
        _mm_storeu_ps(p, a), _mm_storeu_ps(p + stride, b), _mm_storeu_ps(p + 2 * stride, c);
        _mm_storeu_ps(p + 3 * stride, d);
    }
};
#endif

template <class W>
SWEEPSKIN_FLATTEN void fill_table_lanes(const TableLimb& t, const SweepRig::RestSection* rest,
                                        SectionTransform* out) {
    using V = typename W::V;
    using Vec = Vec3<W>;
    static_assert(kSectionsPerLimb % W::kLanes == 0 && sizeof(SweepRig::RestSection) == 16 &&
                  sizeof(SweepRig::TwistChords) == 16);
    constexpr float kPi = 3.14159265358979f;
    const LimbControls& controls = t.controls;
    const SectionBasis<W> basis(t.basis);
    const Vec axis = {W::set1(t.axis[0]), W::set1(t.axis[1]), W::set1(t.axis[2])};
    const Vec hinge = basis.hinge;
    const V one = W::set1(1.0f);
    const bool contact = t.contact[0] != 0.0f || t.contact[1] != 0.0f || t.contact[2] != 0.0f;
    // The controls scale the ellipse, not the detail (SectionTransform::detail).
    const bool shaped = controls.scale != 1.0f || controls.scale_x != 1.0f ||
                        controls.scale_y != 1.0f || controls.muscle != 0.0f;
    V detail[2] = {W::zero(), W::zero()};
    const auto store = [&](uint32_t k, const Vec& tx, const Vec& ty, const Vec& normal,
                           const Vec& origin, V stretch0, V stretch_x, V stretch_y,
                           const V(&lift)[4]) {
        constexpr size_t kStride = sizeof(SectionTransform) / sizeof(float);
        Records<W>::store(tx.x, tx.y, tx.z, stretch0, &out[k].x.x, kStride);
        Records<W>::store(ty.x, ty.y, ty.z, stretch_x, &out[k].y.x, kStride);
        Records<W>::store(normal.x, normal.y, normal.z, stretch_y, &out[k].normal.x, kStride);
        const V extras =
            contact || shaped ? one : W::select(W::greater(lift[3], W::zero()), one, W::zero());
        Records<W>::store(origin.x, origin.y, origin.z, extras, &out[k].origin.x, kStride);
        Records<W>::store(lift[0], lift[1], lift[2], lift[3], &out[k].lift.x, kStride);
        Records<W>::store(detail[0], detail[1], W::zero(), W::zero(), &out[k].detail.x, kStride);
        for (int i = 0; i < W::kLanes; ++i)
            std::memcpy(&out[k + uint32_t(i)].contact, t.contact, sizeof(t.contact));
    };
    const V no_lift[4] = {W::zero(), W::zero(), W::zero(), W::zero()};
    // The lift grows from none at kLiftBends[0] to all of it at kLiftBends[1] (section_kernels.h).
    const float bend_edge =
        std::clamp((t.basis.bend - kLiftBends[0]) / (kLiftBends[1] - kLiftBends[0]), 0.0f, 1.0f);
    const V bend_lift = W::set1(bend_edge * bend_edge * (3.0f - 2.0f * bend_edge));
    // The twist widening (SweepRig::twist_chords): between two rings of edges that turn by phi,
    // a point a fraction f along an edge is 1 - 2 f (1 - f) (1 - cos phi) as far from the axis,
    // squared, as the rings, cos^2(phi / 2) half way. A quad split in two has a diagonal that
    // spans beta around the limb already (SweepRig::twist_diagonals), beta + phi twisted, so its
    // middle comes cos((beta + phi) / 2) / cos(beta / 2) as far as at rest; a section through
    // both kinds of points keeps about the product, r = cos(phi / 2) cos((beta + phi) / 2) /
    // cos(beta / 2) of its area half way (0.973 for twelve vertices a ring twisted 10 degrees a
    // span, where the rings' edges alone keep 0.992), and by Simpson's rule (2 + 4 r) / 6 on
    // average, which widening both rings by sqrt(6 / (2 + 4 r)) gives back (with beta = 0 the
    // rings' own (2 + cos phi) / 3), up to the rings' own at a quarter turn, sqrt(3 / 2): past it
    // the rings would bulge out more than the spans between them fall in (six-vertex rings a
    // quarter turn apart ask for 1.41). An
    // entry's chords turn as the planes at their ends do (section_frames: by their twist shares),
    // the edge's and the blend's turns adding as squares (the area each loses grows as the square
    // of its turn). Past a quarter turn no widening can hold a span (half a turn pinches it to a
    // line), so it stops growing there. Exactly 1 where no chord turns, so that lanes skipped there
    // get the same bits.
    const bool twisted = t.basis.twist != 0.0f;
    constexpr float kMostWidening = 1.22474487f;  // sqrt(3 / 2)
    const auto twist_widening = [&](const V(&chord)[4], V diagonal) {
        const V edge = W::sub(turned_share<W>(basis, chord[1]), turned_share<W>(basis, chord[0])),
                blend = W::sub(turned_share<W>(basis, chord[3]), turned_share<W>(basis, chord[2]));
        const V half = W::set1(0.5f);
        const V phi = W::min(W::mul(W::sqrt(madd<W>(edge, edge, W::mul(blend, blend))),
                                    W::set1(std::abs(t.basis.twist))),
                             W::set1(0.5f * kPi));
        // Short of a half turn, where nothing can be kept.
        const V limit = W::set1(0.8f * kPi), beta = W::min(diagonal, limit);
        V sine, rings, turned, untwisted;
        sin_cos<W>(W::mul(phi, half), &sine, &rings);
        sin_cos<W>(W::mul(W::min(W::add(beta, phi), limit), half), &sine, &turned);
        sin_cos<W>(W::mul(beta, half), &sine, &untwisted);
        const V r = W::div(W::mul(rings, turned), untwisted);
        return W::min(W::sqrt(W::div(W::set1(6.0f), madd<W>(W::set1(4.0f), r, W::set1(2.0f)))),
                      W::set1(kMostWidening));
    };
    for (uint32_t k = 0; k < kSectionsPerLimb; k += W::kLanes) {
        V s;
        V share;
        std::memcpy(&s, &t.arc[k], sizeof(s));
        std::memcpy(&share, &t.share[k], sizeof(share));
        const Frames<W> f = section_frames<W>(basis, s, share);
        const V bone =
            W::select(W::greater(s, basis.rest_upper), W::set1(t.scale[1]), W::set1(t.scale[0]));
        const Vec x = scaled<W>(f.x, bone), y = scaled<W>(f.y, bone);
        V r[4];  // center_x, center_y, muscle, centroid_x
        Records<W>::load(&rest[k].center_x, r);
        V scale = madd<W>(W::set1(controls.scale * controls.muscle), r[2], W::set1(controls.scale));
        if (shaped) {
            const auto kept = [&](float axis_scale) {
                return W::sub(
                    W::div(one, W::max(W::mul(scale, W::set1(axis_scale)), W::set1(1e-6f))), one);
            };
            detail[0] = kept(controls.scale_x), detail[1] = kept(controls.scale_y);
        }
        if (twisted && t.widening != Widening::none) {
            V chord[4];  // edge_from, edge_to, blend_from, blend_to
            Records<W>::load(&t.twist_chords[k].edge_from, chord);
            if (W::any(W::greater(chord[1], chord[0])) || W::any(W::greater(chord[3], chord[2]))) {
                V diagonal = W::zero();
                if (t.widening == Widening::diagonals)
                    std::memcpy(&diagonal, &t.twist_diagonals[k], sizeof(diagonal));
                scale = W::mul(scale, twist_widening(chord, diagonal));
            }
        }
        const V kx = W::mul(scale, W::set1(controls.scale_x)),
                ky = W::mul(scale, W::set1(controls.scale_y));
        // x' = c + kx (x - c), y' = c + ky (y - c) about the ellipse's center c.
        Vec tx = scaled<W>(x, kx), ty = scaled<W>(y, ky);
        Vec origin = plus<W>(f.origin, plus<W>(scaled<W>(x, W::mul(r[0], W::sub(one, kx))),
                                               scaled<W>(y, W::mul(r[1], W::sub(one, ky)))));
        V stretch0 = f.along, stretch_x = W::zero(), stretch_y = W::zero();
        const auto in_fan = W::greater(f.turn_rate, W::zero());
        if (!W::any(in_fan)) {
            store(k, tx, ty, f.normal, origin, stretch0, stretch_x, stretch_y, no_lift);
            continue;
        }
        // In the fan the distance from the hinge line is linear across the plane: along the
        // unit m in the plane perpendicular to the hinge, from the hinge toward the skeleton.
        const Vec h = minus<W>(f.origin, hinge);
        const Vec m = scaled<W>(minus<W>(h, scaled<W>(axis, dot<W>(h, axis))), W::set1(t.to_unit));
        // The lift (SectionTransform::lift): the distance from the hinge line before the bulge,
        // which only moves the flesh further from it, so that the lifted points stay linear in
        // the gain. All of it inside the fan, eased in and out over kLiftRamp of it at its ends.
        const V edge = W::min(W::set1(1.0f),
                              W::mul(W::min(f.fan, W::sub(one, f.fan)), W::set1(1.0f / kLiftRamp)));
        const V ease = W::mul(W::mul(edge, edge), W::sub(W::set1(3.0f), W::add(edge, edge)));
        // Distances in units of the skeleton's from the hinge line.
        const V to_unit = W::set1(t.to_unit);
        const auto in_lift = [&](V value) { return W::select(in_fan, value, W::zero()); };
        const V lift[4] = {in_lift(W::mul(dot<W>(minus<W>(origin, hinge), m), to_unit)),
                           in_lift(W::mul(dot<W>(tx, m), to_unit)),
                           in_lift(W::mul(dot<W>(ty, m), to_unit)),
                           in_lift(W::mul(ease, bend_lift))};
        if (t.bulge != 0.0f) {
            // The volume bulge, e = bulge sin^2(pi fan) over the fan: each section stretched by
            // 1 + e along x about the rest centroid g (x' = g + (1 + e) (x - g)) and away from the
            // hinge line along m. Linear in the gain, so that update_sweep can draw any gain's
            // table from those of gains 0 and 1. Selected rather than added where e = 0, which
            // could turn a -0 into +0 and make a lane's bits depend on its neighbours.
            V sine, cosine;
            sin_cos<W>(W::mul(f.fan, W::set1(kPi)), &sine, &cosine);
            const V e = W::mul(W::set1(t.bulge), W::mul(sine, sine));
            const auto away = [&](V along) { return scaled<W>(m, W::mul(e, along)); };
            const Vec bulged_x = plus<W>(tx, plus<W>(scaled<W>(tx, e), away(dot<W>(tx, m))));
            const Vec bulged_y = plus<W>(ty, away(dot<W>(ty, m)));
            const V widen = W::mul(e, W::sub(W::mul(r[0], W::sub(one, kx)), r[3]));
            const Vec bulged_origin = plus<W>(
                origin, plus<W>(scaled<W>(x, widen), away(dot<W>(minus<W>(origin, hinge), m))));
            tx = select<W>(in_fan, bulged_x, tx), ty = select<W>(in_fan, bulged_y, ty);
            origin = select<W>(in_fan, bulged_origin, origin);
        }
        stretch0 =
            W::select(in_fan, W::mul(f.turn_rate, dot<W>(minus<W>(origin, hinge), m)), stretch0);
        stretch_x = W::select(in_fan, W::mul(f.turn_rate, dot<W>(tx, m)), stretch_x);
        stretch_y = W::select(in_fan, W::mul(f.turn_rate, dot<W>(ty, m)), stretch_y);
        store(k, tx, ty, f.normal, origin, stretch0, stretch_x, stretch_y, lift);
    }
}

}  // namespace
}  // namespace sweepskin::detail
