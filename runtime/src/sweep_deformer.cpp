// The sweep deformer (Hyun et al. §4.6; docs/design.md §5 for the bend region, twist and volume).
#include "sweepskin/sweep_deformer.h"

#include "sweepskin/lattice_evaluator.h"

#include "section_blend.h"
#include "section_table.h"
#include "vertex_stream.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <functional>
#include <queue>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

namespace sweepskin {
namespace {

constexpr float kTwoPi = 6.28318530717959f;
constexpr float kPi = 3.14159265358979f;
constexpr float kSeamBand = 0.08f;    // of the limb's length, at the torso cut
constexpr float kContactGap = 0.01f;  // of the hinge offset, between pressed flesh and the plane
// The volume option's largest gain, from this bend (radians) on (update_sweep).
constexpr float kMaxBulge = 4.0f, kFullBulgeBend = 1.0471976f;
// How far over its rest volume a twisted limb may be before the volume option eases its widening.
constexpr double kTwistVolumeSlack = 0.02;

float smoothstep01(float x) {
    x = std::clamp(x, 0.0f, 1.0f);
    return x * x * (3.0f - 2.0f * x);
}

// How far each vertex of `limb` (as limb.vertices) lies inside it from the torso cut, along its
// rest surface: 0 on the vertices that share an edge with the rest of the mesh on the upper
// bone's side, growing with the shortest path over the edges from them (a cut is ragged: on
// quaternius' leg the vertices touching the hip reach 3 seam bands past s_begin). A vertex whose
// piece of surface never meets the cut keeps its arc length past s_begin. `weld` maps each mesh
// vertex to its welded representative, so that the copies of a vertex along a UV or normal seam
// get one distance.
std::vector<float> depth_from_cut(const Limb& limb, const std::vector<glm::vec3>& positions,
                                  const std::vector<uint32_t>& weld,
                                  const std::vector<Triangle>& triangles) {
    constexpr float kFar = HUGE_VALF;
    std::vector<float> s(positions.size(), std::nanf(""));
    for (const LimbVertex& v : limb.vertices) s[weld[v.vertex]] = v.s;
    const auto on_limb = [&](uint32_t v) { return !std::isnan(s[v]); };
    std::vector<std::vector<std::pair<uint32_t, float>>> edges(positions.size());
    std::vector<float> depth(positions.size(), kFar);
    using Entry = std::pair<float, uint32_t>;
    std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> open;
    for (const Triangle& t : triangles)
        for (int e = 0; e < 3; ++e) {
            const uint32_t a = weld[t[e]], b = weld[t[(e + 1) % 3]];
            if (a == b) continue;
            if (on_limb(a) != on_limb(b)) {
                const uint32_t inside = on_limb(a) ? a : b;
                if (s[inside] < limb.rest_length[0] && depth[inside] > 0.0f)
                    depth[inside] = 0.0f, open.push({0.0f, inside});
            } else if (on_limb(a)) {
                const float length = glm::distance(positions[a], positions[b]);
                edges[a].push_back({b, length}), edges[b].push_back({a, length});
            }
        }
    while (!open.empty()) {
        const auto [d, v] = open.top();
        open.pop();
        if (d > depth[v]) continue;
        for (const auto& [next, length] : edges[v])
            if (d + length < depth[next]) depth[next] = d + length, open.push({d + length, next});
    }
    std::vector<float> out;
    for (const LimbVertex& v : limb.vertices)
        out.push_back(std::min(depth[weld[v.vertex]], std::max(v.s - limb.s_begin, 0.0f)));
    return out;
}

float* element(VertexOutput out, size_t i) {
    return reinterpret_cast<float*>(reinterpret_cast<char*>(out.data) + i * out.stride);
}

// A limb vertex in its exact rest plane (the baker's binding): the nearest table entry and its x.
struct PlanePoint {
    uint32_t entry;  // the table entry nearest its plane
    float x;
};

// Rest arc length of table entry k.
float section_s(const Limb& limb, uint32_t k) {
    constexpr float kStep = 1.0f / float(kSectionsPerLimb - 1);
    return limb.s_begin + (limb.s_end - limb.s_begin) * (float(k) * kStep);
}

// Where the "muscle" control acts: 0 at the joints, 1 in the middle of each bone.
float muscle_shape(const Limb& limb, float s) {
    const float along = s <= limb.rest_length[0] ? s / limb.rest_length[0]
                                                 : (s - limb.rest_length[0]) / limb.rest_length[1];
    return along > 0.0f && along < 1.0f ? std::sin(kPi * along) : 0.0f;
}

// The limb's rest sections: the ellipse's center and the muscle weight at each table entry, and
// the centroid of the cross-section its vertices sample there (entries without samples take the
// nearest sampled ones' centroid, linearly).
std::vector<SweepRig::RestSection> rest_sections(const Limb& limb,
                                                 const std::vector<PlanePoint>& points) {
    std::vector<glm::dvec2> sums(kSectionsPerLimb, glm::dvec2(0.0));  // x, count
    for (const PlanePoint& p : points) sums[p.entry] += glm::dvec2(p.x, 1.0);
    std::vector<uint32_t> filled;
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
        if (sums[k].y >= 3.0) filled.push_back(k);
    const auto centroid = [&](uint32_t k) { return float(sums[k].x / sums[k].y); };
    std::vector<SweepRig::RestSection> out(kSectionsPerLimb);
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k) {
        const auto next = std::lower_bound(filled.begin(), filled.end(), k);
        float c = 0.0f;
        if (filled.empty())
            c = 0.0f;
        else if (next != filled.end() && *next == k)
            c = centroid(k);
        else if (next == filled.begin())
            c = centroid(filled.front());
        else if (next == filled.end())
            c = centroid(filled.back());
        else {
            const uint32_t a = *(next - 1), b = *next;
            c = centroid(a) + (centroid(b) - centroid(a)) * float(k - a) / float(b - a);
        }
        const float s = section_s(limb, k);
        out[k] = {limb.profile.center_x(s), limb.profile.center_y(s), muscle_shape(limb, s), c};
    }
    return out;
}

// What one limb's table under `pose` is made from (section_table.h), without volume bulge.
detail::TableLimb table_limb(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                             const SweepRig& rig, size_t l) {
    detail::TableLimb t{detail::plane_basis(limb, pose), controls};
    t.share = &rig.twist_shares[l * kSectionsPerLimb];
    t.twist_chords = &rig.twist_chords[l * kSectionsPerLimb];
    // The diagonals a twist this way turns further (SweepRig::twist_diagonals).
    t.twist_diagonals =
        &rig.twist_diagonals[(2 * l + (pose.twist < 0.0f ? 1 : 0)) * kSectionsPerLimb];
    t.scale[0] = pose.scale[0], t.scale[1] = pose.scale[1];
    std::memcpy(t.axis, &pose.bend_axis.x, sizeof(t.axis));
    // The bisector plane of a bent joint (the middle plane of the fan, through the hinge line),
    // facing the lower bone: the upper bone's flesh stays behind it, the lower bone's in front.
    // The two sides stop a little short of it, so that they touch without crossing. Zero binds
    // nothing: with the hinge outside no plane crosses another.
    const glm::vec3 sum = pose.dir[0] + pose.dir[1];
    if (pose.hinge_inside && glm::length(sum) > 1e-6f) {
        const glm::vec3 n = glm::normalize(sum);
        const glm::vec4 contact =
            glm::vec4(n, -glm::dot(n, pose.hinge)) / (kContactGap * limb.hinge_offset);
        std::memcpy(t.contact, &contact.x, sizeof(t.contact));
    }
    // In the fan, the unit m from the hinge line toward a plane's origin (perpendicular to the
    // line) is that origin's offset from the line over its length, which the fan's turn keeps.
    const float offset_length = glm::length(t.basis.fan_offset.across);
    t.to_unit = offset_length > 0.0f ? 1.0f / offset_length : 0.0f;
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k) t.arc[k] = section_s(limb, k);
    return t;
}

// One limb's table under `pose`: each posed section with the controls (scaling about the
// ellipse's center) folded in, and the stretch across the planes as a linear function of the
// plane coordinates.
void fill_sections(const Limb& limb, const LimbPose& pose, const LimbControls& controls,
                   const SweepRig& rig, size_t l, SectionTransform* out) {
    detail::fill_table(table_limb(limb, pose, controls, rig, l),
                       &rig.sections[l * kSectionsPerLimb], out);
}

// The table entry at or below rest arc length s, and the weight of the next one.
std::pair<uint32_t, float> table_position(const Limb& limb, float s) {
    const float at = std::clamp((s - limb.s_begin) / (limb.s_end - limb.s_begin), 0.0f, 1.0f) *
                     float(kSectionsPerLimb - 1);
    const uint32_t k = std::min(uint32_t(at), kSectionsPerLimb - 2);
    return {k, at - float(k)};
}

