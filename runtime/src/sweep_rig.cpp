// Binding a baked character to its sweep once per asset (Hyun et al. §4.6): every limb vertex
// bound to the rest section table (its plane coordinates, normal and detail), the seam bands at
// the torso cuts, the limbs' closed surfaces for the volume option, and what the twist spreads
// over each limb's rings.
#include <algorithm>
#include <cmath>
#include <functional>
#include <queue>

#include <glm/geometric.hpp>

#include "rig_layout.h"
#include "section_blend.h"
#include "sweep_detail.h"
#include "sweepskin/internal/sweep_rig.h"
#include "vertex_stream.h"

namespace sweepskin {
namespace {

constexpr float kPi = 3.14159265358979f;
constexpr float kSeamBand = 0.08f;  // of the limb's length, at the torso cut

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

// A limb vertex in its exact rest plane (the baker's binding): the nearest table entry and its x.
struct PlanePoint {
    uint32_t entry;  // the table entry nearest its plane
    float x;
};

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

}  // namespace

std::shared_ptr<SweepRig> make_sweep_rig(const SweepAsset& asset, std::string* error) {
    const Scene& scene = asset.scene;
    SweepRig rig;
    ScenePose pose = make_pose(scene);
    set_bind_pose(scene, pose);
    rig.bind_models = pose.models;
    rig.bind_skin_matrices = pose.skin_matrices;

    // The bind-pose positions, normals and tangents (zero where a primitive has none) of every
    // vertex, and where each global index lands.
    struct Location {
        uint32_t primitive, local;
    };
    std::vector<Location> where;
    std::vector<glm::vec3> rest_positions, rest_normals;
    std::vector<glm::vec4> rest_tangents;
    std::vector<bool> has_tangent;
    std::vector<uint32_t> primitive_sizes, primitive_first;       // per (instance, primitive)
    std::vector<std::pair<uint32_t, uint32_t>> primitive_source;  // its instance and primitive
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        rig.first_primitive.push_back(uint32_t(primitive_sizes.size()));
        const Mesh& mesh = scene.meshes[scene.instances[i].mesh];
        for (size_t p = 0; p < mesh.primitives.size(); ++p) {
            const size_t n = mesh.primitives[p].positions.size(), first = rest_positions.size();
            rest_positions.resize(first + n), rest_normals.resize(first + n);
            rest_tangents.resize(first + n, glm::vec4(0.0f));
            has_tangent.resize(first + n, !mesh.primitives[p].tangents.empty());
            detail::deform_range(scene, pose, Deformer::lbs, i, p, 0, n,
                                 {{&rest_positions.data()[first].x},
                                  {&rest_normals.data()[first].x},
                                  {&rest_tangents.data()[first].x, sizeof(glm::vec4)}});
            for (size_t v = 0; v < n; ++v)
                where.push_back({uint32_t(primitive_sizes.size()), uint32_t(v)});
            primitive_sizes.push_back(uint32_t(n));
            primitive_first.push_back(uint32_t(first));
            primitive_source.push_back({uint32_t(i), uint32_t(p)});
        }
    }
    // A bind pose that loses a vertex (a singular or huge bind matrix) binds nothing: the welding,
    // the planes and the volume below all need finite points.
    for (size_t v = 0; v < rest_positions.size(); ++v)
        if (!std::isfinite(glm::dot(rest_positions[v], rest_positions[v]))) {
            *error = asset.scene.source + ": its bind pose puts vertex " + std::to_string(v) +
                     " at a non-finite position.";
            return nullptr;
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
            return nullptr;
    rig.detail.resize(asset.limbs.size());
    rig.detail_weights.assign(asset.limbs.size(), SweepRig::DetailWeights());
    rig.detail_edits.assign(asset.limbs.size(), 0);
    // The mesh's welded vertices.
    const std::vector<uint32_t> welded = weld_positions(rest_positions);

    // Every binding of every limb to the interpolated rest table; then each vertex keeps its
    // deepest one.
    struct Candidate {
        SweepRig::SeamVertex vertex;
        glm::vec4 tangent;     // bind_tangent_to_rest's, where the primitive has tangents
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
            bind_normal_to_rest(rest.data(), rest_normals[lv.vertex], v);
            c.tangent = has_tangent[lv.vertex]
                            ? bind_tangent_to_rest(rest.data(), rest_tangents[lv.vertex], v)
                            : glm::vec4(0.0f);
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
            if (has_tangent[global]) b.swept_tangents.push_back(c.tangent);
            bound[p][vertex.local] = true;
        } else {
            rig.slots[c.limb][c.index] = {p, b.seam_count | SweepRig::kSeamSlot};
            if (b.seam_count++ % 4 == 0) b.seams.emplace_back();
            set_seam_vertex(b, b.seam_count - 1, vertex);
            if (has_tangent[global]) b.seam_tangents.push_back(c.tangent);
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
    return std::make_shared<SweepRig>(std::move(rig));
}

}  // namespace sweepskin
