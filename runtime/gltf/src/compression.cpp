#include "compression.h"

#include <algorithm>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>

#include <draco/compression/decode.h>
#include <meshoptimizer.h>
#include <nlohmann/json.hpp>

#include "accessor.h"
#include "glb.h"

namespace sweepskin::gltf {
namespace {

constexpr char kDraco[] = "KHR_draco_mesh_compression";
constexpr char kMeshopt[] = "EXT_meshopt_compression";

// meshoptimizer's codecs spend at least two header bits on every 16 bytes of attributes and a
// byte per triangle or index, so no valid stream expands further than this: a larger count is
// refused before its memory is allocated.
constexpr size_t kMaxMeshoptExpansion = 64;

using nlohmann::json;

const json* member(const json& object, const char* key) {
    if (!object.is_object()) return nullptr;
    const auto it = object.find(key);
    return it == object.end() ? nullptr : &*it;
}

// Draco primitives leave their indices accessor without a buffer view, which tinygltf 2.7 refuses;
// it reads the Draco data's view until decompress() decodes the indices (or view 0 where that
// view does not exist, for decompress() to name the problem).
bool point_draco_indices_at_their_data(json& doc) {
    const json* meshes = member(doc, "meshes");
    const json* views = member(doc, "bufferViews");
    json* accessors = member(doc, "accessors") ? &doc["accessors"] : nullptr;
    if (!meshes || !meshes->is_array() || !accessors || !accessors->is_array() || !views ||
        !views->is_array() || views->empty())
        return false;
    bool changed = false;
    for (const json& mesh : *meshes) {
        const json* primitives = member(mesh, "primitives");
        if (!primitives || !primitives->is_array()) continue;
        for (const json& primitive : *primitives) {
            const json* draco = member(primitive, "extensions");
            draco = draco ? member(*draco, kDraco) : nullptr;
            const json* view = draco ? member(*draco, "bufferView") : nullptr;
            const json* indices = member(primitive, "indices");
            if (!view || !view->is_number_unsigned() || !indices ||
                !indices->is_number_unsigned() || indices->get<size_t>() >= accessors->size())
                continue;
            json& accessor = (*accessors)[indices->get<size_t>()];
            if (!accessor.is_object() || accessor.contains("bufferView")) continue;
            accessor["bufferView"] = view->get<size_t>() < views->size() ? *view : json(0);
            changed = true;
        }
    }
    return changed;
}

// A meshopt fallback buffer need have no data, yet tinygltf 2.7 reads a GLB buffer without a uri
// from the BIN chunk (failing where the placeholder is the larger) and reports a .gltf's. Nothing
// reads it once its views are decoded, so it becomes a single byte.
bool replace_fallback_buffers(json& doc, bool glb) {
    if (!member(doc, "buffers") || !doc["buffers"].is_array()) return false;
    json& buffers = doc["buffers"];
    bool changed = false;
    for (size_t b = 0; b < buffers.size(); ++b) {
        const json* meshopt = member(buffers[b], "extensions");
        meshopt = meshopt ? member(*meshopt, kMeshopt) : nullptr;
        const json* fallback = meshopt ? member(*meshopt, "fallback") : nullptr;
        const bool marked = fallback && fallback->is_boolean() && fallback->get<bool>();
        // Only a GLB's first buffer can be its BIN chunk; any other without a uri is a placeholder.
        const bool placeholder =
            buffers[b].is_object() && !buffers[b].contains("uri") && !(glb && b == 0);
        if (!marked && !placeholder) continue;
        buffers[b]["uri"] = "data:application/octet-stream;base64,AA==";
        buffers[b]["byteLength"] = 1;
        changed = true;
    }
    return changed;
}

// An integer member of an extension object, at least `minimum`; `fallback` when the member is
// absent and optional.
size_t size_member(const tinygltf::Value& object, const char* key, const std::string& where,
                   size_t minimum = 0, const size_t* fallback = nullptr) {
    if (!object.Has(key)) {
        if (fallback) return *fallback;
        throw LoadError(where + " without " + key);
    }
    const tinygltf::Value& v = object.Get(key);
    const double d = v.IsNumber() ? v.GetNumberAsDouble() : -1.0;
    if (!(d >= double(minimum)) || d > double(std::numeric_limits<uint32_t>::max()) ||
        d != double(size_t(d)))
        throw LoadError(where + " with an invalid " + key);
    return size_t(d);
}

std::string string_member(const tinygltf::Value& object, const char* key, const std::string& where,
                          const char* fallback = nullptr) {
    if (!object.Has(key) && fallback) return fallback;
    const tinygltf::Value& v = object.Get(key);
    if (!v.IsString()) throw LoadError(where + " without a valid " + key);
    return v.Get<std::string>();
}

// The bytes [offset, offset + length) of buffer `buffer`, after checking they lie inside it.
const unsigned char* buffer_range(const tinygltf::Model& model, size_t buffer, size_t offset,
                                  size_t length, const std::string& where) {
    if (buffer >= model.buffers.size()) throw LoadError(where + " in a buffer that does not exist");
    const std::vector<unsigned char>& data = model.buffers[buffer].data;
    if (offset > data.size() || length > data.size() - offset)
        throw LoadError(where + " past the end of its buffer");
    return data.data() + offset;
}

int append_buffer(tinygltf::Model* model, std::vector<unsigned char> bytes) {
    model->buffers.emplace_back();
    model->buffers.back().data = std::move(bytes);
    return static_cast<int>(model->buffers.size() - 1);
}

// The spec's rules on byteStride for each mode and filter.
bool stride_suits(size_t stride, const std::string& mode, const std::string& filter) {
    if (mode == "ATTRIBUTES") {
        if (stride % 4 != 0 || stride > 256) return false;
        if (filter == "OCTAHEDRAL") return stride == 4 || stride == 8;
        if (filter == "QUATERNION") return stride == 8;
        return true;
    }
    return (stride == 2 || stride == 4) && filter == "NONE";
}

void decode_meshopt_view(tinygltf::Model* model, size_t index) {
    tinygltf::BufferView& view = model->bufferViews[index];
    const auto found = view.extensions.find(kMeshopt);
    if (found == view.extensions.end()) return;
    const tinygltf::Value& ext = found->second;
    const std::string where = "buffer view " + std::to_string(index) + " has " + kMeshopt + " data";
    const size_t no_offset = 0;
    const size_t buffer = size_member(ext, "buffer", where);
    const size_t offset = size_member(ext, "byteOffset", where, 0, &no_offset);
    const size_t length = size_member(ext, "byteLength", where);
    const size_t stride = size_member(ext, "byteStride", where, 1);
    const size_t count = size_member(ext, "count", where, 1);
    const std::string mode = string_member(ext, "mode", where);
    const std::string filter = string_member(ext, "filter", where, "NONE");
    if (mode != "ATTRIBUTES" && mode != "TRIANGLES" && mode != "INDICES")
        throw LoadError(where + " of an unknown mode '" + mode + "'");
    if (filter != "NONE" && filter != "OCTAHEDRAL" && filter != "QUATERNION" &&
        filter != "EXPONENTIAL")
        throw LoadError(where + " with an unknown filter '" + filter + "'");
    if (!stride_suits(stride, mode, filter) || (view.byteStride && view.byteStride != stride))
        throw LoadError(where + " whose byteStride " + std::to_string(stride) + " does not suit " +
                        mode + " with filter " + filter);
    if (mode == "TRIANGLES" && count % 3 != 0)
        throw LoadError(where + " of triangles whose count is not a multiple of 3");
    if (count > (kMaxMeshoptExpansion * length + kMaxMeshoptExpansion) / stride)
        throw LoadError(where + " too short for its count of " + std::to_string(count));
    if (count * stride != view.byteLength)
        throw LoadError(where + " whose count times byteStride is not the view's byteLength");
    const unsigned char* source = buffer_range(*model, buffer, offset, length, where);

    std::vector<unsigned char> decoded(count * stride);
    const int status =
        mode == "ATTRIBUTES"
            ? meshopt_decodeVertexBuffer(decoded.data(), count, stride, source, length)
        : mode == "TRIANGLES"
            ? meshopt_decodeIndexBuffer(decoded.data(), count, stride, source, length)
            : meshopt_decodeIndexSequence(decoded.data(), count, stride, source, length);
    if (status != 0) throw LoadError(where + " that is corrupt or truncated");
    if (filter == "OCTAHEDRAL") meshopt_decodeFilterOct(decoded.data(), count, stride);
    if (filter == "QUATERNION") meshopt_decodeFilterQuat(decoded.data(), count, stride);
    if (filter == "EXPONENTIAL") meshopt_decodeFilterExp(decoded.data(), count, stride);
    view.buffer = append_buffer(model, std::move(decoded));
    view.byteOffset = 0;
}

template <typename T>
std::vector<unsigned char> converted(const draco::PointAttribute& attribute, size_t points,
                                     int components, const std::string& where) {
    std::vector<T> values(points * size_t(components));
    for (size_t p = 0; p < points; ++p) {
        const draco::AttributeValueIndex at =
            attribute.mapped_index(draco::PointIndex(static_cast<uint32_t>(p)));
        if (!attribute.ConvertValue<T>(at, static_cast<int8_t>(components),
                                       &values[p * components]))
            throw LoadError(where + " whose values do not convert to the accessor's type");
    }
    std::vector<unsigned char> bytes(values.size() * sizeof(T));
    std::memcpy(bytes.data(), values.data(), bytes.size());
    return bytes;
}

std::vector<unsigned char> converted(const draco::PointAttribute& attribute, size_t points,
                                     int components, int component_type, const std::string& where) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
            return converted<int8_t>(attribute, points, components, where);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return converted<uint8_t>(attribute, points, components, where);
        case TINYGLTF_COMPONENT_TYPE_SHORT:
            return converted<int16_t>(attribute, points, components, where);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return converted<uint16_t>(attribute, points, components, where);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return converted<uint32_t>(attribute, points, components, where);
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return converted<float>(attribute, points, components, where);
        default:
            throw LoadError(where + " for an accessor of an invalid component type");
    }
}