// p in the frame of `t` (an interpolated rest section): (x, y) in the plane and the distance
// along the normal, before the stretch across the planes.
glm::vec3 frame_coordinates(const SectionTransform& t, const glm::vec3& p) {
    return glm::inverse(glm::mat3(t.x, t.y, t.normal)) * (p - t.origin);
}

// Sets v.q so that the interpolated rest table `rest` (all limbs) takes v to `p`.
// Where the rest table lifts flesh off a hinge line (a bind pose bent enough for its fan to reach
// it), v.q is the point the lift takes to p.
void place(const SectionTransform* rest, const glm::vec3& p, SweepRig::BoundVertex& v) {
    const SectionTransform t = detail::interpolate_section(rest, v);
    const glm::vec3 c = frame_coordinates(t, p);
    const float stretch = std::max(t.stretch0 + t.stretch_x * c.x + t.stretch_y * c.y, 1e-4f);
    const glm::vec2 q = detail::unlifted(t, glm::vec2(c));
    v.q[0] = q.x, v.q[1] = q.y, v.q[2] = c.z / stretch;
}

// The vertex's rest normal n in the interpolated rest frame (x, y, stretch * normal), whose
// cofactor (after the lift) takes it back to n. After place.
void place_normal(const SectionTransform* rest, const glm::vec3& n, SweepRig::BoundVertex& v) {
    const SectionTransform t = detail::interpolate_section(rest, v);
    const glm::vec3 c = detail::lifted(t, v).q;
    const float stretch = std::max(t.stretch0 + t.stretch_x * c.x + t.stretch_y * c.y, 1e-4f);
    const glm::vec3 framed(glm::dot(t.x, n), glm::dot(t.y, n), stretch * glm::dot(t.normal, n));
    const glm::vec3 rest_normal = detail::unlifted_normal(t, glm::vec2(v.q[0], v.q[1]), framed);
    v.normal[0] = rest_normal.x, v.normal[1] = rest_normal.y, v.normal[2] = rest_normal.z;
}

// SweepRig::twist_chords of `limb`: per table entry, the twist shares at the ends of the mesh
// edge between two of its vertices that turns the most across the entry's rest plane, and of the
// entry and the neighbour it turns the most from. `triangles` index the asset's vertex order,
// `vertex_count` long; `shares` are the entries' (SweepRig::twist_shares).
std::vector<SweepRig::TwistChords> twist_chords(const Limb& limb,
                                                const std::vector<Triangle>& triangles,
                                                size_t vertex_count, const float* shares) {
    std::vector<float> s(vertex_count, std::nanf(""));
    for (const LimbVertex& v : limb.vertices) s[v.vertex] = v.s;
    std::vector<SweepRig::TwistChords> out(kSectionsPerLimb, {0.0f, 0.0f, 0.0f, 0.0f});
    for (const Triangle& t : triangles)
        for (int e = 0; e < 3; ++e) {
            const float a = std::min(s[t[e]], s[t[(e + 1) % 3]]),
                        b = std::max(s[t[e]], s[t[(e + 1) % 3]]);
            if (!(a < b)) continue;  // off the limb (NaN) or along a plane
            const float from = twist_share(limb, a), to = twist_share(limb, b);
            for (uint32_t k = table_position(limb, a).first; k < kSectionsPerLimb; ++k) {
                const float at = section_s(limb, k);
                if (at > b) break;
                SweepRig::TwistChords& c = out[k];
                if (at >= a && to - from > c.edge_to - c.edge_from)
                    c.edge_from = from, c.edge_to = to;
            }
        }
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k) {
        const uint32_t before = k > 0 ? k - 1 : k, after = k + 1 < kSectionsPerLimb ? k + 1 : k;
        const bool ahead = shares[after] - shares[k] >= shares[k] - shares[before];
        out[k].blend_from = ahead ? shares[k] : shares[before];
        out[k].blend_to = ahead ? shares[after] : shares[k];
    }
    return out;
}

// SweepRig::twist_diagonals of `limb` (its twist_chords in `chords`): per entry, the largest
// turn around the limb at rest (from the vertices' polar angles), each way, of the edges across
// its plane that twist at least half as far as its most twisted edge.
std::vector<float> twist_diagonals(const Limb& limb, const std::vector<Triangle>& triangles,
                                   size_t vertex_count,
                                   const std::vector<SweepRig::TwistChords>& chords) {
    constexpr float kTurn = 6.28318531f;
    std::vector<float> s(vertex_count, std::nanf("")), u(vertex_count, 0.0f);
    for (const LimbVertex& v : limb.vertices) s[v.vertex] = v.s, u[v.vertex] = v.u;
    std::vector<float> out(2 * kSectionsPerLimb, 0.0f);
    for (const Triangle& t : triangles)
        for (int e = 0; e < 3; ++e) {
            uint32_t from = t[e], to = t[(e + 1) % 3];
            if (s[from] > s[to]) std::swap(from, to);
            const float a = s[from], b = s[to];
            if (!(a < b)) continue;
            const float span = twist_share(limb, b) - twist_share(limb, a);
            const float around = u[to] - u[from];
            const float beta = kTurn * (around - std::round(around));  // in (-pi, pi]
            for (uint32_t k = table_position(limb, a).first; k < kSectionsPerLimb; ++k) {
                const float at = section_s(limb, k);
                if (at > b) break;
                const SweepRig::TwistChords& c = chords[k];
                if (at < a || !(span >= 0.5f * (c.edge_to - c.edge_from)) || span <= 0.0f) continue;
                out[k] = std::max(out[k], beta);
                out[kSectionsPerLimb + k] = std::max(out[kSectionsPerLimb + k], -beta);
            }
        }
    return out;
}

// The rest table of every limb, without controls.
// The section table that sweeps an instance's limb vertices (section_tables).
size_t section_table(const Scene& scene, size_t instance) {
    const int32_t skin = scene.instances[instance].skin;
    return section_tables(scene) > 1 && skin >= 0 ? size_t(skin) + 1 : 0;
}

std::vector<SectionTransform> rest_table(const SweepAsset& asset, const SweepRig& rig) {
    std::vector<SectionTransform> table(asset.limbs.size() * kSectionsPerLimb);
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        fill_sections(asset.limbs[l], rig.rest_limbs[l], LimbControls(), rig, l,
                      &table[l * kSectionsPerLimb]);
    return table;
}

// The representation of limb vertex `lv` bound as `v` (its section and weight set) in the rest
// table `rest`, its lattice's value there `lattice`: where the interpolated rest frame takes its
// point on the sweep as its displacement d (lattice plus residual) varies. The frame is affine in
// the plane, so q is linear in d (but for a bind pose bent enough to lift or stretch it, where this
// is the tangent at d).
SweepRig::DetailPoint detail_point(const Limb& limb, const LimbPose& rest_limb,
                                   const SectionTransform* rest, const LimbVertex& lv,
                                   float lattice, SweepRig::BoundVertex v) {
    const float d = lattice + lv.residual;
    const SectionFrame f = section_at(limb, rest_limb, lv.s);
    const float radius =
        ellipse_radius(limb.profile.semi_x(lv.s), limb.profile.semi_y(lv.s), kTwoPi * lv.u);
    const float h = std::max(0.1f * radius, 1e-6f * (limb.rest_length[0] + limb.rest_length[1]));
    const auto at = [&](float displacement) {
        place(rest, sweep_point(limb, f, lv.s, lv.u, displacement), v);
        return glm::vec3(v.q[0], v.q[1], v.q[2]);
    };
    const glm::vec3 q = at(d), ray = (at(d + h) - at(d - h)) / (2.0f * h), base = q - d * ray;
    SweepRig::DetailPoint out;
    for (int c = 0; c < 3; ++c) out.base[c] = base[c], out.ray[c] = ray[c];
    out.lattice = lattice, out.residual = lv.residual;
    return out;
}

// v's coordinates drawn from its representation.
void bind_detail(const SweepRig::DetailPoint& p, SweepRig::BoundVertex& v) {
    const float d = p.lattice + p.residual;
    for (int c = 0; c < 3; ++c) v.q[c] = p.base[c] + d * p.ray[c];
    v.detail[0] = d * p.ray[0], v.detail[1] = d * p.ray[1];
}

