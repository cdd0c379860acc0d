// Internal to the runtime: the posed cross-section planes of a limb (Hyun et al. §4.4 and §4.6;
// docs/design.md §5 for the bend fan and the twist), W::kLanes arc lengths at a time: section_at is
// the one-lane case (Scalar), the per-frame section table (section_table.h) four or eight. The
// fan's turn about the hinge line and the twist about the lower bone are applied by Rodrigues'
// formula to vectors split once per pose against their axes, so a plane costs one sine and cosine,
// and those are polynomials here rather than libm calls, so that every lane at every width rounds
// alike.
#pragma once

#include <glm/geometric.hpp>

#include "simd.h"
#include "sweepskin/export.h"
#include "sweepskin/limb.h"

namespace sweepskin::detail {

// v = along + across about a unit axis; turned by angle a it is along + cos a across +
// sin a normal_to, with normal_to = axis x v.
struct Turning {
    glm::vec3 along, across, normal_to;
};

// What the planes of one limb under one pose share. Arc lengths are posed ones along the unbent
// chain unless they say rest. Plain numbers, so that code built for AVX can spread them across
// its lanes without calling glm (an out-of-line copy of a glm function built there could stand
// in for the SSE2 one elsewhere).
struct PlaneBasis {
    float rest_upper;                // the upper bone's rest length
    float upper_along, lower_along;  // posed over rest length, per bone
    float middle;                    // the middle joint
    float fan_start, fan_end;
    float fan_rate;  // 1 / the fan's length: its position per unit
    // twist_share_taken_back under this bend, and 1 / what remains of the twist past it.
    float share_from, share_rate;
    float bend, twist;
    glm::vec3 joint[2], dir[2];
    glm::vec3 upper_x, upper_y, hinge;
    Turning fan_offset, fan_normal, fan_x, fan_y;  // about the bend axis, from the fan's start
    glm::vec3 lower_x, lower_y;                    // the lower bone's untwisted plane axes
};

SWEEPSKIN_RUNTIME_API PlaneBasis plane_basis(const Limb& limb, const LimbPose& pose);

namespace {

template <class W>
using Lane = typename W::V;

template <class W>
Vec3<W> splat(const glm::vec3& v) {
    return {W::set1(v.x), W::set1(v.y), W::set1(v.z)};
}

template <class W>
struct LaneTurning {
    Vec3<W> along, across, normal_to;

    explicit LaneTurning(const Turning& t)
        : along(splat<W>(t.along)), across(splat<W>(t.across)), normal_to(splat<W>(t.normal_to)) {}
};

// PlaneBasis in every lane.
template <class W>
struct SectionBasis {
    Lane<W> rest_upper, upper_along, lower_along, middle, fan_start, fan_end, fan_rate, share_from,
        share_rate;
    Lane<W> bend, twist;
    bool twisted;
    Vec3<W> joint[2], dir[2];
    Vec3<W> upper_x, upper_y, hinge, lower_x, lower_y;
    LaneTurning<W> fan_offset, fan_normal, fan_x, fan_y;

