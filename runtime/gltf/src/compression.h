// Compressed glTF: KHR_draco_mesh_compression (mesh primitives encoded by Draco) and
// EXT_meshopt_compression (buffer views encoded by meshoptimizer), as gltf-pipeline, gltfpack and
// glTF-Transform write them for the web. tinygltf 2.7 as Debian builds it knows neither, so a file
// is adjusted before tinygltf reads it and decoded after; the rest of the loader then sees an
// uncompressed model.
#pragma once

#include <cstdint>
#include <vector>

#include <tiny_gltf.h>

namespace sweepskin::gltf {

// Writes into `prepared` the file with what tinygltf would refuse in a compressed file replaced by
// placeholders that decompress() overrides: Draco index accessors, which have no buffer view, and
// meshopt fallback buffers, which need have no data. False (nothing written) when nothing needs
// replacing.
bool prepare_for_tinygltf(const std::vector<uint8_t>& bytes, std::vector<uint8_t>* prepared);

// Decodes every meshopt buffer view, then every Draco primitive, into buffers of their own that
// the accessors then read. Throws LoadError naming the view or primitive and the problem.
void decompress(tinygltf::Model* model);

}  // namespace sweepskin::gltf