// Each layer's lattice of `limb` located at its vertices by OpenSubdiv, and their values
// (`values`, per LimbVertex) under every detail weight 1.
bool detail_layers(const Limb& limb, std::vector<SweepRig::DetailLayer>* out,
                   std::vector<float>* values, std::string* error) {
    values->assign(limb.vertices.size(), 0.0f);
    for (uint32_t layer_index = 0; layer_index < limb.layers.size(); ++layer_index) {
        const DisplacementLayer& layer = limb.layers[layer_index];
        SweepRig::DetailLayer d;
        LatticePoints points;
        for (uint32_t i = 0; i < limb.vertices.size(); ++i)
            if (limb.vertices[i].layer == layer_index) {
                d.members.push_back(i);
                points.u.push_back(limb.vertices[i].u), points.v.push_back(limb.vertices[i].v);
            }
        std::vector<float> at(d.members.size());
        if (!d.members.empty()) {
            d.evaluator =
                LatticeEvaluator::create(layer.lattice.columns, layer.lattice.cells, points, error);
            if (!d.evaluator ||
                !d.evaluator->evaluate(weighted_lattice(layer, SweepRig::DetailWeights()), at)) {
                if (error->empty()) *error = limb.name + ": cannot evaluate a displacement layer";
                return false;
            }
        }
        for (size_t k = 0; k < d.members.size(); ++k) (*values)[d.members[k]] = at[k];
        out->push_back(std::move(d));
    }
    return true;
}

// Lanes `lane` .. `last` of a block hold v: a list's last vertex fills its block's spare lanes.
void set_lanes(SweepRig::BoundBlock& block, uint32_t lane, uint32_t last,
               const SweepRig::BoundVertex& v, uint32_t local) {
    for (; lane <= last; ++lane) {
        for (int c = 0; c < 3; ++c) block.q[c][lane] = v.q[c], block.normal[c][lane] = v.normal[c];
        block.weight[lane] = v.weight, block.section[lane] = v.section;
        block.detail[0][lane] = v.detail[0], block.detail[1][lane] = v.detail[1];
        block.local[lane] = local;
    }
}

void set_swept_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::BoundVertex& v,
                      uint32_t local) {
    set_lanes(b.swept[i / 4], i % 4, i + 1 == b.swept_count ? 3 : i % 4, v, local);
}

// An entry's frame as a matrix (x, y, stretch0 normal: the map of plane coordinates on a straight
// part), and whether two entries map alike there (a straight part's entries do: their origins
// lie on the bone, spaced as their rest arc lengths).
glm::mat3 entry_frame(const SectionTransform& t) {
    return glm::mat3(t.x, t.y, t.stretch0 * t.normal);
}
bool affine_alike(const SectionTransform& a, const SectionTransform& b) {
    return a.x == b.x && a.y == b.y && a.normal == b.normal && a.stretch0 == b.stretch0 &&
           b.stretch_x == 0.0f && b.stretch_y == 0.0f && b.extras == 0.0f;
}

// SweepRig::LimbSurface's affine parts (AffineSums) under the limb's rest table `rest`.
void set_surface_affine_parts(SweepRig::LimbSurface& s, const SectionTransform* rest) {
    const uint32_t count = uint32_t(s.vertices.size());
    std::vector<glm::vec3> at_rest(count);
    detail::blend_sections(rest, s.blocks.data(), s.blocks.size(), 0, count, {&at_rest[0].x}, {});
    std::vector<bool> seam(count, false);
    for (const SweepRig::LimbSurface::SeamPoint& p : s.seams) seam[p.vertex] = true;
    const size_t triangles = s.surface.triangles.size();
    // A triangle with a seam vertex is in no affine part: its last entry is past the table.
    s.triangle_first.assign(triangles, 0), s.triangle_last.assign(triangles, kSectionsPerLimb + 1);
    s.before = {}, s.from = {};
    const glm::dvec3 reference(s.rest_reference);
    for (size_t i = 0; i < triangles; ++i) {
        const Triangle& t = s.surface.triangles[i];
        if (seam[t[0]] || seam[t[1]] || seam[t[2]]) continue;
        uint32_t first = kSectionsPerLimb, last = 0;
        for (uint32_t v : t) {
            const uint32_t entry = s.blocks[v / 4].section[v % 4] & ~SweepRig::kLowerBone;
            first = std::min(first, entry), last = std::max(last, entry + 1);
        }
        s.triangle_first[i] = uint8_t(first), s.triangle_last[i] = uint8_t(last);
        const glm::dvec3 a = glm::dvec3(at_rest[t[0]]) - reference,
                         b = glm::dvec3(at_rest[t[1]]) - reference,
                         c = glm::dvec3(at_rest[t[2]]) - reference;
        const double volume = glm::dot(a, glm::cross(b, c));
        const glm::dvec3 moment = glm::cross(b, c) + glm::cross(c, a) + glm::cross(a, b);
        for (uint32_t k = last + 1; k <= kSectionsPerLimb; ++k)
            s.before.volume[k] += volume, s.before.moment[k] += moment;
        for (uint32_t k = 0; k <= first; ++k)
            s.from.volume[k] += volume, s.from.moment[k] += moment;
    }
    for (int end = 0; end < 2; ++end) {
        const SectionTransform& e = rest[end == 0 ? 0 : kSectionsPerLimb - 1];
        s.rest_frame[end] = entry_frame(e), s.rest_origin[end] = e.origin;
        uint32_t n = 0;
        while (n < kSectionsPerLimb &&
               affine_alike(e, rest[end == 0 ? n : kSectionsPerLimb - 1 - n]))
            ++n;
        s.rest_uniform[end] = n;
    }
}

// SweepRig::LimbSurface::blocks from its vertices.
void set_surface_blocks(SweepRig::LimbSurface& s) {
    static_assert(kSectionsPerLimb <= 64);
    const uint32_t count = uint32_t(s.vertices.size());
    s.blocks.assign((count + 3) / 4, SweepRig::BoundBlock());
    s.block_entries.assign(s.blocks.size(), 0);
    for (uint32_t i = 0; i < count; ++i) {
        SweepRig::BoundVertex v = s.vertices[i];
        const uint32_t entry = (v.section & ~SweepRig::kLowerBone) % kSectionsPerLimb;
        v.section = (v.section & SweepRig::kLowerBone) | entry;
        set_lanes(s.blocks[i / 4], i % 4, i + 1 == count ? 3 : i % 4, v, i);
        s.block_entries[i / 4] |= uint64_t(3) << entry;  // entries k and k + 1 (the last: k)
    }
}

void set_seam_vertex(SweepRig::Binding& b, uint32_t i, const SweepRig::SeamVertex& v) {
    SweepRig::SeamBlock& block = b.seams[i / 4];
    const uint32_t last = i + 1 == b.seam_count ? 3 : i % 4;
    set_lanes(block.bound, i % 4, last, v.bound, v.local);
    for (uint32_t lane = i % 4; lane <= last; ++lane)
        block.seam[lane] = v.seam, block.center_x[lane] = v.center_x,
        block.center_y[lane] = v.center_y;
}

}  // namespace

SweepRig::BoundVertex swept_vertex(const SweepRig::Binding& b, uint32_t i, uint32_t* local) {
    *local = b.swept[i / 4].local[i % 4];
    return b.swept[i / 4].vertex(i % 4);
}

SweepRig::SeamVertex seam_vertex(const SweepRig::Binding& b, uint32_t i) {
    const SweepRig::SeamBlock& block = b.seams[i / 4];
    const uint32_t lane = i % 4;
    return {block.bound.vertex(lane), block.bound.local[lane], block.seam[lane],
            block.center_x[lane], block.center_y[lane]};
}

// Seam vertex v, vertex `local` of (instance, primitive) `source` and `index` in the limb
// surface, as the volume option blends it (SweepRig::LimbSurface::SeamPoint).
void add_seam_point(const Scene& scene, std::pair<uint32_t, uint32_t> source, uint32_t local,
                    const SweepRig::SeamVertex& v, uint32_t index, SweepRig::LimbSurface& surface) {
    const MeshInstance& inst = scene.instances[source.first];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[source.second];
    if (inst.skin < 0 || prim.influences == 0) return;  // rigid: it has no seam to blend
    SweepRig::LimbSurface::SeamPoint point{index,
                                           v.seam,
                                           v.center_x,
                                           v.center_y,
                                           prim.positions[local],
                                           uint32_t(inst.skin),
                                           uint32_t(surface.influences.size()),
                                           0};
    for (uint32_t k = 0; k < prim.influences; ++k) {
        const float weight = prim.weights[local * prim.influences + k];
        if (weight == 0.0f) continue;
        surface.influences.push_back({prim.joints[local * prim.influences + k], weight});
        ++point.influence_count;
    }
    surface.seams.push_back(point);
}