    explicit SectionBasis(const PlaneBasis& b)
        : rest_upper(W::set1(b.rest_upper)),
          upper_along(W::set1(b.upper_along)),
          lower_along(W::set1(b.lower_along)),
          middle(W::set1(b.middle)),
          fan_start(W::set1(b.fan_start)),
          fan_end(W::set1(b.fan_end)),
          fan_rate(W::set1(b.fan_rate)),
          share_from(W::set1(b.share_from)),
          share_rate(W::set1(b.share_rate)),
          bend(W::set1(b.bend)),
          twist(W::set1(b.twist)),
          twisted(b.twist != 0.0f),
          joint{splat<W>(b.joint[0]), splat<W>(b.joint[1])},
          dir{splat<W>(b.dir[0]), splat<W>(b.dir[1])},
          upper_x(splat<W>(b.upper_x)),
          upper_y(splat<W>(b.upper_y)),
          hinge(splat<W>(b.hinge)),
          lower_x(splat<W>(b.lower_x)),
          lower_y(splat<W>(b.lower_y)),
          fan_offset(b.fan_offset),
          fan_normal(b.fan_normal),
          fan_x(b.fan_x),
          fan_y(b.fan_y) {}
};

// SectionFrame across W's lanes, and where each plane lies in the bend fan: 0 at its start, 1
// at its end, -1 outside it.
template <class W>
struct Frames {
    Vec3<W> origin, x, y, normal;
    Lane<W> along, turn_rate, fan;
};

// base + a v.
template <class W>
Vec3<W> madd3(Lane<W> a, const Vec3<W>& v, const Vec3<W>& base) {
    return {madd<W>(a, v.x, base.x), madd<W>(a, v.y, base.y), madd<W>(a, v.z, base.z)};
}

template <class W>
Vec3<W> turned(const LaneTurning<W>& t, Lane<W> c, Lane<W> s) {
    return plus<W>(t.along, plus<W>(scaled<W>(t.across, c), scaled<W>(t.normal_to, s)));
}

// x - 4 floor(x / 4) for an integer x, as 4 (x / 4 - the nearest integer to x / 4 - 3 / 8).
template <class W>
Lane<W> modulo4(Lane<W> x) {
    const Lane<W> quarter = W::mul(x, W::set1(0.25f));
    return W::mul(W::sub(quarter, W::round(W::sub(quarter, W::set1(0.375f)))), W::set1(4.0f));
}

// sin x and cos x for |x| < 2^15, within 1e-7 (Cephes' sinf and cosf): x less the nearest
// multiple q of pi/2 in three parts (Cody and Waite; the first two have short mantissas, so q
// times them is exact), the polynomials on [-pi/4, pi/4], then swapped and signed by q mod 4.
template <class W>
void sin_cos(Lane<W> x, Lane<W>* sin_x, Lane<W>* cos_x) {
    const auto poly = [](Lane<W> z, float c0, float c1, float c2) {
        return madd<W>(madd<W>(W::set1(c0), z, W::set1(c1)), z, W::set1(c2));
    };
    const Lane<W> q = W::round(W::mul(x, W::set1(0.636619772367581f)));
    Lane<W> r = W::sub(x, W::mul(q, W::set1(1.5703125f)));
    r = W::sub(r, W::mul(q, W::set1(4.837512969970703125e-4f)));
    r = W::sub(r, W::mul(q, W::set1(7.54978995489188216e-8f)));
    const Lane<W> z = W::mul(r, r);
    const Lane<W> sin_r =
        madd<W>(W::mul(poly(z, -1.9515295891e-4f, 8.3321608736e-3f, -1.6666654611e-1f), z), r, r);
    const Lane<W> cos_r =
        W::add(W::sub(W::mul(W::mul(poly(z, 2.443315711809948e-5f, -1.388731625493765e-3f,
                                         4.166664568298827e-2f),
                                    z),
                             z),
                      W::mul(W::set1(0.5f), z)),
               W::set1(1.0f));
    // Quadrant m: odd ones swap sine and cosine; the sine is negative in 2 and 3, the cosine in
    // 1 and 2, where (m - 3/2)^2 < 1.
    const Lane<W> m = modulo4<W>(q);
    const auto odd = W::greater(
        W::sub(m,
               W::mul(W::set1(2.0f), W::round(W::sub(W::mul(m, W::set1(0.5f)), W::set1(0.25f))))),
        W::set1(0.5f));
    const Lane<W> s = W::select(odd, cos_r, sin_r), c = W::select(odd, sin_r, cos_r);
    const Lane<W> centered = W::sub(m, W::set1(1.5f));
    *sin_x = W::select(W::greater(m, W::set1(1.5f)), W::sub(W::zero(), s), s);
    *cos_x = W::select(W::less(W::mul(centered, centered), W::set1(1.0f)), W::sub(W::zero(), c), c);
}

// How much of the twist a plane of twist_share `share` turns by (twist_share_taken_back).
template <class W>
Lane<W> turned_share(const SectionBasis<W>& b, Lane<W> share) {
    return W::min(W::set1(1.0f),
                  W::max(W::zero(), W::mul(W::sub(share, b.share_from), b.share_rate)));
}

// The planes at rest arc lengths s, one per lane, `share` their twist_share (limb.h). Up to the
// fan the upper bone's; in the fan turned about the hinge line in proportion to the arc length;
// past it the lower bone's. Each is then twisted in its plane, about its origin, by its share of
// the twist, so that every ring of the lower bone takes part, those in the bend fan too (twisted
// about the fan's arc, which the lower bone continues): a bend squeezes no twist into fewer rings.
// The share is zero up to the middle joint where the upper bone has none, and a bend takes back
// what it has (twist_share_taken_back), so the crease at a bent joint stays. A part no lane can be
// in is skipped (the table's lanes are consecutive planes).
template <class W>
Frames<W> section_frames(const SectionBasis<W>& b, Lane<W> s, Lane<W> share) {
    const auto on_lower = W::greater(s, b.rest_upper);
    const Lane<W> bone_along = W::select(on_lower, b.lower_along, b.upper_along);
    const Lane<W> posed = W::select(
        on_lower, madd<W>(W::sub(s, b.rest_upper), bone_along, b.middle), W::mul(s, bone_along));
    const auto past_upper = W::greater(posed, b.fan_start);
    const auto before_lower = W::less(posed, b.fan_end);
    const auto pick = [&](Lane<W> upper, Lane<W> fan, Lane<W> lower) {
        return W::select(past_upper, W::select(before_lower, fan, lower), upper);
    };
    const auto pick3 = [&](const Vec3<W>& upper, const Vec3<W>& fan, const Vec3<W>& lower) {
        return select<W>(past_upper, select<W>(before_lower, fan, lower), upper);
    };

    Frames<W> f;
    f.origin = madd3<W>(posed, b.dir[0], b.joint[0]);
    f.normal = b.dir[0], f.x = b.upper_x, f.y = b.upper_y;
    f.along = b.upper_along, f.turn_rate = W::zero(), f.fan = W::set1(-1.0f);
    if (W::any(past_upper)) {
        const Lane<W> fan = W::mul(W::sub(posed, b.fan_start), b.fan_rate);
        Vec3<W> lower_origin = f.origin;
        if (!W::all(before_lower))
            lower_origin = madd3<W>(W::sub(posed, b.middle), b.dir[1], b.joint[1]);
        Vec3<W> fan_origin = f.origin, fan_normal = f.normal, fan_x = f.x, fan_y = f.y;
        if (W::any(before_lower)) {
            Lane<W> c, sn;
            sin_cos<W>(W::select(past_upper, W::mul(fan, b.bend), W::zero()), &sn, &c);
            fan_origin = plus<W>(b.hinge, turned<W>(b.fan_offset, c, sn));
            fan_normal = turned<W>(b.fan_normal, c, sn);
            fan_x = turned<W>(b.fan_x, c, sn), fan_y = turned<W>(b.fan_y, c, sn);
        }
        f.origin = pick3(f.origin, fan_origin, lower_origin);
        f.normal = pick3(f.normal, fan_normal, b.dir[1]);
        f.x = pick3(f.x, fan_x, b.lower_x);
        f.y = pick3(f.y, fan_y, b.lower_y);
        f.along = pick(f.along, W::set1(1.0f), b.lower_along);
        f.turn_rate = pick(W::zero(), W::mul(W::mul(b.bend, b.fan_rate), bone_along), W::zero());
        f.fan = pick(f.fan, fan, f.fan);
    }
    const Lane<W> twisted = turned_share<W>(b, share);
    const auto turns = W::greater(twisted, W::zero());
    if (b.twisted && W::any(turns)) {
        // x' = cos a x + sin a y, y' = cos a y - sin a x: a turn about the plane's normal. Selected
        // where the share is zero, whose bits then stay those of the untwisted plane.
        Lane<W> c, sn;
        sin_cos<W>(W::mul(twisted, b.twist), &sn, &c);
        const Vec3<W> x = f.x, y = f.y;
        f.x = select<W>(turns, plus<W>(scaled<W>(x, c), scaled<W>(y, sn)), x);
        f.y = select<W>(turns, minus<W>(scaled<W>(y, c), scaled<W>(x, sn)), y);
    }
    return f;
}

}  // namespace
}  // namespace sweepskin::detail