tinygltf::Accessor& accessor_at(tinygltf::Model* model, int index, const std::string& where) {
    if (index < 0 || size_t(index) >= model->accessors.size())
        throw LoadError(where + " for an accessor that does not exist");
    return model->accessors[index];
}

// Points `accessor` at `bytes`, a buffer of its own holding `count` tightly packed elements.
void refill(tinygltf::Model* model, tinygltf::Accessor* accessor, size_t count,
            std::vector<unsigned char> bytes, const std::string& where) {
    if (accessor->count != count)
        throw LoadError(where + " of " + std::to_string(count) + " elements for an accessor of " +
                        std::to_string(accessor->count));
    tinygltf::BufferView view;
    view.byteLength = bytes.size();
    view.buffer = append_buffer(model, std::move(bytes));
    model->bufferViews.push_back(view);
    accessor->bufferView = static_cast<int>(model->bufferViews.size() - 1);
    accessor->byteOffset = 0;
}

void decode_draco_primitive(tinygltf::Model* model, tinygltf::Primitive* primitive,
                            const std::string& primitive_name) {
    const auto found = primitive->extensions.find(kDraco);
    if (found == primitive->extensions.end()) return;
    const tinygltf::Value& ext = found->second;
    const std::string where = primitive_name + " has " + kDraco + " data";
    const size_t view_index = size_member(ext, "bufferView", where);
    if (view_index >= model->bufferViews.size())
        throw LoadError(where + " in a buffer view that does not exist");
    const tinygltf::BufferView& view = model->bufferViews[view_index];
    // A negative buffer index becomes one past any buffer, which buffer_range() refuses.
    const unsigned char* bytes = buffer_range(*model, static_cast<size_t>(view.buffer),
                                              view.byteOffset, view.byteLength, where);
    draco::DecoderBuffer input;
    input.Init(reinterpret_cast<const char*>(bytes), view.byteLength);
    draco::Decoder decoder;
    auto decoded = decoder.DecodePointCloudFromBuffer(&input);
    if (!decoded.ok())
        throw LoadError(where + " that Draco cannot decode (" +
                        as_clause(decoded.status().error_msg_string()) + ")");
    const draco::PointCloud& cloud = *decoded.value();
    const size_t points = cloud.num_points();

    const tinygltf::Value& attributes = ext.Get("attributes");
    if (!attributes.IsObject()) throw LoadError(where + " without attributes");
    for (const std::string& name : attributes.Keys()) {
        const std::string what = where + " for " + name;
        const tinygltf::Value& id = attributes.Get(name);
        const auto semantic = primitive->attributes.find(name);
        if (semantic == primitive->attributes.end())
            throw LoadError(what + ", an attribute the primitive does not have");
        const draco::PointAttribute* attribute = id.IsInt() && id.Get<int>() >= 0
                                                     ? cloud.GetAttributeByUniqueId(id.Get<int>())
                                                     : nullptr;
        if (!attribute) throw LoadError(what + " from a Draco attribute that is not there");
        tinygltf::Accessor& accessor = accessor_at(model, semantic->second, what);
        const int components = component_count(accessor);
        if (components != attribute->num_components())
            throw LoadError(what + " of " + std::to_string(int(attribute->num_components())) +
                            " components for an accessor of " + std::to_string(components));
        refill(model, &accessor, points,
               converted(*attribute, points, components, accessor.componentType, what), what);
    }
    if (primitive->indices < 0) return;
    const auto* mesh = dynamic_cast<const draco::Mesh*>(&cloud);
    if (!mesh) throw LoadError(where + " of points only, for a primitive with indices");
    std::vector<uint32_t> indices;
    indices.reserve(size_t(mesh->num_faces()) * 3);
    for (draco::FaceIndex f(0); f < mesh->num_faces(); ++f)
        for (const draco::PointIndex& p : mesh->face(f)) indices.push_back(p.value());
    std::vector<unsigned char> index_bytes(indices.size() * sizeof(uint32_t));
    std::memcpy(index_bytes.data(), indices.data(), index_bytes.size());
    tinygltf::Accessor& accessor = accessor_at(model, primitive->indices, where + " for indices");
    accessor.componentType = TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
    refill(model, &accessor, indices.size(), std::move(index_bytes), where + " for indices");
}

}  // namespace

