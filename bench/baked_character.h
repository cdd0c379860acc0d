// The benchmarks' baked characters: loaded and baked on first use, then shared read-only by every
// benchmark and character of the run.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/baker/bake.h"
#include "sweepskin/character.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::bench {

// A baked asset that plays `walk`, or without one bends the `bent` joints back and forth.
struct BakedCharacter {
    SweepAsset asset;
    std::shared_ptr<SweepRig> rig;
    std::vector<OutputPrimitive> layout;  // planar_layout
    const Clip* walk = nullptr;
    std::vector<int32_t> bent;
    size_t vertices = 0;
};

// Null if `scene` cannot be baked. Never freed: benchmarks may use it until exit.
inline BakedCharacter* bake_character(const Scene& scene) {
    auto* a = new BakedCharacter;
    std::string error;
    baker::BakeReport report;
    if (!baker::bake(scene, {}, &a->asset, &report, &error)) {
        delete a;
        return nullptr;
    }
    a->rig = make_sweep_rig(a->asset, &error);
    if (!a->rig) {
        delete a;
        return nullptr;
    }
    a->layout = planar_layout(a->asset.scene);
    a->vertices = vertex_count(a->asset.scene);
    return a;
}

// Mannequiny playing its walk; null if tests/data/mannequiny.glb cannot be loaded or baked.
inline const BakedCharacter* mannequiny() {
    static const BakedCharacter* shared = [] {
        Scene scene;
        std::string error;
        BakedCharacter* a = gltf::load(SWEEPSKIN_BENCH_DATA "/mannequiny.glb", &scene, &error)
                                ? bake_character(scene)
                                : nullptr;
        if (a) a->walk = &a->asset.scene.clips[size_t(a->asset.scene.find_clip("walk"))];
        return a;
    }();
    return shared;
}

}  // namespace sweepskin::bench