// SweepRig::lower_joints: per skin, per limb, the index of the limb's middle joint among the
// skin's joints, or -1.
std::vector<int32_t> lower_joints(const SweepAsset& asset) {
    std::vector<int32_t> out;
    for (const Skin& skin : asset.scene.skins)
        for (const Limb& limb : asset.limbs) {
            const auto at = std::find(skin.joints.begin(), skin.joints.end(), limb.joints[1]);
            out.push_back(at == skin.joints.end() ? -1 : int32_t(at - skin.joints.begin()));
        }
    return out;
}

// SweepRig::Binding::joints of (instance, primitive) `source`, whose vertices with `bound` set
// are on the sweep alone: empty where no skinned vertex's influences remap.
std::vector<uint16_t> wrist_joints(const SweepAsset& asset, const std::vector<int32_t>& lower,
                                   std::pair<uint32_t, uint32_t> source,
                                   const std::vector<bool>& bound) {
    const Scene& scene = asset.scene;
    const MeshInstance& inst = scene.instances[source.first];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[source.second];
    const size_t limbs = asset.limbs.size();
    if (inst.skin < 0 || prim.influences == 0 ||
        scene.skins[inst.skin].joints.size() + limbs > 0x10000)
        return {};
    const Skin& skin = scene.skins[inst.skin];
    const size_t count = skin.joints.size();
    // past_end[l * skin joints + j]: skin joint j is limb l's end joint or below it.
    std::vector<bool> past_end(limbs * count, false);
    for (size_t l = 0; l < limbs; ++l)
        for (size_t j = 0; j < count; ++j)
            for (int32_t n = skin.joints[j]; n >= 0 && !past_end[l * count + j];
                 n = scene.skeleton.parents[n])
                past_end[l * count + j] = n == asset.limbs[l].joints[2];
    std::vector<uint16_t> joints = prim.joints;
    bool remapped = false;
    for (size_t v = 0; v < bound.size(); ++v) {
        if (bound[v]) continue;
        uint16_t* own = &joints[v * prim.influences];
        const float* weight = &prim.weights[v * prim.influences];
        for (size_t l = 0; l < limbs; ++l) {
            const int32_t middle = lower[size_t(inst.skin) * limbs + l];
            bool hand = false;
            for (uint32_t k = 0; k < prim.influences; ++k)
                hand |= weight[k] > 0.0f && own[k] < count && past_end[l * count + own[k]];
            if (middle < 0 || !hand) continue;
            for (uint32_t k = 0; k < prim.influences; ++k)
                if (weight[k] > 0.0f && own[k] == middle) {
                    own[k] = uint16_t(count + l);
                    remapped = true;
                }
        }
    }
    return remapped ? joints : std::vector<uint16_t>();
}

SweepRig make_sweep_rig(const SweepAsset& asset) {
    SweepRig rig;
    std::string error;
    if (!make_sweep_rig(asset, &rig, &error)) return SweepRig();
    return rig;
}

bool make_sweep_rig(const SweepAsset& asset, SweepRig* out, std::string* error) {
    const Scene& scene = asset.scene;
    SweepRig rig;
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    rig.bind_models = pose.models;
    rig.bind_skin_matrices = pose.skin_matrices;

    // The bind-pose positions and normals of every vertex, and where each global index lands.
    struct Location {
        uint32_t primitive, local;
    };
    std::vector<Location> where;
    std::vector<glm::vec3> rest_positions, rest_normals, scratch_p, scratch_n;
    std::vector<uint32_t> primitive_sizes, primitive_first;       // per (instance, primitive)
    std::vector<std::pair<uint32_t, uint32_t>> primitive_source;  // its instance and primitive
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        rig.first_primitive.push_back(uint32_t(primitive_sizes.size()));
        const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const size_t n = mesh.primitives[p].positions.size(), first = rest_positions.size();
            rest_positions.resize(first + n), rest_normals.resize(first + n);
            scratch_p.resize(n), scratch_n.resize(n);
            deform_primitive(scene, pose, i, p, scratch_p, scratch_n, {&rest_positions[first].x},
                             {&rest_normals[first].x});
            for (size_t v = 0; v < n; ++v)
                where.push_back({uint32_t(primitive_sizes.size()), uint32_t(v)});
            primitive_sizes.push_back(uint32_t(n));
            primitive_first.push_back(uint32_t(first));
            primitive_source.push_back({uint32_t(i), uint32_t(p)});
        }
    }
    // The mesh's triangles over all primitives.
    std::vector<Triangle> triangles;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const uint32_t first = primitive_first[rig.first_primitive[i] + p];
            const std::vector<uint32_t>& indices = mesh.primitives[p].indices;
            for (size_t k = 0; k + 2 < indices.size(); k += 3)
                triangles.push_back(
                    {first + indices[k], first + indices[k + 1], first + indices[k + 2]});
        }
    }
    // The rest sections, from the vertices in their exact rest planes (the baker's binding).
    for (const Limb& limb : asset.limbs) {
        glm::mat4 bind[3];
        for (int j = 0; j < 3; ++j) bind[j] = rig.bind_models[limb.joints[j]];
        const LimbPose rest_limb = pose_limb(limb, bind, bind);
        rig.rest_limbs.push_back(rest_limb);
        std::vector<PlanePoint> points;
        for (const LimbVertex& lv : limb.vertices) {
            const SectionFrame f = section_at(limb, rest_limb, lv.s);
            const glm::vec3 q = rest_positions[lv.vertex] - f.origin;
            const auto [entry, weight] = table_position(limb, lv.s);
            points.push_back({std::min(entry + (weight > 0.5f ? 1u : 0u), kSectionsPerLimb - 1),
                              glm::dot(q, f.x)});
        }
        const std::vector<SweepRig::RestSection> sections = rest_sections(limb, points);
        rig.sections.insert(rig.sections.end(), sections.begin(), sections.end());
        for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
            rig.twist_shares.push_back(twist_share(limb, section_s(limb, k)));
        const std::vector<SweepRig::TwistChords> chords =
            twist_chords(limb, triangles, rest_positions.size(),
                         &rig.twist_shares[rig.twist_shares.size() - kSectionsPerLimb]);
        rig.twist_chords.insert(rig.twist_chords.end(), chords.begin(), chords.end());
        const std::vector<float> diagonals =
            twist_diagonals(limb, triangles, rest_positions.size(), chords);
        rig.twist_diagonals.insert(rig.twist_diagonals.end(), diagonals.begin(), diagonals.end());
    }
    const std::vector<SectionTransform> rest = rest_table(asset, rig);
    // Each limb's lattices located at its vertices, and their values there.
    std::vector<std::vector<float>> lattice_values(asset.limbs.size());
    rig.detail_layers.resize(asset.limbs.size());
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        if (!detail_layers(asset.limbs[l], &rig.detail_layers[l], &lattice_values[l], error))
            return false;
    rig.detail.resize(asset.limbs.size());
    rig.detail_weights.assign(asset.limbs.size(), SweepRig::DetailWeights());
    rig.detail_edits.assign(asset.limbs.size(), 0);
    // The mesh's welded vertices.
    const std::vector<uint32_t> welded = weld_positions(rest_positions);

    // Every binding of every limb to the interpolated rest table; then each vertex keeps its
    // deepest one.
    struct Candidate {
        SweepRig::SeamVertex vertex;
        uint32_t limb, index;  // in asset.limbs[limb].vertices
    };
    std::vector<Candidate> candidates;
    std::vector<int64_t> chosen(rest_positions.size(), -1);
    std::vector<size_t> first_candidate;  // per limb, that of its vertices[0]
    for (uint32_t l = 0; l < asset.limbs.size(); ++l) {
        first_candidate.push_back(candidates.size());
        const Limb& limb = asset.limbs[l];
        const float band = kSeamBand * (limb.rest_length[0] + limb.rest_length[1]);
        const std::vector<float> depth = depth_from_cut(limb, rest_positions, welded, triangles);
        for (uint32_t i = 0; i < limb.vertices.size(); ++i) {
            const LimbVertex& lv = limb.vertices[i];
            const auto [entry, weight] = table_position(limb, lv.s);
            Candidate c;
            SweepRig::BoundVertex& v = c.vertex.bound;
            v.section = l * kSectionsPerLimb + entry, v.weight = weight;
            if (lv.s > limb.rest_length[0]) v.section |= SweepRig::kLowerBone;
            rig.detail[l].push_back(
                detail_point(limb, rig.rest_limbs[l], rest.data(), lv, lattice_values[l][i], v));
            bind_detail(rig.detail[l].back(), v);
            place_normal(rest.data(), rest_normals[lv.vertex], v);
            const SectionFrame f = section_at(limb, rig.rest_limbs[l], lv.s);
            const glm::vec3 center = frame_coordinates(
                detail::interpolate_section(rest.data(), v),
                f.origin + limb.profile.center_x(lv.s) * f.x + limb.profile.center_y(lv.s) * f.y);
            c.vertex.center_x = center.x, c.vertex.center_y = center.y;
            c.vertex.local = where[lv.vertex].local;
            c.vertex.seam = smoothstep01(depth[i] / band);
            c.limb = l, c.index = i;
            int64_t& best = chosen[lv.vertex];
            if (best < 0 || candidates[size_t(best)].vertex.seam < c.vertex.seam)
                best = int64_t(candidates.size());
            candidates.push_back(c);
        }
    }

    // Each limb's closed surface over its welded vertices, as the volume option measures it.
    for (uint32_t l = 0; l < asset.limbs.size(); ++l) {
        const Limb& limb = asset.limbs[l];
        std::vector<glm::vec3> positions;
        for (const LimbVertex& lv : limb.vertices) positions.push_back(rest_positions[lv.vertex]);
        const std::vector<uint32_t> weld = weld_positions(positions);
        SweepRig::LimbSurface surface;
        std::vector<uint32_t> compact(limb.vertices.size());  // welded LimbVertex -> surface index
        for (uint32_t i = 0; i < limb.vertices.size(); ++i)
            if (weld[i] == i) {
                compact[i] = uint32_t(surface.vertices.size());
                const SweepRig::SeamVertex& v = candidates[first_candidate[l] + i].vertex;
                if (v.seam < 1.0f)
                    add_seam_point(scene,
                                   primitive_source[where[limb.vertices[i].vertex].primitive],
                                   where[limb.vertices[i].vertex].local, v, compact[i], surface);
                surface.vertices.push_back(v.bound);
                surface.limb_vertices.push_back(i);
            }
        std::vector<int64_t> on_limb(rest_positions.size(), -1);
        for (uint32_t i = 0; i < limb.vertices.size(); ++i)
            on_limb[limb.vertices[i].vertex] = compact[weld[i]];
        std::vector<Triangle> own;
        for (const Triangle& t : triangles)
            if (on_limb[t[0]] >= 0 && on_limb[t[1]] >= 0 && on_limb[t[2]] >= 0)
                own.push_back(
                    {uint32_t(on_limb[t[0]]), uint32_t(on_limb[t[1]]), uint32_t(on_limb[t[2]])});
        surface.surface = close_surface(std::move(own));
        set_surface_blocks(surface);
        surface.rest_reference = rig.rest_limbs[l].joint[1];
        set_surface_affine_parts(surface, &rest[l * kSectionsPerLimb]);
        rig.surfaces.push_back(std::move(surface));
    }

    // In vertex order, so that a job over a vertex range finds its vertices by bisection.
    rig.primitives.resize(primitive_sizes.size());
    std::vector<uint32_t> order;
    for (size_t g = 0; g < chosen.size(); ++g)
        if (chosen[g] >= 0) order.push_back(uint32_t(chosen[g]));
    rig.slots.resize(asset.limbs.size());
    for (uint32_t l = 0; l < asset.limbs.size(); ++l)
        rig.slots[l].assign(asset.limbs[l].vertices.size(),
                            {SweepRig::kUnboundSlot, SweepRig::kUnboundSlot});
    std::vector<std::vector<bool>> bound(primitive_sizes.size());
    for (size_t p = 0; p < primitive_sizes.size(); ++p) bound[p].assign(primitive_sizes[p], false);
    for (uint32_t index : order) {
        const Candidate& c = candidates[index];
        const uint32_t global = asset.limbs[c.limb].vertices[c.index].vertex;
        const uint32_t p = where[global].primitive;
        SweepRig::Binding& b = rig.primitives[p];
        SweepRig::SeamVertex vertex = c.vertex;
        vertex.bound.section += uint32_t(section_table(scene, primitive_source[p].first) *
                                         asset.limbs.size() * kSectionsPerLimb);
        if (vertex.seam >= 1.0f) {
            rig.slots[c.limb][c.index] = {p, b.swept_count};
            if (b.swept_count++ % 4 == 0) b.swept.emplace_back();
            set_swept_vertex(b, b.swept_count - 1, vertex.bound, vertex.local);
            bound[p][vertex.local] = true;
        } else {
            rig.slots[c.limb][c.index] = {p, b.seam_count | SweepRig::kSeamSlot};
            if (b.seam_count++ % 4 == 0) b.seams.emplace_back();
            set_seam_vertex(b, b.seam_count - 1, vertex);
        }
    }
    // Skinning moves exactly the vertices the sweep does not: its four-lane steps run across the
    // gaps between runs (skin_window), so a run need not fill whole blocks of four.
    for (size_t p = 0; p < primitive_sizes.size(); ++p) {
        std::vector<VertexRange>& runs = rig.primitives[p].skinned;
        for (uint32_t v = 0; v < primitive_sizes[p]; ++v) {
            if (bound[p][v]) continue;
            if (!runs.empty() && runs.back().end == v)
                runs.back().end = v + 1;
            else
                runs.push_back({v, v + 1});
        }
    }
    rig.lower_joints = lower_joints(asset);
    for (size_t p = 0; p < primitive_sizes.size(); ++p)
        rig.primitives[p].joints =
            wrist_joints(asset, rig.lower_joints, primitive_source[p], bound[p]);
    *out = std::move(rig);
    return true;
}

