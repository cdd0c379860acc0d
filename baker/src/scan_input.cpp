// Scan readers (paper §3: "a point cloud or a polygonal model"): OBJ through tinyobjloader, PLY
// and OFF here, glTF through the runtime's loader with every mesh at its own skin's bind pose (as
// modelled) and the skin ignored.
#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include <tiny_obj_loader.h>

#include "bind_mesh.h"
#include "sweepskin/baker/scan.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::baker {
namespace {

struct Failure {
    std::string what;
    bool whole = false;  // `what` is already a sentence naming the file
};

// Appends polygon `corners` as a triangle fan; throws for an index outside the vertices.
void add_polygon(const std::vector<int64_t>& corners, size_t vertices, ScanGeometry& scan) {
    for (int64_t c : corners)
        if (c < 0 || uint64_t(c) >= vertices)
            throw Failure{"a face refers to vertex " + std::to_string(c) + " of " +
                          std::to_string(vertices)};
    for (size_t k = 2; k < corners.size(); ++k)
        scan.faces.push_back(
            {uint32_t(corners[0]), uint32_t(corners[k - 1]), uint32_t(corners[k])});
}

void load_obj(const std::string& path, ScanGeometry& scan) {
    tinyobj::ObjReaderConfig config;
    config.triangulate = false;
    config.vertex_color = false;
    config.mtl_search_path = "";
    tinyobj::ObjReader reader;
    if (!reader.ParseFromFile(path, config)) {
        std::string e = reader.Error();
        while (!e.empty() && (e.back() == '\n' || e.back() == ' ')) e.pop_back();
        throw Failure{"is not a readable OBJ file (" + (e.empty() ? "parse error" : e) + ")"};
    }
    const tinyobj::attrib_t& a = reader.GetAttrib();
    for (size_t i = 0; i + 2 < a.vertices.size(); i += 3)
        scan.positions.push_back({a.vertices[i], a.vertices[i + 1], a.vertices[i + 2]});
    for (const tinyobj::shape_t& shape : reader.GetShapes()) {
        size_t at = 0;
        for (unsigned char n : shape.mesh.num_face_vertices) {
            std::vector<int64_t> corners;
            for (size_t k = 0; k < n; ++k)
                corners.push_back(shape.mesh.indices[at + k].vertex_index);
            at += n;
            add_polygon(corners, scan.positions.size(), scan);
        }
    }
}

// PLY (Turk): a header of elements and their properties, then ASCII or binary data.
class PlyReader {
  public:
    explicit PlyReader(std::istream& in) : in_(in) {}

    void read(ScanGeometry& scan) {
        read_header();
        check_counts();
        for (const Element& e : elements_) {
            for (uint64_t i = 0; i < e.count; ++i) {
                std::vector<double> values(e.properties.size());
                std::vector<int64_t> list;
                for (size_t p = 0; p < e.properties.size(); ++p) {
                    const Property& prop = e.properties[p];
                    if (prop.is_list) {
                        const double corners = value(prop.count_type);
                        if (!(corners >= 0.0 && corners <= 1024.0))
                            throw Failure{"has a PLY face whose corner count is not 0 to 1024"};
                        for (uint64_t k = 0; k < uint64_t(corners); ++k) {
                            const double index = value(prop.type);
                            if (!(index >= 0.0 && index < 4294967296.0))
                                throw Failure{"has a PLY face with a corner index out of range"};
                            list.push_back(int64_t(index));
                        }
                    } else {
                        values[p] = value(prop.type);
                    }
                }
                if (e.name == "vertex") {
                    scan.positions.push_back(
                        glm::vec3(values[e.x], values[e.x + 1], values[e.x + 2]));
                    if (e.nx >= 0)
                        scan.normals.push_back(
                            glm::vec3(values[e.nx], values[e.nx + 1], values[e.nx + 2]));
                } else if (e.name == "face" && e.indices >= 0) {
                    add_polygon(list, scan.positions.size(), scan);
                }
            }
        }
    }

  private:
    struct Property {
        std::string name, type, count_type;
        bool is_list = false;
    };
    struct Element {
        std::string name;
        uint64_t count = 0;
        std::vector<Property> properties;
        int x = -1, nx = -1, indices = -1;  // first of x,y,z / nx,ny,nz; the face list
    };

