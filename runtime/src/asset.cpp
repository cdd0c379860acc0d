// The `.sweep` container (docs/design.md §4). Layout:
//   header   (32 bytes) magic "SWEEPSK\0", u32 version, u32 flags (bit 0: no scene sections,
//            serialize_sweep), u32 section count,
//            u32 reserved, u64 file size
//   table    per section: char tag[4], u32 CRC-32 of its stored bytes, u64 offset, u64 stored
//            size, u64 inflated size (0: stored as is; else deflated by zlib, from version 5)
//   sections each starting on a 16-byte boundary, zero padded
// All integers and floats are little-endian; strings and arrays are a u32 count then the items.
#include "sweepskin/asset.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <type_traits>

#include <zlib.h>

#include "sweepskin/lattice_evaluator.h"

namespace sweepskin {
namespace {

static_assert(sizeof(float) == 4 && sizeof(glm::vec3) == 12 && sizeof(glm::mat4) == 64);
constexpr char kMagic[8] = {'S', 'W', 'E', 'E', 'P', 'S', 'K', '\0'};
constexpr size_t kHeaderSize = 32, kEntrySize = 32, kAlign = 16;

bool little_endian() {
    const uint16_t one = 1;
    uint8_t first;
    std::memcpy(&first, &one, 1);
    return first == 1;
}

struct FormatError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

// Every float of an asset is finite and at most this in magnitude: a character's numbers are
// far smaller in any unit, and the deformers square and multiply them (a cofactor normal's
// length is a fourth power), which stays finite in float below this.
constexpr float kLargestValue = 1e9f;
constexpr const char* kUnusableValue = "holds a NaN, an infinite value or one beyond 1e9";
bool usable(float f) {
    return std::fabs(f) <= kLargestValue;  // false for NaN too
}

class Writer {
  public:
    std::vector<uint8_t> bytes;

    template <typename T>
    void pod(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        const size_t at = bytes.size();
        bytes.resize(at + sizeof(T));
        std::memcpy(bytes.data() + at, &v, sizeof(T));
    }
    void u32(uint32_t v) { pod(v); }
    void str(const std::string& s) {
        u32(uint32_t(s.size()));
        bytes.insert(bytes.end(), s.begin(), s.end());
    }
    template <typename T>
    void array(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        u32(uint32_t(v.size()));
        const size_t at = bytes.size();
        bytes.resize(at + v.size() * sizeof(T));
        if (!v.empty()) std::memcpy(bytes.data() + at, v.data(), v.size() * sizeof(T));
    }
};

class Reader {
  public:
    Reader(const uint8_t* data, size_t size, const char* section, uint32_t format_version)
        : version(format_version), data_(data), size_(size), section_(section) {}

    const uint32_t version;  // the file's format version: what its sections hold

    template <typename T>
    T pod() {
        static_assert(std::is_trivially_copyable_v<T>);
        need(sizeof(T));
        T v;
        std::memcpy(&v, data_ + at_, sizeof(T));
        at_ += sizeof(T);
        check_finite(&v, 1);
        return v;
    }
    uint32_t u32() { return pod<uint32_t>(); }
    float f32() { return pod<float>(); }
    // A count of items of `item_size` bytes each that must fit in what is left.
    uint32_t count(size_t item_size) {
        const uint32_t n = u32();
        if (item_size && n > (size_ - at_) / item_size)
            fail("holds a count larger than the section");
        return n;
    }
    std::string str() {
        const uint32_t n = count(1);
        std::string s(reinterpret_cast<const char*>(data_ + at_), n);
        at_ += n;
        return s;
    }
    template <typename T>
    std::vector<T> array() {
        const uint32_t n = count(sizeof(T));
        std::vector<T> v(n);
        if (n) std::memcpy(v.data(), data_ + at_, n * sizeof(T));
        at_ += n * sizeof(T);
        check_finite(v.data(), n);
        return v;
    }
    void finish() const {
        if (at_ != size_) fail("has trailing bytes");
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw FormatError(std::string("its ") + section_ + " section " + what);
    }