bool set_detail(const SweepAsset& asset, SweepRig& rig, size_t limb_index,
                Span<const float> level_weights, float residual_weight, std::string* error) {
    if (limb_index >= asset.limbs.size() || limb_index >= rig.detail_layers.size() ||
        rig.detail_layers[limb_index].size() != asset.limbs[limb_index].layers.size()) {
        *error = "no limb " + std::to_string(limb_index);
        return false;
    }
    const auto finite = [](float w) { return std::isfinite(w); };
    if (!std::all_of(level_weights.begin(), level_weights.end(), finite) ||
        !finite(residual_weight)) {
        *error = asset.limbs[limb_index].name + ": a detail weight is not a finite number";
        return false;
    }
    const Limb& limb = asset.limbs[limb_index];
    const SweepRig::DetailWeights weights = {
        std::vector<float>(level_weights.begin(), level_weights.end()), residual_weight};
    std::vector<SweepRig::DetailPoint>& detail = rig.detail[limb_index];
    for (size_t layer_index = 0; layer_index < limb.layers.size(); ++layer_index) {
        const SweepRig::DetailLayer& layer = rig.detail_layers[limb_index][layer_index];
        if (layer.members.empty()) continue;
        const Lattice scaled = weighted_lattice(limb.layers[layer_index], weights);
        std::vector<float> values(layer.members.size());
        if (!layer.evaluator->evaluate(scaled, values)) {
            *error = limb.name + ": its detail levels do not add up to its lattice's size";
            return false;
        }
        for (size_t k = 0; k < layer.members.size(); ++k)
            detail[layer.members[k]].lattice = values[k];
    }
    for (size_t i = 0; i < limb.vertices.size(); ++i)
        detail[i].residual = residual_weight * limb.vertices[i].residual;
    for (size_t i = 0; i < limb.vertices.size(); ++i) {
        const SweepRig::Slot slot = rig.slots[limb_index][i];
        if (slot.primitive == SweepRig::kUnboundSlot) continue;
        SweepRig::Binding& b = rig.primitives[slot.primitive];
        if (slot.index & SweepRig::kSeamSlot) {
            const uint32_t k = slot.index & ~SweepRig::kSeamSlot;
            SweepRig::SeamVertex v = seam_vertex(b, k);
            bind_detail(detail[i], v.bound);
            set_seam_vertex(b, k, v);
        } else {
            uint32_t local;
            SweepRig::BoundVertex v = swept_vertex(b, slot.index, &local);
            bind_detail(detail[i], v);
            set_swept_vertex(b, slot.index, v, local);
        }
    }
    SweepRig::LimbSurface& surface = rig.surfaces[limb_index];
    for (size_t k = 0; k < surface.vertices.size(); ++k)
        bind_detail(detail[surface.limb_vertices[k]], surface.vertices[k]);
    set_surface_blocks(surface);
    SectionTransform rest[kSectionsPerLimb];
    fill_sections(limb, rig.rest_limbs[limb_index], LimbControls(), rig, limb_index, rest);
    set_surface_affine_parts(surface, rest);
    rig.detail_weights[limb_index] = weights;
    ++rig.detail_edits[limb_index];
    return true;
}

Lattice weighted_lattice(const DisplacementLayer& layer, const SweepRig::DetailWeights& weights) {
    return layer.levels.empty() ? layer.lattice : scale_detail(layer.levels, weights.levels);
}