    void read_header() {
        std::string line;
        if (!std::getline(in_, line) || line.substr(0, 3) != "ply")
            throw Failure{"is not a PLY file"};
        while (std::getline(in_, line)) {
            if (!line.empty() && line.back() == '\r') line.pop_back();
            std::istringstream words(line);
            std::string key;
            words >> key;
            if (key == "format") {
                std::string f;
                words >> f;
                if (f == "ascii")
                    format_ = Format::ascii;
                else if (f == "binary_little_endian")
                    format_ = Format::little;
                else if (f == "binary_big_endian")
                    format_ = Format::big;
                else
                    throw Failure{"has an unknown PLY format '" + f + "'"};
            } else if (key == "element") {
                Element e;
                if (!(words >> e.name >> e.count))
                    throw Failure{"has a malformed PLY element line"};
                elements_.push_back(e);
            } else if (key == "property") {
                if (elements_.empty()) throw Failure{"has a PLY property outside any element"};
                Property p;
                words >> p.type;
                if (p.type == "list") {
                    p.is_list = true;
                    words >> p.count_type >> p.type;
                    type_size(p.count_type);
                }
                type_size(p.type);
                if (!(words >> p.name)) throw Failure{"has a malformed PLY property line"};
                elements_.back().properties.push_back(p);
            } else if (key == "end_header") {
                for (Element& e : elements_) index_properties(e);
                return;
            }
        }
        throw Failure{"ends inside its PLY header"};
    }

    // Every element takes at least one byte per property in binary (the widths of its types) and
    // two in ASCII (a digit and a space), so a count the rest of the file cannot hold is damage,
    // refused before reading (or allocating) element by element; so is a counted element
    // without properties, which no bytes could end.
    void check_counts() {
        const std::streampos start = in_.tellg();
        in_.seekg(0, std::ios::end);
        const double left = double(in_.tellg() - start);
        in_.seekg(start);
        double needed = 0.0;
        for (const Element& e : elements_) {
            if (e.count > 0 && e.properties.empty())
                throw Failure{"has a PLY element '" + e.name + "' without properties"};
            double bytes = 0.0;
            for (const Property& p : e.properties)
                bytes += format_ == Format::ascii
                             ? 2.0
                             : double(type_size(p.is_list ? p.count_type : p.type));
            needed += double(e.count) * bytes;
        }
        if (needed > left)
            throw Failure{"is truncated (its PLY header counts more than its data holds)"};
    }

    static void index_properties(Element& e) {
        auto find = [&](const char* name) {
            for (size_t i = 0; i < e.properties.size(); ++i)
                if (e.properties[i].name == name && !e.properties[i].is_list) return int(i);
            return -1;
        };
        if (e.name == "vertex") {
            e.x = find("x");
            if (e.x < 0 || find("y") != e.x + 1 || find("z") != e.x + 2)
                throw Failure{"has PLY vertices without consecutive x, y, z"};
            e.nx = find("nx");
            if (e.nx >= 0 && (find("ny") != e.nx + 1 || find("nz") != e.nx + 2)) e.nx = -1;
        }
        for (size_t i = 0; i < e.properties.size(); ++i)
            if (e.properties[i].is_list && (e.properties[i].name == "vertex_indices" ||
                                            e.properties[i].name == "vertex_index"))
                e.indices = int(i);
    }

    static size_t type_size(const std::string& t) {
        if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
        if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
        if (t == "int" || t == "uint" || t == "float" || t == "int32" || t == "uint32" ||
            t == "float32")
            return 4;
        if (t == "double" || t == "float64") return 8;
        throw Failure{"has an unknown PLY type '" + t + "'"};
    }

