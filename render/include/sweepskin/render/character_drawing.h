// One picture of a deformed character as `sweepskin render` and the viewer draw it: the ground
// shadow, the character (plain, as a displacement heat map, or translucent over the sweep
// overlays), the key ellipsoids or base surfaces of the limbs in their posed frames, and the
// bones on top.
#pragma once

#include <string>
#include <vector>

#include "sweepskin/export.h"
#include "sweepskin/render/deformed_character.h"
#include "sweepskin/render/renderer.h"
#include "sweepskin/tessellate.h"

namespace sweepskin::render {

struct Overlays {
    bool skeleton = false, ellipsoids = false, base = false, heat = false;
    // Whether any shows the sweep model (ellipsoids, base surfaces, heat), which only a baked
    // asset has.
    bool of_sweep() const { return ellipsoids || base || heat; }
};

// "skeleton,ellipsoids" lists (each entry may hold several, comma-separated) into `out`; false
// with the first unknown name in `unknown`.
SWEEPSKIN_RENDER_API bool parse_overlays(const std::vector<std::string>& lists, Overlays* out,
                                         std::string* unknown);

class SWEEPSKIN_RENDER_API CharacterDrawing {
  public:
    // The renderer must be made for the character's scene; sets its heat values when the
    // character is baked.
    CharacterDrawing(Renderer& renderer, const DeformedCharacter& character);
    // Draws the character as its last deform() left it, into the bound framebuffer. The sweep's
    // overlays need its rig. Allocates only while the overlay meshes grow.
    void draw(const DeformedCharacter& character, const Overlays& overlays, const View& view,
              uint32_t width, uint32_t height);

  private:
    Renderer& renderer_;
    TriangleMesh mesh_;  // overlay geometry, reused every frame
};

}  // namespace sweepskin::render