bool prepare_for_tinygltf(const std::vector<uint8_t>& bytes, std::vector<uint8_t>* prepared) {
    const std::string_view text = json_text(bytes);
    if (text.find(kDraco) == std::string_view::npos &&
        text.find(kMeshopt) == std::string_view::npos)
        return false;
    json doc = json::parse(text.begin(), text.end(), nullptr, /*allow_exceptions=*/false);
    if (!doc.is_object()) return false;  // tinygltf names what is wrong with it
    const bool draco = point_draco_indices_at_their_data(doc);
    const bool meshopt = replace_fallback_buffers(doc, is_glb(bytes));
    if (!draco && !meshopt) return false;
    *prepared = with_json_text(bytes, doc.dump());
    return true;
}

void decompress(tinygltf::Model* model) {
    // Views first: a Draco primitive's data may itself sit in a meshopt view.
    for (size_t v = 0; v < model->bufferViews.size(); ++v) decode_meshopt_view(model, v);
    for (size_t m = 0; m < model->meshes.size(); ++m)
        for (size_t p = 0; p < model->meshes[m].primitives.size(); ++p)
            decode_draco_primitive(model, &model->meshes[m].primitives[p],
                                   "mesh " + std::to_string(m) + " ('" + model->meshes[m].name +
                                       "') primitive " + std::to_string(p));
}

}  // namespace sweepskin::gltf
