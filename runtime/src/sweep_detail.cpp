// Multi-resolution detail (the paper's §4.5): each limb vertex's displacement drawn from its
// layer's lattice levels and its residual under the limb's detail weights, through OpenSubdiv.
#include "sweep_detail.h"

#include <algorithm>
#include <cmath>

#include "rig_layout.h"
#include "sweepskin/lattice_evaluator.h"

namespace sweepskin {
namespace {

constexpr float kTwoPi = 6.28318530717959f;

}  // namespace

SweepRig::DetailPoint detail_point(const Limb& limb, const LimbPose& rest_limb,
                                   const SectionTransform* rest, const LimbVertex& lv,
                                   float lattice, SweepRig::BoundVertex v) {
    const float d = lattice + lv.residual;
    const SectionFrame f = section_at(limb, rest_limb, lv.s);
    const float radius =
        ellipse_radius(limb.profile.semi_x(lv.s), limb.profile.semi_y(lv.s), kTwoPi * lv.u);
    const float h = std::max(0.1f * radius, 1e-6f * (limb.rest_length[0] + limb.rest_length[1]));
    const auto at = [&](float displacement) {
        bind_to_rest(rest, sweep_point(limb, f, lv.s, lv.u, displacement), v);
        return glm::vec3(v.q[0], v.q[1], v.q[2]);
    };
    const glm::vec3 q = at(d), ray = (at(d + h) - at(d - h)) / (2.0f * h), base = q - d * ray;
    SweepRig::DetailPoint out;
    for (int c = 0; c < 3; ++c) out.base[c] = base[c], out.ray[c] = ray[c];
    out.lattice = lattice, out.residual = lv.residual;
    return out;
}

void bind_detail(const SweepRig::DetailPoint& p, SweepRig::BoundVertex& v) {
    const float d = p.lattice + p.residual;
    for (int c = 0; c < 3; ++c) v.q[c] = p.base[c] + d * p.ray[c];
    v.detail[0] = d * p.ray[0], v.detail[1] = d * p.ray[1];
}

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

}  // namespace sweepskin
