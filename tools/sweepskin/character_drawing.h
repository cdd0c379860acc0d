// One picture of a posed character as `render` and the viewer draw it: the ground shadow, the
// character (plain, as a displacement heat map, or translucent over the sweep overlays), the
// key ellipsoids or base surfaces of the limbs in their posed frames, and the bones on top.
#pragma once

#include <string>
#include <vector>

#include "posed_character.h"
#include "sweepskin/render/renderer.h"
#include "sweepskin/tessellate.h"

namespace sweepskin::cli {

struct Overlays {
    bool skeleton = false, ellipsoids = false, base = false, heat = false;
};

// "skeleton,ellipsoids" lists (each entry may hold several, comma-separated). Throws
// CommandError for an unknown name, or for a sweep overlay on a character that is not baked.
Overlays parse_overlays(const std::vector<std::string>& lists, bool baked,
                        const std::string& input);

class CharacterDrawing {
  public:
    // The renderer must be made for the character's scene; sets its heat values when the
    // character is baked.
    CharacterDrawing(render::Renderer& renderer, const PosedCharacter& character);
    // Draws the character as posed by its last pose_at, into the bound framebuffer. Allocates
    // only while the overlay meshes grow.
    void draw(const PosedCharacter& character, const Overlays& overlays, const render::View& view,
              uint32_t width, uint32_t height);

  private:
    render::Renderer& renderer_;
    TriangleMesh mesh_;  // overlay geometry, reused every frame
};

}  // namespace sweepskin::cli
