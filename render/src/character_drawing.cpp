#include "sweepskin/render/character_drawing.h"

#include <algorithm>

namespace sweepskin::render {
namespace {

const glm::vec3 kBaseColor(0.36f, 0.61f, 0.84f);
const glm::vec3 kEllipsoidColor(0.93f, 0.62f, 0.30f);
const glm::vec3 kBoneColor(0.88f, 0.30f, 0.23f);
constexpr float kGhostOpacity = 0.3f;  // the character over sweep overlays
constexpr uint32_t kSurfaceRows = 64, kSurfaceColumns = 32;
constexpr uint32_t kEllipsoidRows = 12, kEllipsoidColumns = 24;

}  // namespace

bool parse_overlays(const std::vector<std::string>& lists, Overlays* out, std::string* unknown) {
    for (const std::string& list : lists) {
        size_t begin = 0;
        while (begin <= list.size()) {
            const size_t end = std::min(list.find(',', begin), list.size());
            const std::string name = list.substr(begin, end - begin);
            begin = end + 1;
            bool* flag = name == "skeleton"     ? &out->skeleton
                         : name == "ellipsoids" ? &out->ellipsoids
                         : name == "base"       ? &out->base
                         : name == "heat"       ? &out->heat
                                                : nullptr;
            if (!flag) {
                *unknown = name;
                return false;
            }
            *flag = true;
        }
    }
    return true;
}

CharacterDrawing::CharacterDrawing(Renderer& renderer, const DeformedCharacter& character)
    : renderer_(renderer) {
    if (character.rig()) renderer_.set_heat(displacement_heat(*character.character().asset));
}

void CharacterDrawing::draw(const DeformedCharacter& character, const Overlays& overlays,
                            const View& view, uint32_t width, uint32_t height) {
    const SweepAsset& asset = *character.character().asset;
    const uint32_t vertices = character.vertex_buffer(renderer_);
    renderer_.begin_frame(view, width, height);
    renderer_.draw_shadow(vertices);
    if (character.frame() && (overlays.base || overlays.ellipsoids)) {
        const SweepState& state = *character.frame();
        for (const bool base : {true, false}) {
            if (base ? !overlays.base : !overlays.ellipsoids) continue;
            mesh_.clear();
            for (size_t l = 0; l < asset.limbs.size(); ++l) {
                const Limb& limb = asset.limbs[l];
                if (base) {  // as the sweep poses it: controls and the contact plane included
                    tessellate_posed_base(asset, *character.rig(), state, l, kSurfaceRows,
                                          kSurfaceColumns, mesh_);
                    continue;
                }
                for (const KeyEllipsoid& key : limb.keys)
                    tessellate_ellipsoid(limb, posed_limbs(state)[l], key, kEllipsoidRows,
                                         kEllipsoidColumns, mesh_);
            }
            renderer_.draw_mesh(mesh_, {base ? kBaseColor : kEllipsoidColor, 1.0f, false});
        }
    }
    Material skin;
    skin.heat = overlays.heat;
    if (overlays.base || overlays.ellipsoids) skin.opacity = kGhostOpacity;
    renderer_.draw_character(vertices, skin);
    if (overlays.skeleton) {
        mesh_.clear();
        tessellate_skeleton(asset.scene, character.character().pose.models, {}, mesh_);
        renderer_.draw_mesh(mesh_, {kBoneColor, 1.0f, false}, true);
    }
}

}  // namespace sweepskin::render