void tessellate_posed_base(const SweepAsset& asset, const SweepRig& rig, const SweepState& state,
                           size_t limb_index, uint32_t rows, uint32_t columns, TriangleMesh& out) {
    if (limb_index >= asset.limbs.size() || limb_index >= rig.rest_limbs.size() ||
        (limb_index + 1) * kSectionsPerLimb > state.sections.size() || rows < 1 || columns < 3)
        return;
    const Limb& limb = asset.limbs[limb_index];
    const std::vector<SectionTransform> rest = rest_table(asset, rig);
    const size_t first = out.positions.size();
    tessellate_surface(limb, rig.rest_limbs[limb_index], nullptr, rows, columns, out);
    for (size_t i = first; i < out.positions.size(); ++i) {
        const float s = limb.s_begin + out.uvs[i].y * (limb.s_end - limb.s_begin);
        const auto [entry, weight] = table_position(limb, s);
        SweepRig::BoundVertex v{};
        v.section = uint32_t(limb_index) * kSectionsPerLimb + entry, v.weight = weight;
        if (s > limb.rest_length[0]) v.section |= SweepRig::kLowerBone;
        place(rest.data(), out.positions[i], v);
        place_normal(rest.data(), out.normals[i], v);
        detail::blend_section(detail::interpolate_section(state.sections.data(), v), v,
                              &out.positions[i], &out.normals[i]);
    }
}

SweepShape make_sweep_shape(const SweepAsset& asset) {
    SweepShape shape;
    shape.controls.resize(asset.limbs.size());
    shape.target_volume.assign(asset.limbs.size(), 0.0);
    // NaN scale: no target computed yet.
    shape.target_controls.assign(asset.limbs.size(), {std::nanf(""), 1.0f, 1.0f, 0.0f});
    shape.target_edits.assign(asset.limbs.size(), 0);
    return shape;
}

size_t section_tables(const Scene& scene) {
    return scene.skins.size() > 1 ? scene.skins.size() + 1 : 1;
}

SweepState make_sweep_state(const SweepAsset& asset) {
    SweepState state;
    state.limbs.resize(asset.limbs.size());
    state.sections.resize(section_tables(asset.scene) * asset.limbs.size() * kSectionsPerLimb);
    state.bulge.assign(asset.limbs.size(), 0.0f);
    for (const Skin& skin : asset.scene.skins) {
        state.skin_offsets.push_back(uint32_t(state.skin_matrices.size()));
        state.skin_matrices.resize(state.skin_matrices.size() + skin.joints.size() +
                                   asset.limbs.size());
    }
    // A limb surface's triangles are some of the scene's.
    size_t largest = 0, triangles = 0;
    for (const Limb& limb : asset.limbs) largest = std::max(largest, limb.vertices.size());
    for (const MeshInstance& inst : asset.scene.instances)
        for (const Primitive& prim : asset.scene.meshes[inst.mesh].primitives)
            triangles += prim.indices.size() / 3;
    state.volume_positions.resize(largest), state.volume_motions.resize(largest);
    state.volume_counted.resize(asset.limbs.empty() ? 0 : triangles);
    return state;
}

namespace {

bool same_controls(const LimbControls& a, const LimbControls& b) {
    return a.scale == b.scale && a.scale_x == b.scale_x && a.scale_y == b.scale_y &&
           a.muscle == b.muscle;
}

// A seam point's skinned position: its bind position by its influences of skin matrices laid out
// as ScenePose's (`skin_matrices` from `skin_offsets`).
glm::vec3 skinned_point(const SweepRig::LimbSurface& s,
                        const SweepRig::LimbSurface::SeamPoint& point,
                        const glm::mat4* skin_matrices, const std::vector<uint32_t>& skin_offsets) {
    const glm::mat4* joints = skin_matrices + skin_offsets[point.skin];
    glm::vec3 skinned(0.0f);
    for (uint32_t k = 0; k < point.influence_count; ++k) {
        const SweepRig::LimbSurface::Influence& in = s.influences[point.first_influence + k];
        skinned += in.weight * glm::vec3(joints[in.joint] * glm::vec4(point.bind, 1.0f));
    }
    return skinned;
}

// Seam point `point` with its swept position `swept` on `table`, blended into its skinning.
glm::vec3 seam_blended(const SweepRig::LimbSurface& s,
                       const SweepRig::LimbSurface::SeamPoint& point, const SectionTransform* table,
                       const glm::vec3& swept, const glm::vec3& skinned) {
    const SweepRig::BoundVertex v = s.blocks[point.vertex / 4].vertex(point.vertex % 4);
    return detail::seam_point(detail::interpolate_section(table, v), point.center_x, point.center_y,
                              point.seam, skinned, swept);
}

// The limb's surface under `table` (this limb's entries) into `positions`, by the sweep's own
// kernels, its seam band blended into the skinning as the deformer blends it.
void surface_positions(const SweepRig::LimbSurface& s, const SectionTransform* table,
                       const glm::mat4* skin_matrices, const std::vector<uint32_t>& skin_offsets,
                       glm::vec3* positions) {
    const uint32_t count = uint32_t(s.vertices.size());
    detail::blend_sections(table, s.blocks.data(), s.blocks.size(), 0, count, {&positions[0].x},
                           {});
    for (const SweepRig::LimbSurface::SeamPoint& point : s.seams) {
        glm::vec3& p = positions[point.vertex];
        p = seam_blended(s, point, table, p, skinned_point(s, point, skin_matrices, skin_offsets));
    }
}

// With `positions` the surface under `table`, its motion per unit of gain toward `toward` (a table
// on the line from it: the bulge and the widening are linear in their gains, nearly so in the
// seam band) into `motions`. Only the blocks that read an entry the two tables differ in are
// blended again; the others' motions are exactly zero, which enclosed_volume skips.
void surface_motions(const SweepRig::LimbSurface& s, const SectionTransform* table,
                     const SectionTransform* toward, const glm::mat4* skin_matrices,
                     const std::vector<uint32_t>& skin_offsets, const glm::vec3* positions,
                     glm::vec3* motions) {
    const uint32_t count = uint32_t(s.vertices.size());
    uint64_t changed = 0;
    for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
        if (std::memcmp(&table[k], &toward[k], sizeof(SectionTransform)) != 0)
            changed |= uint64_t(1) << k;
    const auto moves = [&](size_t b) { return (s.block_entries[b] & changed) != 0; };
    for (size_t b = 0; b < s.blocks.size();) {
        size_t end = b;
        while (end < s.blocks.size() && moves(end)) ++end;
        if (end > b)
            detail::blend_sections(toward, s.blocks.data() + b, end - b, 0, count, {&motions[0].x},
                                   {});
        b = std::max(end, b + 1);
    }
    // A moving seam point's swept position there, blended as at `table`.
    for (const SweepRig::LimbSurface::SeamPoint& point : s.seams)
        if (moves(point.vertex / 4))
            motions[point.vertex] =
                seam_blended(s, point, toward, motions[point.vertex],
                             skinned_point(s, point, skin_matrices, skin_offsets));
    for (uint32_t i = 0; i < count; ++i)
        motions[i] = moves(i / 4) ? motions[i] - positions[i] : glm::vec3(0.0f);
}

// The volume that limb surface s's affine parts (SweepRig::LimbSurface::AffineSums) enclose under
// its table `table` relative to `reference`, marking their triangles in `counted`: the entries
// from either end that one affine map takes from the rest table's (a straight stretch of a bone,
// untwisted and unbulged; none where a contact plane, lift or control is in the table), whose
// triangles' motions are then zero.
double affine_volume(const SweepRig::LimbSurface& s, const SectionTransform* table,
                     const glm::vec3& reference, uint8_t* counted) {
    constexpr uint32_t kLast = kSectionsPerLimb - 1;
    uint32_t upper = 0, lower = kSectionsPerLimb;  // entries [0, upper) and [lower, end)
    while (upper < s.rest_uniform[0] && affine_alike(table[0], table[upper])) ++upper;
    while (kSectionsPerLimb - lower < s.rest_uniform[1] &&
           affine_alike(table[kLast], table[lower - 1]))
        --lower;
    if (lower < upper) lower = kSectionsPerLimb;  // a straight limb: its upper part holds it all
    const auto part = [&](int end, const SweepRig::LimbSurface::AffineSums& sums, uint32_t k) {
        const SectionTransform& e = table[end == 0 ? 0 : kLast];
        const glm::dmat3 a =
            glm::dmat3(entry_frame(e)) * glm::inverse(glm::dmat3(s.rest_frame[end]));
        const glm::dvec3 t = glm::dvec3(e.origin) - a * glm::dvec3(s.rest_origin[end]);
        // p - reference = A (p_rest - rest_reference + u): det(A) (det + u . moment) a triangle.
        const glm::dvec3 u =
            glm::inverse(a) * (t - glm::dvec3(reference)) + glm::dvec3(s.rest_reference);
        return glm::determinant(a) * (sums.volume[k] + glm::dot(u, sums.moment[k]));
    };
    double volume = 0.0;
    if (upper > 0) volume += part(0, s.before, upper);
    if (lower < kSectionsPerLimb) volume += part(1, s.from, lower);
    for (size_t i = 0; i < s.triangle_first.size(); ++i)
        counted[i] = s.triangle_last[i] < upper ||
                     (s.triangle_first[i] >= lower && s.triangle_last[i] <= kSectionsPerLimb);
    return volume / 6.0;
}

// The x in [0, most] at which the volume cubic c reaches `target`, by bisection where the ends
// bracket it, else the end nearer to it (0 where no gain helps).
float gain_for(const std::array<double, 4>& c, double target, float most) {
    const auto miss = [&](double x) { return c[0] + x * (c[1] + x * (c[2] + x * c[3])) - target; };
    double lo = 0.0, hi = most;
    const double at_lo = miss(lo), at_hi = miss(hi);
    if (!((at_lo < 0.0) != (at_hi < 0.0))) return std::abs(at_hi) < std::abs(at_lo) ? most : 0.0f;
    for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        ((miss(mid) < 0.0) == (at_lo < 0.0) ? lo : hi) = mid;
    }
    return float(0.5 * (lo + hi));
}

