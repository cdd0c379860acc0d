// Baked mannequiny, the benchmarks' character: loaded and baked on first use, then shared
// read-only by every benchmark and character of the run.
#pragma once

#include "sweepskin/baker/bake.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin::bench {

struct BakedCharacter {
    SweepAsset asset;
    SweepRig rig;
    const Clip* walk = nullptr;
    size_t vertices = 0;
};

// Null if tests/data/mannequiny.glb cannot be loaded or baked.
inline const BakedCharacter* mannequiny() {
    static const BakedCharacter* shared = [] {
        auto* a = new BakedCharacter;  // never freed: benchmarks may use it until exit
        Scene scene;
        std::string error;
        baker::BakeReport report;
        if (!gltf::load(SWEEPSKIN_BENCH_DATA "/mannequiny.glb", &scene, &error) ||
            !baker::bake(scene, {}, &a->asset, &report, &error)) {
            delete a;
            return static_cast<BakedCharacter*>(nullptr);
        }
        a->rig = make_sweep_rig(a->asset);
        a->walk = &a->asset.scene.clips[size_t(a->asset.scene.find_clip("walk"))];
        a->vertices = vertex_count(a->asset.scene);
        return a;
    }();
    return shared;
}

}  // namespace sweepskin::bench
