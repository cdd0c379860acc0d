// glTF 2.0 §3.6 (buffers, buffer views, accessors) and §3.6.2.3 (sparse accessors).
#include "accessor.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>

namespace sweepskin::gltf {
namespace {

// An accessor without a buffer view is all zeros plus its sparse values; 16M values (128 MiB as
// doubles) is far beyond any character's vertex count.
constexpr size_t kMaxValuesWithoutData = size_t(1) << 24;

size_t component_size(int component_type) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

template <typename T>
T read_as(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
}

double read_component(const uint8_t* p, int component_type, bool normalized) {
    switch (component_type) {
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const double v = read_as<int8_t>(p);
            return normalized ? std::max(v / 127.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: {
            const double v = read_as<uint8_t>(p);
            return normalized ? v / 255.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            const double v = read_as<int16_t>(p);
            return normalized ? std::max(v / 32767.0, -1.0) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            const double v = read_as<uint16_t>(p);
            return normalized ? v / 65535.0 : v;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            return read_as<uint32_t>(p);
        default:
            return read_as<float>(p);
    }
}

std::string accessor_name(int index, const char* what) {
    return "accessor " + std::to_string(index) + " (" + what + ")";
}

// Start and stride of `count` elements of `element_size` bytes stored in a buffer view, after
// checking that the last one ends inside the buffer.
const uint8_t* view_data(const tinygltf::Model& model, int view_index, size_t byte_offset,
                         size_t count, size_t element_size, size_t* stride,
                         const std::string& name) {
    if (view_index < 0 || size_t(view_index) >= model.bufferViews.size())
        throw LoadError(name + " refers to a missing buffer view");
    const tinygltf::BufferView& view = model.bufferViews[view_index];
    if (view.buffer < 0 || size_t(view.buffer) >= model.buffers.size())
        throw LoadError(name + " refers to a missing buffer");
    const std::vector<unsigned char>& buffer = model.buffers[view.buffer].data;
    *stride = view.byteStride ? view.byteStride : element_size;
    if (*stride < element_size)
        throw LoadError(name + " has a byte stride smaller than its element");
    if (view.byteOffset > buffer.size() || view.byteLength > buffer.size() - view.byteOffset ||
        byte_offset > view.byteLength)
        throw LoadError(name + " reads past the end of its buffer");
    // Divide rather than multiply: a count from the file can make count * stride wrap around.
    const size_t room = view.byteLength - byte_offset;
    if (count > 0 && (room < element_size || count - 1 > (room - element_size) / *stride))
        throw LoadError(name + " reads past the end of its buffer");
    return buffer.data() + view.byteOffset + byte_offset;
}

const tinygltf::Accessor& get(const tinygltf::Model& model, int index, const char* what) {
    if (index < 0 || size_t(index) >= model.accessors.size())
        throw LoadError(accessor_name(index, what) + " does not exist");
    return model.accessors[index];
}

// Dense values as doubles: the base data (zeros without a buffer view), then sparse overrides.
std::vector<double> read_doubles(const tinygltf::Model& model, int index, const char* what) {
    const tinygltf::Accessor& a = get(model, index, what);
    const std::string name = accessor_name(index, what);
    const size_t csize = component_size(a.componentType);
    const int ncomp = component_count(a);
    if (csize == 0 || ncomp <= 0) throw LoadError(name + " has an invalid component type");
    const size_t element = csize * size_t(ncomp);
    // Matrices of 1- and 2-byte components pad each column to 4 bytes (spec §3.6.2.4).
    const size_t rows = a.type == TINYGLTF_TYPE_MAT2   ? 2
                        : a.type == TINYGLTF_TYPE_MAT3 ? 3
                        : a.type == TINYGLTF_TYPE_MAT4 ? 4
                                                       : 0;
    const size_t column_stride = rows ? ((rows * csize + 3) & ~size_t(3)) : 0;
    const size_t padded_element = rows ? column_stride * rows : element;
    auto decode = [&](const uint8_t* p, double* dst) {
        for (int c = 0; c < ncomp; ++c) {
            const size_t at = rows ? (c / rows) * column_stride + (c % rows) * csize : c * csize;
            dst[c] = read_component(p + at, a.componentType, a.normalized);
        }
    };
    // Validate the count before allocating: with a buffer view the data bounds it; without one
    // (zeros under sparse values) nothing does, so cap it.
    const uint8_t* base = nullptr;
    size_t stride = 0;
    if (a.bufferView >= 0)
        base = view_data(model, a.bufferView, a.byteOffset, a.count, padded_element, &stride, name);
    else if (a.count > kMaxValuesWithoutData / size_t(ncomp))
        throw LoadError(name + " has no buffer view and more elements than sweepskin accepts");
    std::vector<double> out(a.count * size_t(ncomp), 0.0);
    if (base)
        for (size_t i = 0; i < a.count; ++i) decode(base + i * stride, &out[i * ncomp]);
    if (a.sparse.isSparse) {
        const size_t n = size_t(std::max(a.sparse.count, 0));
        const int itype = a.sparse.indices.componentType;
        const size_t isize = component_size(itype);
        if (isize == 0 || itype == TINYGLTF_COMPONENT_TYPE_FLOAT ||
            itype == TINYGLTF_COMPONENT_TYPE_BYTE || itype == TINYGLTF_COMPONENT_TYPE_SHORT)
            throw LoadError(name + " has sparse indices of an invalid type");
        size_t istride = 0, vstride = 0;
        const uint8_t* idx = view_data(model, a.sparse.indices.bufferView,
                                       size_t(std::max(a.sparse.indices.byteOffset, 0)), n, isize,
                                       &istride, name + " sparse indices");
        const uint8_t* val = view_data(model, a.sparse.values.bufferView,
                                       size_t(std::max(a.sparse.values.byteOffset, 0)), n,
                                       padded_element, &vstride, name + " sparse values");
        // Sparse data is tightly packed regardless of any byteStride on its views.
        istride = isize;
        vstride = padded_element;
        for (size_t s = 0; s < n; ++s) {
            const size_t target = size_t(read_component(idx + s * istride, itype, false));
            if (target >= a.count) throw LoadError(name + " has a sparse index out of range");
            decode(val + s * vstride, &out[target * ncomp]);
        }
    }
    return out;
}

}  // namespace

std::string as_clause(const std::string& message) {
    std::string s = message.substr(0, message.find('\n'));
    while (!s.empty() && (s.back() == '.' || std::isspace(static_cast<unsigned char>(s.back()))))
        s.pop_back();
    for (size_t at = s.find(". "); at != std::string::npos; at = s.find(". ", at))
        s.replace(at, 2, "; ");
    for (char& c : s)
        if (static_cast<unsigned char>(c) < 0x20) c = ' ';
    return s;
}

int component_count(const tinygltf::Accessor& accessor) {
    return tinygltf::GetNumComponentsInType(static_cast<uint32_t>(accessor.type));
}

std::vector<float> read_floats(const tinygltf::Model& model, int index, const char* what) {
    const std::vector<double> d = read_doubles(model, index, what);
    std::vector<float> out(d.size());
    for (size_t i = 0; i < d.size(); ++i) {
        // Compared as doubles: a double beyond float's range has no float to become.
        if (!(std::fabs(d[i]) <= double(std::numeric_limits<float>::max())))
            throw LoadError(accessor_name(index, what) +
                            " holds a NaN, an infinite value or one beyond a float's range");
        out[i] = static_cast<float>(d[i]);
    }
    return out;
}

std::vector<uint32_t> read_uints(const tinygltf::Model& model, int index, const char* what) {
    if (get(model, index, what).componentType == TINYGLTF_COMPONENT_TYPE_FLOAT)
        throw LoadError(accessor_name(index, what) + " must hold integers, not floats");
    const std::vector<double> d = read_doubles(model, index, what);
    std::vector<uint32_t> out(d.size());
    for (size_t i = 0; i < d.size(); ++i) {
        if (!(d[i] >= 0.0)) throw LoadError(accessor_name(index, what) + " holds a negative index");
        out[i] = static_cast<uint32_t>(d[i]);  // from at most 32-bit integer components
    }
    return out;
}

}  // namespace sweepskin::gltf