// SweepState::skin_matrices, after its limbs are posed.
// `t` moved by the affine map `m`: its frame and contact plane; what is in the plane's
// coordinates (the lift, the detail, the stretches) stays.
void move_section(const glm::mat4& m, SectionTransform& t) {
    const glm::mat3 linear(m);
    t.x = linear * t.x, t.y = linear * t.y, t.normal = linear * t.normal;
    t.origin = glm::vec3(m * glm::vec4(t.origin, 1.0f));
    t.contact = glm::transpose(glm::inverse(m)) * t.contact;
}

// Each skin's section table from the shared skeleton's (section_tables).
void update_skin_tables(const SweepAsset& asset, const ScenePose& pose, SweepState& state) {
    const Scene& scene = asset.scene;
    const size_t table = asset.limbs.size() * kSectionsPerLimb, nodes = scene.skeleton.size();
    const bool per_skin = pose.skin_models.size() == scene.skins.size() * nodes;
    for (size_t s = 0; s + 1 < section_tables(scene); ++s) {
        SectionTransform* own = state.sections.data() + (s + 1) * table;  // no limbs: empty
        std::copy(state.sections.data(), state.sections.data() + table, own);
        if (!per_skin) continue;
        for (size_t l = 0; l < asset.limbs.size(); ++l) {
            const size_t root = size_t(asset.limbs[l].joints[0]);
            const glm::mat4 move =
                pose.skin_models[s * nodes + root] * glm::inverse(pose.models[root]);
            for (uint32_t k = 0; k < kSectionsPerLimb; ++k)
                move_section(move, own[l * kSectionsPerLimb + k]);
        }
    }
}

void update_skin_matrices(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
                          SweepState& state) {
    const size_t limbs = asset.limbs.size();
    // A pose or state made for another scene: nothing to read or write safely.
    const size_t skins = asset.scene.skins.size();
    if (pose.skin_offsets.size() != skins || state.skin_offsets.size() != skins ||
        rig.lower_joints.size() != skins * limbs)
        return;
    for (size_t s = 0; s < skins; ++s) {
        const size_t joints = asset.scene.skins[s].joints.size();
        if (pose.skin_offsets[s] + joints > pose.skin_matrices.size() ||
            state.skin_offsets[s] + joints + limbs > state.skin_matrices.size())
            return;
        const glm::mat4* from = pose.skin_matrices.data() + pose.skin_offsets[s];
        glm::mat4* to = state.skin_matrices.data() + state.skin_offsets[s];
        std::copy(from, from + joints, to);
        for (size_t l = 0; l < limbs; ++l) {
            const int32_t lower = rig.lower_joints[s * limbs + l];
            if (lower < 0) {
                to[joints + l] = glm::mat4(1.0f);
                continue;
            }
            // Turned about the bone's line, through its middle joint: an affine matrix's columns
            // turn, its translation about the joint.
            const LimbPose& p = state.limbs[l];
            const glm::mat3 turn = glm::mat3_cast(glm::angleAxis(p.end_twist, p.dir[1]));
            const glm::mat4& m = from[lower];
            glm::mat4& out = to[joints + l];
            for (int c = 0; c < 3; ++c) out[c] = glm::vec4(turn * glm::vec3(m[c]), m[c].w);
            out[3] = glm::vec4(turn * (glm::vec3(m[3]) - p.joint[1]) + p.joint[1], m[3].w);
        }
    }
}

}  // namespace

void update_sweep(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
                  SweepShape& shape, SweepState& state) {
    const size_t limbs = asset.limbs.size();
    if (shape.controls.size() != limbs || shape.target_controls.size() != limbs ||
        shape.target_volume.size() != limbs || shape.target_edits.size() != limbs ||
        rig.detail_edits.size() != limbs || state.limbs.size() != limbs ||
        state.bulge.size() != limbs ||
        state.sections.size() != section_tables(asset.scene) * limbs * kSectionsPerLimb ||
        rig.sections.size() != limbs * kSectionsPerLimb)
        return;  // made for another asset
    for (size_t l = 0; l < limbs; ++l) {
        const Limb& limb = asset.limbs[l];
        glm::mat4 models[3], bind[3];
        for (int j = 0; j < 3; ++j)
            models[j] = pose.models[limb.joints[j]], bind[j] = rig.bind_models[limb.joints[j]];
        const LimbPose& lp = state.limbs[l] = pose_limb(limb, models, bind);
        const LimbControls& controls = shape.controls[l];
        const SweepRig::RestSection* rest = &rig.sections[l * kSectionsPerLimb];
        SectionTransform* table = &state.sections[l * kSectionsPerLimb];
        // The gain-1 table below differs from this one only in its bulge.
        detail::TableLimb inputs = table_limb(limb, lp, controls, rig, l);
        detail::fill_table(inputs, rest, table);
        state.bulge[l] = 0.0f;
        const SweepRig::LimbSurface& surface = rig.surfaces[l];
        const bool bent = lp.fan_half_length > 0.0f, twisted = lp.twist != 0.0f;
        if (!shape.keep_volume || !(bent || twisted) || surface.vertices.empty() ||
            state.volume_positions.size() < surface.vertices.size() ||
            state.volume_counted.size() < surface.triangle_first.size())
            continue;
        // The bind pose with these controls and this detail.
        if (!same_controls(controls, shape.target_controls[l]) ||
            shape.target_edits[l] != rig.detail_edits[l]) {
            SectionTransform at_bind[kSectionsPerLimb];
            fill_sections(limb, rig.rest_limbs[l], controls, rig, l, at_bind);
            surface_positions(surface, at_bind, rig.bind_skin_matrices.data(), pose.skin_offsets,
                              state.volume_positions.data());
            shape.target_volume[l] = enclosed_volume(state.volume_positions, {}, surface.surface,
                                                     rig.rest_limbs[l].joint[1])[0];
            shape.target_controls[l] = controls;
            shape.target_edits[l] = rig.detail_edits[l];
        }
        // The volume is a cubic in the gain of a table on the line from this one to `toward`
        // (positions move linearly with it, and a section's axes, origin, stretch and lift
        // rows): the bulge's (gain 1) where it is short; where the twist widening overshoots it,
        // the table widened by the rings' edges only, then the one without widening.
        // The surface under this table, and the straight stretches' share of its volume whole (the
        // rest is summed triangle by triangle); again only after the table moves.
        double affine = 0.0;
        const auto place = [&] {
            surface_positions(surface, table, pose.skin_matrices.data(), pose.skin_offsets,
                              state.volume_positions.data());
            affine = affine_volume(surface, table, lp.joint[1], state.volume_counted.data());
        };
        place();
        SectionTransform toward[kSectionsPerLimb];
        const auto solve = [&](bool bulge, detail::Widening widening) {
            inputs.bulge = bulge ? 1.0f : 0.0f, inputs.widening = widening;
            detail::fill_table(inputs, rest, toward);
            surface_motions(surface, table, toward, pose.skin_matrices.data(), pose.skin_offsets,
                            state.volume_positions.data(), state.volume_motions.data());
            std::array<double, 4> c = enclosed_volume(
                Span<const glm::vec3>(state.volume_positions.data(), surface.vertices.size()),
                Span<const glm::vec3>(state.volume_motions.data(), surface.vertices.size()),
                surface.surface, lp.joint[1],
                Span<const uint8_t>(state.volume_counted.data(), surface.triangle_first.size()));
            c[0] += affine;
            return c;
        };
        const auto move = [&](float g) {
            for (uint32_t k = 0; k < kSectionsPerLimb && g > 0.0f; ++k) {
                SectionTransform& t = table[k];
                const SectionTransform& b = toward[k];
                t.x += g * (b.x - t.x), t.y += g * (b.y - t.y),
                    t.origin += g * (b.origin - t.origin);
                t.stretch0 += g * (b.stretch0 - t.stretch0);
                t.stretch_x += g * (b.stretch_x - t.stretch_x);
                t.stretch_y += g * (b.stretch_y - t.stretch_y);
                for (int r = 0; r < 3; ++r) t.lift[r] += g * (b.lift[r] - t.lift[r]);
            }
        };
        const double target = shape.target_volume[l];
        if (bent) {
            const std::array<double, 4> c = solve(true, detail::Widening::diagonals);
            if (c[0] <= target) {
                // A limb bent a little less than at its bind pose may need a huge gain over its
                // short fan (CesiumMan's knee: 50 at 6 degrees, none a frame before), so the
                // gain is capped by what eases in from none at a straight limb to kMaxBulge at
                // kFullBulgeBend: smooth in the bend, as the fan appears, so that clips do not
                // pop.
                state.bulge[l] =
                    gain_for(c, target, kMaxBulge * smoothstep01(lp.bend_angle / kFullBulgeBend));
                move(state.bulge[l]);
                continue;
            }
        }
        // The widening is eased back only past kTwistVolumeSlack over the volume: a wrist thinner
        // than it need be shows more than a forearm a little fuller.
        const double widened = target * (1.0 + kTwistVolumeSlack);
        for (const detail::Widening easing : {detail::Widening::rings, detail::Widening::none}) {
            if (!twisted) break;
            const std::array<double, 4> c = solve(false, easing);
            if (c[0] <= widened) break;
            const float g = gain_for(c, widened, 1.0f);
            move(g);
            if (g < 1.0f) break;
            place();
        }
    }
    update_skin_tables(asset, pose, state);
    update_skin_matrices(asset, rig, pose, state);
}

