// tinygltf's implementation (Debian's libtinygltf-dev header), compiled into sweepskin_gltf
// instead of linking Debian's libtinygltf.so: Debian's libdraco.so.7 exports a tinygltf of its
// own, built to decode Draco primitives itself (and to crash on corrupt Draco data), and of two
// shared libraries exporting it an executable uses the one it happens to link first. Symbols the
// executable defines itself are always the ones used.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
