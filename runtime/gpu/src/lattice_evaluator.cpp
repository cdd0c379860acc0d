// OpenSubdiv evaluation of periodic B-spline lattices (docs/design.md §5), following OpenSubdiv's
// glEvalLimit example: Far builds the patch table once, Osd::GLComputeEvaluator::EvalPatches
// evaluates it at fixed patch coordinates from control values in a GL buffer.
//
// epoxy/gl.h comes first: it defines GL/gl.h's include guard, so the <GL/gl.h> that
// osd/opengl.h includes adds nothing epoxy has not declared.
#include <epoxy/gl.h>

#include "sweepskin/gpu/lattice_evaluator.h"

#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/osd/glComputeEvaluator.h>
#include <opensubdiv/osd/glPatchTable.h>

namespace sweepskin::gpu {

namespace Far = OpenSubdiv::Far;
namespace Osd = OpenSubdiv::Osd;

struct LatticeEvaluator::Impl {
    uint32_t columns = 0, cells = 0;
    size_t points = 0, padded_points = 0;
    std::unique_ptr<Osd::GLPatchTable> patch_table;
    std::unique_ptr<Osd::GLComputeEvaluator> evaluator;
    GLuint control = 0, patch_coords = 0, values = 0;

    ~Impl() {
        const GLuint buffers[] = {control, patch_coords, values};
        glDeleteBuffers(3, buffers);  // zero names are ignored
    }
};

namespace {

bool fail(std::string* error, const std::string& sentence) {
    if (error) *error = sentence;
    return false;
}

// One float per control value and per result.
const Osd::BufferDescriptor kScalar(0, 1, 1);

// The quad-ring control mesh of a periodic lattice: rows of `columns` vertices, row r's face i
// joining columns i and i + 1 (mod columns) of rows r and r + 1. Face parameter s runs along u
// and t along v, so face (row + 1) * columns + column is lattice cell (column, row).
std::unique_ptr<Far::TopologyRefiner> quad_ring(uint32_t columns, uint32_t cells) {
    const int m = int(columns), rows = int(cells) + 3;
    std::vector<int> vertices_per_face, indices;
    for (int r = 0; r + 1 < rows; ++r)
        for (int i = 0; i < m; ++i) {
            vertices_per_face.push_back(4);
            indices.insert(indices.end(), {r * m + i, r * m + (i + 1) % m,
                                           (r + 1) * m + (i + 1) % m, (r + 1) * m + i});
        }
    Far::TopologyDescriptor descriptor;
    descriptor.numVertices = rows * m;
    descriptor.numFaces = int(vertices_per_face.size());
    descriptor.numVertsPerFace = vertices_per_face.data();
    descriptor.vertIndicesPerFace = indices.data();
    // No boundary interpolation: the faces touching the first and last rows are left out, and
    // the rest are exactly the lattice's cells.
    OpenSubdiv::Sdc::Options options;
    options.SetVtxBoundaryInterpolation(OpenSubdiv::Sdc::Options::VTX_BOUNDARY_NONE);
    using Factory = Far::TopologyRefinerFactory<Far::TopologyDescriptor>;
    std::unique_ptr<Far::TopologyRefiner> refiner(
        Factory::Create(descriptor, Factory::Options(OpenSubdiv::Sdc::SCHEME_CATMARK, options)));
    // Adaptive, not uniform: a uniformly refined mesh yields bilinear patches.
    if (refiner) refiner->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(0));
    return refiner;
}

}  // namespace

LatticeEvaluator::LatticeEvaluator() = default;
LatticeEvaluator::LatticeEvaluator(LatticeEvaluator&& other) noexcept = default;
LatticeEvaluator& LatticeEvaluator::operator=(LatticeEvaluator&& other) noexcept = default;
LatticeEvaluator::~LatticeEvaluator() = default;