    double value(const std::string& type) {
        if (format_ == Format::ascii) {
            double v;
            if (!(in_ >> v)) throw Failure{"is truncated or has a malformed PLY value"};
            return v;
        }
        unsigned char b[8];
        const size_t n = type_size(type);
        if (!in_.read(reinterpret_cast<char*>(b), std::streamsize(n)))
            throw Failure{"is truncated (its PLY data ends early)"};
        if (format_ == Format::big)
            for (size_t i = 0; i < n / 2; ++i) std::swap(b[i], b[n - 1 - i]);
        auto as = [&](auto x) {
            std::memcpy(&x, b, sizeof x);
            return double(x);
        };
        if (type == "char" || type == "int8") return as(int8_t());
        if (type == "uchar" || type == "uint8") return as(uint8_t());
        if (type == "short" || type == "int16") return as(int16_t());
        if (type == "ushort" || type == "uint16") return as(uint16_t());
        if (type == "int" || type == "int32") return as(int32_t());
        if (type == "uint" || type == "uint32") return as(uint32_t());
        if (n == 4) return as(float());
        return as(double());
    }

    enum class Format { ascii, little, big };
    std::istream& in_;
    Format format_ = Format::ascii;
    std::vector<Element> elements_;
};

// OFF: "OFF", then "vertices faces edges", the vertices, then "n i0 .. in-1" per face.
void load_off(std::istream& in, ScanGeometry& scan) {
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::string clean;
    for (std::istringstream lines(text); std::getline(lines, text);)
        clean += text.substr(0, text.find('#')) + "\n";
    std::istringstream words(clean);
    std::string magic;
    words >> magic;
    if (magic.size() < 3 || magic.substr(magic.size() - 3) != "OFF")
        throw Failure{"is not an OFF file"};
    uint64_t nv = 0, nf = 0, ne = 0;
    if (!(words >> nv >> nf >> ne)) throw Failure{"has a malformed OFF header"};
    for (uint64_t i = 0; i < nv; ++i) {
        glm::vec3 p;
        if (!(words >> p.x >> p.y >> p.z)) throw Failure{"is truncated inside its OFF vertices"};
        scan.positions.push_back(p);
        std::string rest;  // colors after the coordinates
        std::getline(words, rest);
    }
    for (uint64_t i = 0; i < nf; ++i) {
        uint64_t n = 0;
        if (!(words >> n) || n > 1024) throw Failure{"is truncated inside its OFF faces"};
        std::vector<int64_t> corners(n);
        for (int64_t& c : corners)
            if (!(words >> c)) throw Failure{"is truncated inside its OFF faces"};
        add_polygon(corners, scan.positions.size(), scan);
        std::string rest;
        std::getline(words, rest);
    }
}

void load_gltf(const std::string& path, ScanGeometry& scan) {
    Scene scene;
    std::string error;
    if (!gltf::load(path, &scene, &error)) throw Failure{error, true};
    const BindMesh mesh = make_bind_mesh(scene, BindSkeleton::each_skin);
    scan.positions = mesh.positions;
    scan.normals = mesh.normals;
    scan.faces = mesh.triangles;
}

}  // namespace

bool load_scan(const std::string& path, ScanGeometry* scan, std::string* error) {
    *scan = ScanGeometry();
    scan->source = path;
    try {
        std::ifstream in(path, std::ios::binary);
        if (!in) throw Failure{"cannot be opened"};
        char magic[4] = {};
        in.read(magic, 4);
        in.clear();
        in.seekg(0);
        const std::string ext = path.size() >= 4 ? path.substr(path.size() - 4) : "";
        if (std::memcmp(magic, "glTF", 4) == 0 || ext == "gltf" || ext == ".glb")
            load_gltf(path, *scan);
        else if (std::memcmp(magic, "ply", 3) == 0)
            PlyReader(in).read(*scan);
        else if (std::strstr(std::string(magic, 4).c_str(), "OFF"))
            load_off(in, *scan);
        else if (ext == ".obj" || ext == ".OBJ")
            load_obj(path, *scan);
        else
            throw Failure{"is not an OBJ, PLY, OFF or glTF file"};
        if (scan->positions.empty()) throw Failure{"holds no vertices"};
        for (const glm::vec3& p : scan->positions)
            if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
                throw Failure{"has a vertex with a non-finite coordinate"};
        if (scan->normals.size() != scan->positions.size()) scan->normals.clear();
    } catch (const Failure& f) {
        *error = f.whole ? f.what : path + ": " + f.what + ".";
        *scan = ScanGeometry();
        return false;
    }
    return true;
}

}  // namespace sweepskin::baker
