// A small humanoid built in code: a pelvis and spine, two arms along +-x and two legs along -y,
// each an elliptical tube with a gentle bump, skinned with smooth weights. Every test that needs
// a character with known geometry starts from this and changes one thing.
#pragma once

#include <array>
#include <string>

#include "sweepskin/scene.h"

namespace sweepskin::testing {

struct CharacterNames {
    // upper, lower, end joint names for arm_left, arm_right, leg_left, leg_right
    std::array<std::array<std::string, 3>, 4> limbs;
};

CharacterNames blender_names();

Scene make_character(const CharacterNames& names = blender_names());

// make_character with chibi proportions: legs a third of the height, short thick arms, and each
// limb meshed coarsely, two rings of six vertices per bone (the low-poly and chibi
// characters of games).
Scene make_chibi_character();

// make_character with every limb meshed `rings_per_bone` spans of faces per bone (rings of twelve
// vertices), from the dense to the low-poly and armoured characters whose forearm has three.
Scene make_ringed_character(int rings_per_bone);

// make_character with hard-surface arms: a rigid plate on each bone, wholly weighted to it and
// clear of the elbow, over a soft boot that blends the two bones at the elbow (robots, mechs,
// armour). The legs are soft.
Scene make_robot_character();

// make_character with skins that disagree on the bind pose, as exports give each mesh its own:
// first a "hat" skin listing every joint but carrying the identity for all but the spine, which
// its three vertices follow (a skin may hold any matrix for joints its mesh never weights); then
// the body's; then a "sleeve", the left upper and lower arm's triangles again as their own mesh,
// modelled moved by `sleeve_offset` with its skin's inverse bind matrices moved to match.
Scene make_character_with_disagreeing_skins(const glm::mat4& sleeve_offset);

}  // namespace sweepskin::testing