bool LatticeEvaluator::create(uint32_t columns, uint32_t cells, const LatticePoints& points,
                              LatticeEvaluator* out, std::string* error) {
    const std::vector<float>& u = points.u;
    const std::vector<float>& v = points.v;
    if (epoxy_gl_version() < 43)
        return fail(error, "The lattice evaluator needs a current OpenGL 4.3 context.");
    if (columns < 3 || cells < 1)
        return fail(error, "A periodic lattice needs at least 3 columns and 1 cell.");
    if (u.size() != v.size())
        return fail(error, "The lattice evaluator needs as many u as v coordinates.");

    const std::unique_ptr<Far::TopologyRefiner> refiner = quad_ring(columns, cells);
    if (!refiner) return fail(error, "OpenSubdiv rejected the lattice's control mesh.");
    const std::unique_ptr<Far::PatchTable> patches(Far::PatchTableFactory::Create(*refiner));
    // Every patch must be a regular B-spline patch on the control values themselves.
    if (!patches || patches->GetNumPatchesTotal() != int(columns * cells) ||
        patches->GetNumLocalPoints() != 0)
        return fail(error,
                    "OpenSubdiv's patch table of the lattice is not one regular patch per cell.");

    const Far::PatchMap map(*patches);
    Lattice shape;
    shape.columns = columns, shape.cells = cells;
    std::vector<Osd::PatchCoord> coords;
    coords.reserve(u.size());
    for (size_t i = 0; i < u.size(); ++i) {
        const LatticeCoordinate c = locate(shape, u[i], v[i]);
        const Far::PatchTable::PatchHandle* handle =
            map.FindPatch(int((c.row + 1) * columns + c.column), c.s, c.t);
        if (!handle) return fail(error, "A point lies on no patch of the lattice.");
        coords.emplace_back(*handle, c.s, c.t);
    }

    auto impl = std::make_unique<Impl>();
    impl->columns = columns, impl->cells = cells, impl->points = u.size();
    impl->patch_table.reset(Osd::GLPatchTable::Create(patches.get()));
    impl->evaluator.reset(Osd::GLComputeEvaluator::Create(kScalar, kScalar, Osd::BufferDescriptor(),
                                                          Osd::BufferDescriptor()));
    if (!impl->patch_table || !impl->evaluator)
        return fail(error, "OpenSubdiv's GL compute evaluator could not be created.");
    GLuint buffers[3];
    glGenBuffers(3, buffers);
    impl->control = buffers[0], impl->patch_coords = buffers[1], impl->values = buffers[2];
    // A buffer is never empty, so it can always be bound.
    const auto allocate = [](GLuint buffer, size_t bytes, const void* data, GLenum usage) {
        glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
        glBufferData(GL_COPY_WRITE_BUFFER, GLsizeiptr(std::max<size_t>(bytes, 16)), nullptr, usage);
        if (data && bytes > 0) glBufferSubData(GL_COPY_WRITE_BUFFER, 0, GLsizeiptr(bytes), data);
    };
    allocate(impl->control, shape.rows() * columns * sizeof(float), nullptr, GL_STREAM_DRAW);
    // Padded to whole work groups of any size up to 256 with copies of the last point: OpenSubdiv's
    // kernel does not stop at the last point of its last group.
    if (!coords.empty()) coords.resize((coords.size() + 255) / 256 * 256, coords.back());
    allocate(impl->patch_coords, coords.size() * sizeof(Osd::PatchCoord), coords.data(),
             GL_STATIC_DRAW);
    allocate(impl->values, coords.size() * sizeof(float), nullptr, GL_DYNAMIC_COPY);
    impl->padded_points = coords.size();
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    if (glGetError() != GL_NO_ERROR)
        return fail(error, "The lattice evaluator's buffers could not be allocated.");
    out->impl_ = std::move(impl);
    return true;
}

bool LatticeEvaluator::evaluate(const Lattice& lattice, uint32_t buffer, size_t first) {
    if (!evaluate(lattice)) return false;
    // Copied rather than written in place: the padding would overwrite the values that follow
    // the range in `buffer`.
    glBindBuffer(GL_COPY_READ_BUFFER, impl_->values);
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    glCopyBufferSubData(GL_COPY_READ_BUFFER, GL_COPY_WRITE_BUFFER, 0,
                        GLintptr(first * sizeof(float)), GLsizeiptr(impl_->points * sizeof(float)));
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_BUFFER_UPDATE_BARRIER_BIT);
    return true;
}

bool LatticeEvaluator::evaluate(const Lattice& lattice) {
    if (!impl_ || lattice.columns != impl_->columns || lattice.cells != impl_->cells ||
        !lattice.valid())
        return false;
    glBindBuffer(GL_COPY_WRITE_BUFFER, impl_->control);
    glBufferSubData(GL_COPY_WRITE_BUFFER, 0, GLsizeiptr(lattice.control.size() * sizeof(float)),
                    lattice.control.data());
    glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
    if (impl_->points == 0) return true;
    const Osd::GLPatchTable& table = *impl_->patch_table;
    const bool ok = impl_->evaluator->EvalPatches(
        impl_->control, kScalar, impl_->values, kScalar, 0, Osd::BufferDescriptor(), 0,
        Osd::BufferDescriptor(), int(impl_->padded_points), impl_->patch_coords,
        table.GetPatchArrays(), table.GetPatchIndexBuffer(), table.GetPatchParamBuffer());
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT);
    return ok;
}

uint32_t LatticeEvaluator::output_buffer() const {
    return impl_ ? impl_->values : 0;
}

size_t LatticeEvaluator::point_count() const {
    return impl_ ? impl_->points : 0;
}

bool LatticeEvaluator::read_back(std::vector<float>* values) const {
    if (!impl_) return false;
    values->resize(impl_->points);
    if (impl_->points == 0) return true;
    glBindBuffer(GL_COPY_READ_BUFFER, impl_->values);
    glGetBufferSubData(GL_COPY_READ_BUFFER, 0, GLsizeiptr(impl_->points * sizeof(float)),
                       values->data());
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
    return glGetError() == GL_NO_ERROR;
}

}  // namespace sweepskin::gpu