  private:
    void need(size_t n) const {
        if (n > size_ - at_) fail("is truncated");
    }
    // Every float of the asset must be usable(); T's floats are found by its layout.
    template <typename T>
    void check_finite(const T* v, size_t n) const {
        if constexpr (std::is_same_v<T, float> || std::is_same_v<T, glm::vec2> ||
                      std::is_same_v<T, glm::vec3> || std::is_same_v<T, glm::vec4> ||
                      std::is_same_v<T, glm::mat4> || std::is_same_v<T, KeyEllipsoid>) {
            const float* f = reinterpret_cast<const float*>(v);
            for (size_t i = 0; i < n * sizeof(T) / sizeof(float); ++i)
                if (!usable(f[i])) fail(kUnusableValue);
        } else if constexpr (std::is_same_v<T, LimbVertex>) {
            for (size_t i = 0; i < n; ++i)
                if (!usable(v[i].s) || !usable(v[i].v) || !usable(v[i].u) || !usable(v[i].residual))
                    fail(kUnusableValue);
        }
    }
    const uint8_t* data_;
    size_t size_, at_ = 0;
    const char* section_;
};

// ---- sections -------------------------------------------------------------------------------

void write_skeleton(Writer& w, const Scene& s) {
    w.array(s.skeleton.parents);
    w.u32(uint32_t(s.skeleton.names.size()));
    for (const std::string& n : s.skeleton.names) w.str(n);
    w.array(s.skeleton.rest);
    w.array(s.source_nodes);
}
void read_skeleton(Reader& r, Scene& s) {
    s.skeleton.parents = r.array<int32_t>();
    const uint32_t n = r.count(4);
    for (uint32_t i = 0; i < n; ++i) s.skeleton.names.push_back(r.str());
    s.skeleton.rest = r.array<Transform>();
    for (const Transform& t : s.skeleton.rest) {
        const float* f = &t.translation.x;
        for (size_t i = 0; i < sizeof(Transform) / 4; ++i)
            if (!usable(f[i])) r.fail(kUnusableValue);
    }
    s.source_nodes = r.array<int32_t>();
    if (!s.skeleton.valid() || s.source_nodes.size() != s.skeleton.size())
        r.fail("has inconsistent node arrays or a child listed before its parent");
}

void write_meshes(Writer& w, const Scene& s) {
    w.u32(uint32_t(s.meshes.size()));
    for (const Mesh& m : s.meshes) {
        w.str(m.name);
        w.array(m.default_weights);
        w.u32(uint32_t(m.primitives.size()));
        for (const Primitive& p : m.primitives) {
            w.array(p.positions), w.array(p.normals), w.array(p.tangents), w.array(p.uvs);
            w.array(p.indices), w.u32(p.influences), w.array(p.joints), w.array(p.weights);
            w.u32(uint32_t(p.targets.size()));
            for (const MorphTarget& t : p.targets)
                w.array(t.positions), w.array(t.normals), w.array(t.tangents);
            w.pod(p.material);
        }
    }
}
void read_meshes(Reader& r, Scene& s) {
    const uint32_t meshes = r.count(12);
    for (uint32_t i = 0; i < meshes; ++i) {
        Mesh m;
        m.name = r.str();
        m.default_weights = r.array<float>();
        const uint32_t prims = r.count(40);
        for (uint32_t k = 0; k < prims; ++k) {
            Primitive p;
            p.positions = r.array<glm::vec3>(), p.normals = r.array<glm::vec3>();
            if (r.version >= 4) p.tangents = r.array<glm::vec4>();
            p.uvs = r.array<glm::vec2>(), p.indices = r.array<uint32_t>();
            p.influences = r.u32(), p.joints = r.array<uint16_t>(), p.weights = r.array<float>();
            const size_t n = p.positions.size();
            if (p.normals.size() != n || (!p.tangents.empty() && p.tangents.size() != n) ||
                (!p.uvs.empty() && p.uvs.size() != n) || p.indices.size() % 3 || p.influences > 8 ||
                p.joints.size() != n * p.influences || p.weights.size() != n * p.influences)
                r.fail("has a primitive whose arrays do not match its vertex count");
            for (uint32_t index : p.indices)
                if (index >= n) r.fail("has a triangle index past its vertex count");
            const uint32_t targets = r.count(8);
            if (targets != m.default_weights.size())
                r.fail("has a primitive with the wrong number of morph targets");
            for (uint32_t t = 0; t < targets; ++t) {
                MorphTarget target;
                target.positions = r.array<glm::vec3>(), target.normals = r.array<glm::vec3>();
                if (r.version >= 4) target.tangents = r.array<glm::vec3>();
                if ((!target.positions.empty() && target.positions.size() != n) ||
                    (!target.normals.empty() && target.normals.size() != n) ||
                    (!target.tangents.empty() &&
                     (target.tangents.size() != n || p.tangents.empty())))
                    r.fail("has a morph target whose size does not match its primitive");
                p.targets.push_back(std::move(target));
            }
            p.material = r.pod<int32_t>();
            m.primitives.push_back(std::move(p));
        }
        s.meshes.push_back(std::move(m));
    }
}

void write_skins(Writer& w, const Scene& s) {
    w.u32(uint32_t(s.skins.size()));
    for (const Skin& k : s.skins) w.str(k.name), w.array(k.joints), w.array(k.inverse_binds);
}
void read_skins(Reader& r, Scene& s) {
    const uint32_t n = r.count(12);
    for (uint32_t i = 0; i < n; ++i) {
        Skin k;
        k.name = r.str(), k.joints = r.array<int32_t>(), k.inverse_binds = r.array<glm::mat4>();
        if (k.joints.empty() || k.inverse_binds.size() != k.joints.size())
            r.fail("has a skin without one matrix per joint");
        for (int32_t j : k.joints)
            if (j < 0 || size_t(j) >= s.skeleton.size())
                r.fail("has a skin joint that is not a node");
        s.skins.push_back(std::move(k));
    }
}

void write_instances(Writer& w, const Scene& s) {
    w.array(s.instances);
    w.array(s.rest_weights);
}
void read_instances(Reader& r, Scene& s) {
    s.instances = r.array<MeshInstance>();
    s.rest_weights = r.array<float>();
    for (const MeshInstance& inst : s.instances) {
        if (inst.node < 0 || size_t(inst.node) >= s.skeleton.size() || inst.mesh < 0 ||
            size_t(inst.mesh) >= s.meshes.size() || inst.skin < -1 ||
            inst.skin >= int32_t(s.skins.size()))
            r.fail("has a mesh instance whose node, mesh or skin does not exist");
        const Mesh& m = s.meshes[inst.mesh];
        if (inst.weights_count != m.default_weights.size() ||
            size_t(inst.weights_offset) + inst.weights_count > s.rest_weights.size())
            r.fail("has a mesh instance whose morph weights are out of range");
        for (const Primitive& p : m.primitives) {
            if (inst.skin < 0) continue;
            if (p.influences == 0) r.fail("has a skinned instance whose mesh has no skin weights");
            for (uint16_t j : p.joints)
                if (j >= s.skins[inst.skin].joints.size())
                    r.fail("has a vertex joint index past its skin");
        }
    }
}

void write_clips(Writer& w, const Scene& s) {
    w.u32(uint32_t(s.clips.size()));
    for (const Clip& c : s.clips) {
        w.str(c.name), w.pod(c.start), w.pod(c.duration);
        w.u32(uint32_t(c.channels.size()));
        for (const Channel& ch : c.channels) {
            w.pod(ch.node), w.pod(uint8_t(ch.path)), w.pod(uint8_t(ch.interpolation));
            w.u32(ch.components), w.u32(ch.weights_offset), w.array(ch.times), w.array(ch.values);
        }
    }
}
void read_clips(Reader& r, Scene& s) {
    const uint32_t n = r.count(16);
    for (uint32_t i = 0; i < n; ++i) {
        Clip c;
        c.name = r.str(), c.start = r.f32(), c.duration = r.f32();
        const uint32_t channels = r.count(22);
        for (uint32_t k = 0; k < channels; ++k) {
            Channel ch;
            ch.node = r.pod<int32_t>();
            const uint8_t path = r.pod<uint8_t>(), interp = r.pod<uint8_t>();
            if (path > uint8_t(ChannelPath::weights) ||
                interp > uint8_t(Interpolation::cubic_spline))
                r.fail("has a channel of unknown kind");
            ch.path = ChannelPath(path), ch.interpolation = Interpolation(interp);
            ch.components = r.u32(), ch.weights_offset = r.u32();
            ch.times = r.array<float>(), ch.values = r.array<float>();
            const size_t per_key =
                (ch.interpolation == Interpolation::cubic_spline ? 3 : 1) * size_t(ch.components);
            if (ch.node < 0 || size_t(ch.node) >= s.skeleton.size() || ch.times.empty() ||
                ch.values.size() != ch.times.size() * per_key)
                r.fail("has a channel whose node or key count is out of range");
            for (size_t t = 1; t < ch.times.size(); ++t)
                if (!(ch.times[t] > ch.times[t - 1])) r.fail("has key times that do not increase");
            c.channels.push_back(std::move(ch));
        }
        s.clips.push_back(std::move(c));
    }
}

void write_spline(Writer& w, const CubicSpline& s) {
    w.array(s.knots), w.array(s.values), w.array(s.second);
}
CubicSpline read_spline(Reader& r) {
    CubicSpline s{r.array<float>(), r.array<float>(), r.array<float>()};
    if (s.knots.empty() || s.values.size() != s.knots.size() || s.second.size() != s.knots.size())
        r.fail("has a spline with mismatched arrays");
    for (size_t i = 1; i < s.knots.size(); ++i)
        if (!(s.knots[i] > s.knots[i - 1])) r.fail("has spline knots that do not increase");
    return s;
}

void write_limbs(Writer& w, const SweepAsset& a) {
    w.u32(uint32_t(a.limbs.size()));
    for (const Limb& l : a.limbs) {
        w.str(l.name), w.pod(uint8_t(l.kind)), w.pod(uint8_t(l.side));
        for (int32_t j : l.joints) w.pod(j);
        w.pod(l.frame_x[0]), w.pod(l.frame_x[1]), w.pod(l.rest_length[0]), w.pod(l.rest_length[1]);
        w.pod(l.hinge_offset), w.pod(l.s_begin), w.pod(l.s_end);
        for (const CubicSpline* s :
             {&l.profile.center_x, &l.profile.center_y, &l.profile.semi_x, &l.profile.semi_y})
            write_spline(w, *s);
        w.array(l.keys);
        w.array(l.twist_profile);
        w.pod(l.twist_reach);
    }
}
void read_limbs(Reader& r, SweepAsset& a) {
    const uint32_t n = r.count(16);
    for (uint32_t i = 0; i < n; ++i) {
        Limb l;
        l.name = r.str();
        const uint8_t kind = r.pod<uint8_t>(), side = r.pod<uint8_t>();
        if (kind > uint8_t(LimbKind::leg) || side > uint8_t(Side::right))
            r.fail("has a limb of unknown kind");
        l.kind = LimbKind(kind), l.side = Side(side);
        for (int32_t& j : l.joints) {
            j = r.pod<int32_t>();
            if (j < 0 || size_t(j) >= a.scene.skeleton.size())
                r.fail("has a limb joint that is not a node");
        }
        l.frame_x[0] = r.pod<glm::vec3>(), l.frame_x[1] = r.pod<glm::vec3>();
        l.rest_length[0] = r.f32(), l.rest_length[1] = r.f32();
        l.hinge_offset = r.f32(), l.s_begin = r.f32(), l.s_end = r.f32();
        // Scale-free bounds a baked limb always meets, and without which the sweep divides by
        // nearly nothing: each bone at least 1e-3 of the limb, a hinge offset, unit frames.
        const float length = l.rest_length[0] + l.rest_length[1];
        if (!(l.rest_length[0] >= 1e-3f * length) || !(l.rest_length[1] >= 1e-3f * length) ||
            !(l.s_end > l.s_begin) || !(l.hinge_offset >= 1e-6f * length))
            r.fail("has a limb with zero-length bones or an empty range");
        for (const glm::vec3& x : l.frame_x)
            if (!(std::fabs(glm::dot(x, x) - 1.0f) < 1e-3f))
                r.fail("has a limb whose plane frame is not unit");
        for (CubicSpline* s :
             {&l.profile.center_x, &l.profile.center_y, &l.profile.semi_x, &l.profile.semi_y})
            *s = read_spline(r);
        l.keys = r.array<KeyEllipsoid>();
        l.twist_profile = r.array<float>();
        const std::vector<float>& p = l.twist_profile;
        if (!p.empty() && (p.size() < 2 || p.front() != 0.0f || p.back() != 1.0f ||
                           !std::is_sorted(p.begin(), p.end())))
            r.fail("has a twist profile that does not rise from 0 to 1");
        l.twist_reach = r.f32();
        if (!(l.twist_reach >= 0.0f && l.twist_reach < l.rest_length[0]))
            r.fail("has a twist that reaches past its upper bone");
        a.limbs.push_back(std::move(l));
    }
}

// Version 3 to 5 lattices: size and float control values.
Lattice read_float_lattice(Reader& r) {
    Lattice l;
    l.columns = r.u32(), l.cells = r.u32(), l.control = r.array<float>();
    if (!l.valid()) r.fail("has a lattice whose size does not match its control values");
    return l;
}
// From version 6 a level is its size, its step and, where the step holds every value exactly
// (quantize), 16-bit codes; otherwise (step 0) floats.
void write_level(Writer& w, const Lattice& l) {
    std::vector<int16_t> codes;
    for (float c : l.control) {
        const long code = l.step > 0.0f ? std::lround(c / l.step) : 0;
        if (l.step == 0.0f || std::abs(code) > 32767 || float(code) * l.step != c) break;
        codes.push_back(int16_t(code));
    }
    const bool quantized = codes.size() == l.control.size();
    w.u32(l.columns), w.u32(l.cells), w.pod(quantized ? l.step : 0.0f);
    if (quantized)
        w.array(codes);
    else
        w.array(l.control);
}
Lattice read_level(Reader& r) {
    Lattice l;
    l.columns = r.u32(), l.cells = r.u32(), l.step = r.f32();
    if (l.step < 0.0f) r.fail("has a lattice with a negative step");
    if (l.step > 0.0f)
        for (int16_t code : r.array<int16_t>()) l.control.push_back(float(code) * l.step);
    else
        l.control = r.array<float>();
    if (!l.valid()) r.fail("has a lattice whose size does not match its control values");
    return l;
}
void write_layers(Writer& w, const SweepAsset& a) {
    for (const Limb& l : a.limbs) {
        w.u32(uint32_t(l.layers.size()));
        for (const DisplacementLayer& layer : l.layers) {
            w.u32(layer.instance), w.u32(layer.primitive), w.pod(layer.s_begin), w.pod(layer.s_end);
            w.array(layer.v_table);
            // The collapsed lattice is the levels' sum (scale_detail), rebuilt on reading; a
            // layer built without levels is its one level.
            const bool one = layer.levels.empty();
            w.u32(one ? 1u : uint32_t(layer.levels.size()));
            if (one) write_level(w, layer.lattice);
            for (const Lattice& level : layer.levels) write_level(w, level);
        }
    }
}
void read_layers(Reader& r, SweepAsset& a) {
    for (Limb& l : a.limbs) {
        const uint32_t layers = r.count(32);
        for (uint32_t i = 0; i < layers; ++i) {
            DisplacementLayer layer;
            layer.instance = r.u32(), layer.primitive = r.u32(), layer.s_begin = r.f32(),
            layer.s_end = r.f32();
            if (layer.instance >= a.scene.instances.size() ||
                layer.primitive >=
                    a.scene.meshes[a.scene.instances[layer.instance].mesh].primitives.size())
                r.fail("has a layer whose source primitive does not exist");
            if (!(layer.s_end > layer.s_begin)) r.fail("has a layer with an empty range");
            layer.v_table = r.array<float>();
            for (size_t k = 1; k < layer.v_table.size(); ++k)
                if (layer.v_table[k] < layer.v_table[k - 1]) r.fail("has a v table that decreases");
            if (!layer.v_table.empty() &&
                (layer.v_table.size() < 2 || layer.v_table.front() != 0.0f ||
                 layer.v_table.back() != 1.0f))
                r.fail("has a v table that does not run from 0 to 1");
            if (r.version < 6) {
                layer.lattice = read_float_lattice(r);
                const uint32_t levels = r.count(12);
                for (uint32_t k = 0; k < levels; ++k) layer.levels.push_back(read_float_lattice(r));
            } else {
                const uint32_t levels = r.count(16);
                if (levels == 0) r.fail("has a layer without a lattice");
                for (uint32_t k = 0; k < levels; ++k) {
                    layer.levels.push_back(read_level(r));
                    const Lattice &fine = layer.levels.back(), &coarse = layer.levels.front();
                    if (fine.columns != coarse.columns << k || fine.cells != coarse.cells << k)
                        r.fail("has lattice levels that do not each double the one before");
                }
                layer.lattice = scale_detail(layer.levels, {});
            }
            l.layers.push_back(std::move(layer));
        }
    }
}

void write_bindings(Writer& w, const SweepAsset& a) {
    w.pod(a.height);
    for (const Limb& l : a.limbs) w.array(l.vertices);
}
void read_bindings(Reader& r, SweepAsset& a) {
    a.height = r.f32();
    const size_t total = vertex_count(a.scene);
    for (Limb& l : a.limbs) {
        l.vertices = r.array<LimbVertex>();
        for (const LimbVertex& v : l.vertices)
            if (v.vertex >= total || v.layer >= l.layers.size())
                r.fail("binds a vertex or layer that the asset does not have");
    }
}

struct Section {
    char tag[4];
    void (*write)(Writer&, const SweepAsset&);
    void (*read)(Reader&, SweepAsset&);
};
// In dependency order: a section is read after those its indices refer to.
const Section kSections[] = {
    {{'S', 'K', 'E', 'L'},
     [](Writer& w, const SweepAsset& a) { write_skeleton(w, a.scene); },
     [](Reader& r, SweepAsset& a) { read_skeleton(r, a.scene); }},
    {{'M', 'E', 'S', 'H'},
     [](Writer& w, const SweepAsset& a) { write_meshes(w, a.scene); },
     [](Reader& r, SweepAsset& a) { read_meshes(r, a.scene); }},
    {{'S', 'K', 'I', 'N'},
     [](Writer& w, const SweepAsset& a) { write_skins(w, a.scene); },
     [](Reader& r, SweepAsset& a) { read_skins(r, a.scene); }},
    {{'I', 'N', 'S', 'T'},
     [](Writer& w, const SweepAsset& a) { write_instances(w, a.scene); },
     [](Reader& r, SweepAsset& a) { read_instances(r, a.scene); }},
    {{'C', 'L', 'I', 'P'},
     [](Writer& w, const SweepAsset& a) { write_clips(w, a.scene); },
     [](Reader& r, SweepAsset& a) { read_clips(r, a.scene); }},
    {{'L', 'I', 'M', 'B'}, write_limbs, read_limbs},
    {{'L', 'A', 'T', 'T'}, write_layers, read_layers},
    {{'B', 'I', 'N', 'D'}, write_bindings, read_bindings},
    {{'M', 'E', 'T', 'A'},
     [](Writer& w, const SweepAsset& a) { w.str(a.metadata); },
     [](Reader& r, SweepAsset& a) { a.metadata = r.str(); }},
};
constexpr size_t kSectionCount = sizeof(kSections) / sizeof(kSections[0]);
// The sections after the scene's: what serialize_sweep writes, the header flagging it.
constexpr size_t kFirstSweepSection = 5;
constexpr uint32_t kSceneOmitted = 1;

uint32_t crc_of(const uint8_t* data, size_t size) {
    return uint32_t(crc32(0L, data, uInt(size)));
}

// A section's bytes as stored: deflated where that makes them smaller (meshes, clips and
// bindings repeat much: a mesh's section deflates to 20-40 %), else as they are (inflated size
// 0). zlib at a fixed level, so the same asset always gives the same bytes.
std::vector<uint8_t> stored_bytes(const std::vector<uint8_t>& raw, uint64_t* inflated_size) {
    uLongf size = compressBound(uLong(raw.size()));
    std::vector<uint8_t> deflated(size);
    *inflated_size = 0;
    if (compress2(deflated.data(), &size, raw.data(), uLong(raw.size()), 6) != Z_OK ||
        size >= raw.size())
        return raw;
    deflated.resize(size);
    *inflated_size = raw.size();
    return deflated;
}

// Deflate expands at most 1032 to 1, so a larger claim is damage, refused before allocating.
constexpr uint64_t kMaxInflation = 1032;

std::vector<uint8_t> inflated_bytes(const uint8_t* stored, size_t size, uint64_t inflated_size,
                                    const std::string& tag) {
    if (inflated_size > kMaxInflation * size || inflated_size > uint64_t(uLongf(-1)))
        throw FormatError("has a " + tag + " section that claims to inflate past what deflate can");
    std::vector<uint8_t> raw(inflated_size);
    uLongf out = uLongf(inflated_size);
    if (uncompress(raw.data(), &out, stored, uLong(size)) != Z_OK || out != inflated_size)
        throw FormatError("has a " + tag + " section that does not inflate to its size");
    return raw;
}

template <typename T>
T load_le(const uint8_t* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    return v;
}

// The header, the table and sections `first` on; `flags` says which were left out.
std::vector<uint8_t> write_sections(const SweepAsset& asset, size_t first, uint32_t flags) {
    Writer out;
    const size_t count = kSectionCount - first, table = kHeaderSize;
    out.bytes.assign(table + count * kEntrySize, 0);
    std::memcpy(out.bytes.data(), kMagic, 8);
    for (size_t i = 0; i < count; ++i) {
        const Section& kind = kSections[first + i];
        Writer section;
        kind.write(section, asset);
        uint64_t inflated_size;
        const std::vector<uint8_t> stored = stored_bytes(section.bytes, &inflated_size);
        while (out.bytes.size() % kAlign) out.bytes.push_back(0);
        const uint64_t offset = out.bytes.size(), size = stored.size();
        const uint32_t crc = crc_of(stored.data(), stored.size());
        out.bytes.insert(out.bytes.end(), stored.begin(), stored.end());
        uint8_t* entry = out.bytes.data() + table + i * kEntrySize;
        std::memcpy(entry, kind.tag, 4);
        std::memcpy(entry + 4, &crc, 4);
        std::memcpy(entry + 8, &offset, 8);
        std::memcpy(entry + 16, &size, 8);
        std::memcpy(entry + 24, &inflated_size, 8);
    }
    while (out.bytes.size() % kAlign) out.bytes.push_back(0);
    const uint32_t version = kAssetVersion, sections = uint32_t(count);
    const uint64_t file_size = out.bytes.size();
    std::memcpy(out.bytes.data() + 8, &version, 4);
    std::memcpy(out.bytes.data() + 12, &flags, 4);
    std::memcpy(out.bytes.data() + 16, &sections, 4);
    std::memcpy(out.bytes.data() + 24, &file_size, 8);
    return out.bytes;
}

// Sections `first` on into `asset`; from kFirstSweepSection on they are read against the scene
// `asset` holds, which is kept (and left as it was on failure).
bool read_sections(Span<const uint8_t> bytes, const std::string& name, size_t first,
                   SweepAsset* asset, std::string* error) {
    const bool sweep_only = first == kFirstSweepSection;
    SweepAsset out;
    if (sweep_only) out.scene = std::move(asset->scene);
    try {
        if (!little_endian()) throw FormatError("cannot be read on a big-endian machine");
        if (bytes.size < kHeaderSize || std::memcmp(bytes.data, kMagic, 8) != 0)
            throw FormatError("is not a .sweep asset (wrong magic)");
        const uint32_t version = load_le<uint32_t>(&bytes[8]);
        if (version > kAssetVersion)
            throw FormatError("was made by a newer sweepskin (format version " +
                              std::to_string(version) + "; this build reads versions " +
                              std::to_string(kOldestAssetVersion) + " to " +
                              std::to_string(kAssetVersion) + ")");
        if (version < kOldestAssetVersion)
            throw FormatError("has format version " + std::to_string(version) +
                              ", older than this build reads (" +
                              std::to_string(kOldestAssetVersion) + " to " +
                              std::to_string(kAssetVersion) + "); bake it again");
        const uint32_t flags = load_le<uint32_t>(&bytes[12]);
        if (sweep_only && !(flags & kSceneOmitted))
            throw FormatError("is a whole .sweep asset, not the sweep alone");
        if (!sweep_only && (flags & kSceneOmitted))
            throw FormatError("holds the sweep alone (a glTF extension's payload), not its scene");
        const uint32_t count = load_le<uint32_t>(&bytes[16]);
        const uint64_t file_size = load_le<uint64_t>(&bytes[24]);
        if (file_size != bytes.size)
            throw FormatError("is truncated or padded (header says " + std::to_string(file_size) +
                              " bytes, file has " + std::to_string(bytes.size) + ")");
        if (count > (bytes.size - kHeaderSize) / kEntrySize)
            throw FormatError("has a section table past the end");
        for (size_t k = first; k < kSectionCount; ++k) {
            const Section& section = kSections[k];
            const uint8_t* entry = nullptr;
            for (uint32_t i = 0; i < count && !entry; ++i)
                if (std::memcmp(&bytes[kHeaderSize + i * kEntrySize], section.tag, 4) == 0)
                    entry = &bytes[kHeaderSize + i * kEntrySize];
            const std::string tag(section.tag, 4);
            if (!entry) throw FormatError("has no " + tag + " section");
            const uint32_t crc = load_le<uint32_t>(entry + 4);
            const uint64_t offset = load_le<uint64_t>(entry + 8),
                           size = load_le<uint64_t>(entry + 16),
                           inflated_size = load_le<uint64_t>(entry + 24);
            if (offset % kAlign || offset > bytes.size || size > bytes.size - offset)
                throw FormatError("has a " + tag + " section outside the file");
#if !defined(FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION)  // fuzzing: mutations reach the parsers
            if (crc_of(bytes.data + offset, size) != crc)
                throw FormatError("has a corrupt " + tag + " section (CRC mismatch)");
#else
            (void)crc;
#endif
            if (inflated_size != 0 && version < 5)
                throw FormatError("has a deflated " + tag + " section, which version " +
                                  std::to_string(version) + " did not write");
            const std::vector<uint8_t> raw =
                inflated_size == 0 ? std::vector<uint8_t>()
                                   : inflated_bytes(bytes.data + offset, size, inflated_size, tag);
            Reader reader(raw.empty() ? bytes.data + offset : raw.data(),
                          raw.empty() ? size : raw.size(), tag.c_str(), version);
            section.read(reader, out);
            reader.finish();
        }
        if (!sweep_only) out.scene.source = name;
        *asset = std::move(out);
        return true;
    } catch (const FormatError& e) {
        *error = name + ": " + e.what() + ".";
    } catch (const std::bad_alloc&) {
        *error = name + ": is too large to load.";
    }
    if (sweep_only) asset->scene = std::move(out.scene);
    return false;
}

}  // namespace

size_t vertex_count(const Scene& scene) {
    size_t n = 0;
    for (const MeshInstance& inst : scene.instances)
        for (const Primitive& p : scene.meshes[inst.mesh].primitives) n += p.positions.size();
    return n;
}

std::vector<uint8_t> serialize_asset(const SweepAsset& asset) {
    return write_sections(asset, 0, 0);
}

std::vector<uint8_t> serialize_sweep(const SweepAsset& asset) {
    return write_sections(asset, kFirstSweepSection, kSceneOmitted);
}

bool deserialize_asset(Span<const uint8_t> bytes, const std::string& name, SweepAsset* asset,
                       std::string* error) {
    return read_sections(bytes, name, 0, asset, error);
}

bool deserialize_sweep(Span<const uint8_t> bytes, const std::string& name, SweepAsset* asset,
                       std::string* error) {
    return read_sections(bytes, name, kFirstSweepSection, asset, error);
}

bool load_asset(const std::string& path, SweepAsset* asset, std::string* error) {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
        *error = path + ": cannot read the file.";
        return false;
    }
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)),
                                     std::istreambuf_iterator<char>());
    return deserialize_asset(bytes, path, asset, error);
}

std::vector<std::pair<std::string, size_t>> asset_section_sizes(const std::vector<uint8_t>& bytes) {
    std::vector<std::pair<std::string, size_t>> sizes;
    if (bytes.size() < kHeaderSize) return sizes;
    const uint32_t count = load_le<uint32_t>(&bytes[16]);
    for (uint32_t i = 0; i < count && kHeaderSize + (i + 1) * kEntrySize <= bytes.size(); ++i) {
        const uint8_t* entry = &bytes[kHeaderSize + i * kEntrySize];
        sizes.push_back({std::string(reinterpret_cast<const char*>(entry), 4),
                         size_t(load_le<uint64_t>(entry + 16))});
    }
    return sizes;
}

}  // namespace sweepskin