namespace {

// The blocks of a list (BoundBlock locals increasing) with a vertex in [first, last), as
// [begin, end) offsets.
template <typename Block, typename Locals>
std::pair<size_t, size_t> blocks_in(const std::vector<Block>& list, Locals locals, size_t first,
                                    size_t last) {
    const auto begin = std::lower_bound(list.begin(), list.end(), first,
                                        [&](const Block& b, size_t i) { return locals(b)[3] < i; });
    const auto end = std::lower_bound(begin, list.end(), last,
                                      [&](const Block& b, size_t i) { return locals(b)[0] < i; });
    return {size_t(begin - list.begin()), size_t(end - list.begin())};
}

}  // namespace

bool deform_primitive_sweep(const SweepAsset& asset, const SweepRig& rig, const ScenePose& pose,
                            const SweepState& state, size_t instance, size_t primitive,
                            VertexOutput out_positions, VertexOutput out_normals) {
    SweepJob job;
    job.asset = &asset, job.rig = &rig, job.pose = &pose, job.state = &state;
    job.instance = instance, job.primitive = primitive;
    if (instance < asset.scene.instances.size()) {
        const MeshInstance& inst = asset.scene.instances[instance];
        if (primitive < asset.scene.meshes[inst.mesh].primitives.size())
            job.count = asset.scene.meshes[inst.mesh].primitives[primitive].positions.size();
    }
    job.out_positions = out_positions, job.out_normals = out_normals;
    return job.run();
}

bool SweepJob::validate() const {
    if (!asset || !rig || !pose || !state || !out_positions.data) return false;
    const Scene& scene = asset->scene;
    if (instance >= scene.instances.size() || instance >= rig->first_primitive.size()) return false;
    const MeshInstance& inst = scene.instances[instance];
    if (primitive >= scene.meshes[inst.mesh].primitives.size() ||
        rig->first_primitive[instance] + primitive >= rig->primitives.size())
        return false;
    const size_t n = scene.meshes[inst.mesh].primitives[primitive].positions.size();
    return first <= n && count <= n - first && state->limbs.size() == asset->limbs.size() &&
           state->sections.size() ==
               section_tables(scene) * asset->limbs.size() * kSectionsPerLimb &&
           pose->models.size() == scene.skeleton.size() &&
           state->skin_offsets.size() == scene.skins.size() &&
           (inst.skin < 0 || state->skin_offsets[inst.skin] + scene.skins[inst.skin].joints.size() +
                                     asset->limbs.size() <=
                                 state->skin_matrices.size()) &&
           size_t(inst.weights_offset) + inst.weights_count <= pose->weights.size();
}

bool SweepJob::run() const {
    if (!validate()) return false;
    const Scene& scene = asset->scene;
    const MeshInstance& inst = scene.instances[instance];
    const Primitive& prim = scene.meshes[inst.mesh].primitives[primitive];
    const SweepRig::Binding& binding = rig->primitives[rig->first_primitive[instance] + primitive];
    const detail::Window skinned = {binding.skinned, first, count};

    // Morph targets for the skinned vertices of this range, into the outputs, which the skinning
    // then reads in place. The sweep does not morph.
    const float* weights = pose->weights.data() + inst.weights_offset;
    bool morphed = false;
    for (uint32_t t = 0; t < inst.weights_count && t < prim.targets.size(); ++t)
        morphed |= weights[t] != 0.0f;
    if (morphed)
        skinned.for_each([&](size_t begin, size_t end) {
            for (size_t v = first + begin; v < first + end; ++v) {
                glm::vec3 p = prim.positions[v], n = prim.normals[v];
                for (uint32_t t = 0; t < prim.targets.size(); ++t) {
                    if (weights[t] == 0.0f) continue;
                    if (!prim.targets[t].positions.empty())
                        p += weights[t] * prim.targets[t].positions[v];
                    if (!prim.targets[t].normals.empty())
                        n += weights[t] * prim.targets[t].normals[v];
                }
                float* po = element(out_positions, v);
                po[0] = p.x, po[1] = p.y, po[2] = p.z;
                if (out_normals.data) {
                    n /= std::max(glm::length(n), 1e-20f);
                    float* no = element(out_normals, v);
                    no[0] = n.x, no[1] = n.y, no[2] = n.z;
                }
            }
        });
    SkinningJob skin;
    if (inst.skin >= 0) {
        skin.joint_matrices =
            Span<const glm::mat4>(state->skin_matrices.data() + state->skin_offsets[inst.skin],
                                  scene.skins[inst.skin].joints.size() + asset->limbs.size());
        skin.influences = prim.influences;
        skin.joint_indices =
            Span<const uint16_t>(binding.joints.empty() ? prim.joints : binding.joints)
                .subspan(first * prim.influences, count * prim.influences);
        skin.joint_weights = Span<const float>(prim.weights)
                                 .subspan(first * prim.influences, count * prim.influences);
    } else {
        skin.joint_matrices = Span<const glm::mat4>(&pose->models[inst.node], 1);
        skin.influences = 0;
    }
    skin.vertex_count = count;
    skin.out_positions = {element(out_positions, first), out_positions.stride};
    skin.out_normals = {out_normals.data ? element(out_normals, first) : nullptr,
                        out_normals.stride};
    if (morphed) {
        skin.in_positions = {skin.out_positions.data, out_positions.stride};
        skin.in_normals = {skin.out_normals.data, out_normals.stride};
    } else {
        skin.in_positions = {&prim.positions[first].x, sizeof(glm::vec3)};
        skin.in_normals = {out_normals.data ? &prim.normals[first].x : nullptr, sizeof(glm::vec3)};
    }
    if (count > 0 && !detail::skin_window(skin, skinned)) return false;

    const SectionTransform* table = state->sections.data();
    const uint32_t end = uint32_t(first + count);
    const auto [swept_begin, swept_end] = blocks_in(
        binding.swept, [](const SweepRig::BoundBlock& b) { return b.local; }, first, end);
    detail::blend_sections(table, binding.swept.data() + swept_begin, swept_end - swept_begin,
                           uint32_t(first), end, out_positions, out_normals);
    const auto [seam_begin, seam_end] = blocks_in(
        binding.seams, [](const SweepRig::SeamBlock& b) { return b.bound.local; }, first, end);
    detail::blend_seams(table, binding.seams.data() + seam_begin, seam_end - seam_begin,
                        uint32_t(first), end, out_positions, out_normals);
    return true;
}

}  // namespace sweepskin
