// OpenSubdiv evaluation of periodic B-spline lattices (docs/design.md §5), following OpenSubdiv's
// "far" tutorials: topology from a descriptor, adaptive refinement, a patch table with its local
// point stencils, then Osd::CpuEvaluator::EvalPatches.
#include "sweepskin/lattice_evaluator.h"

#include <opensubdiv/far/patchMap.h>
#include <opensubdiv/far/patchTableFactory.h>
#include <opensubdiv/far/stencilTableFactory.h>
#include <opensubdiv/far/topologyDescriptor.h>
#include <opensubdiv/osd/cpuEvaluator.h>
#include <opensubdiv/osd/cpuPatchTable.h>

namespace sweepskin {

using namespace OpenSubdiv;

struct LatticeEvaluator::Impl {
    uint32_t columns = 0, cells = 0;
    // Base controls -> refined and local points. The float templates are used directly: the
    // non-template StencilTableFactory downcasts a base object to StencilTable (UBSan: vptr).
    std::unique_ptr<const Far::StencilTableReal<float>> stencils;
    std::unique_ptr<Osd::CpuPatchTable> patches;
    size_t patch_count = 0;
    std::vector<Osd::PatchCoord> coords;
    mutable std::vector<float> points;  // base controls, then what the stencils make of them
};

LatticeEvaluator::LatticeEvaluator() : impl_(std::make_unique<Impl>()) {}
LatticeEvaluator::~LatticeEvaluator() = default;

std::unique_ptr<LatticeEvaluator> LatticeEvaluator::create(uint32_t columns, uint32_t cells,
                                                           const LatticePoints& points,
                                                           std::string* error) {
    if (columns < 3 || cells < 1 || points.u.size() != points.v.size()) {
        *error = "a lattice needs at least 3 columns and 1 cell, and one v per u";
        return nullptr;
    }
    const int m = int(columns), rows = int(cells) + 3;
    // The quad ring: vertex r * M + i, faces between consecutive rows, columns wrapping.
    std::vector<int> face_vertices, per_face(size_t((rows - 1) * m), 4);
    for (int r = 0; r + 1 < rows; ++r)
        for (int i = 0; i < m; ++i)
            face_vertices.insert(face_vertices.end(), {r * m + i, r * m + (i + 1) % m,
                                                       (r + 1) * m + (i + 1) % m, (r + 1) * m + i});
    Far::TopologyDescriptor desc;
    desc.numVertices = rows * m;
    desc.numFaces = (rows - 1) * m;
    desc.numVertsPerFace = per_face.data();
    desc.vertIndicesPerFace = face_vertices.data();
    Sdc::Options sdc;
    sdc.SetVtxBoundaryInterpolation(Sdc::Options::VTX_BOUNDARY_NONE);
    std::unique_ptr<Far::TopologyRefiner> refiner(
        Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Create(
            desc, Far::TopologyRefinerFactory<Far::TopologyDescriptor>::Options(Sdc::SCHEME_CATMARK,
                                                                                sdc)));
    if (!refiner) {
        *error = "OpenSubdiv rejected the lattice's control mesh";
        return nullptr;
    }
    // Uniform refinement would give bilinear patches; adaptive gives the B-spline patches.
    refiner->RefineAdaptive(Far::TopologyRefiner::AdaptiveOptions(2));

    Far::StencilTableFactoryReal<float>::Options stencil_options;
    stencil_options.generateOffsets = true;
    stencil_options.generateIntermediateLevels = true;
    std::unique_ptr<const Far::StencilTableReal<float>> vertex_stencils(
        Far::StencilTableFactoryReal<float>::Create(*refiner, stencil_options));
    Far::PatchTableFactory::Options patch_options;
    patch_options.endCapType = Far::PatchTableFactory::Options::ENDCAP_BSPLINE_BASIS;
    std::unique_ptr<Far::PatchTable> table(Far::PatchTableFactory::Create(*refiner, patch_options));

    auto out = std::unique_ptr<LatticeEvaluator>(new LatticeEvaluator());
    Impl& impl = *out->impl_;
    impl.columns = columns, impl.cells = cells;
    if (const Far::StencilTableReal<float>* local = table->GetLocalPointStencilTable<float>())
        impl.stencils.reset(Far::StencilTableFactoryReal<float>::AppendLocalPointStencilTable(
            *refiner, vertex_stencils.get(), local));
    else
        impl.stencils = std::move(vertex_stencils);
    impl.patch_count = size_t(table->GetNumPatchesTotal());
    if (impl.patch_count != size_t(columns) * cells) {
        *error = "OpenSubdiv made " + std::to_string(impl.patch_count) + " patches for " +
                 std::to_string(columns * cells) + " lattice cells";
        return nullptr;
    }
    impl.points.assign(
        size_t(desc.numVertices) + size_t(impl.stencils ? impl.stencils->GetNumStencils() : 0),
        0.0f);

    // Cell (i, j) of the lattice is face (j + 1) * M + i of the ring; face s runs along u
    // (vertex 0 -> 1), t along v (vertex 0 -> 3).
    const Far::PatchMap map(*table);
    for (size_t k = 0; k < points.u.size(); ++k) {
        Lattice probe;
        probe.columns = columns, probe.cells = cells;
        const LatticeCoordinate c = locate(probe, points.u[k], points.v[k]);
        const int face = int(c.row + 1) * m + int(c.column);
        const Far::PatchTable::PatchHandle* handle = map.FindPatch(face, double(c.s), double(c.t));
        if (!handle) {
            *error = "OpenSubdiv has no patch for lattice cell " + std::to_string(c.column) + "," +
                     std::to_string(c.row);
            return nullptr;
        }
        impl.coords.emplace_back(*handle, c.s, c.t);
    }
    impl.patches.reset(Osd::CpuPatchTable::Create(table.get()));
    return out;
}

bool LatticeEvaluator::evaluate(const Lattice& lattice, Span<float> out) const {
    const Impl& impl = *impl_;
    if (lattice.columns != impl.columns || lattice.cells != impl.cells || !lattice.valid() ||
        out.size != impl.coords.size())
        return false;
    const size_t base = lattice.control.size();
    std::copy(lattice.control.begin(), lattice.control.end(), impl.points.begin());
    const Osd::BufferDescriptor desc(0, 1, 1);
    if (impl.stencils && impl.stencils->GetNumStencils() > 0) {
        const Far::StencilTableReal<float>& st = *impl.stencils;
        // Refined and local points, written after the base controls they are made from.
        if (!Osd::CpuEvaluator::EvalStencils(impl.points.data(), desc, impl.points.data() + base,
                                             desc, st.GetSizes().data(), st.GetOffsets().data(),
                                             st.GetControlIndices().data(), st.GetWeights().data(),
                                             0, st.GetNumStencils()))
            return false;
    }
    return Osd::CpuEvaluator::EvalPatches(
        impl.points.data(), desc, out.data, desc, int(impl.coords.size()), impl.coords.data(),
        impl.patches->GetPatchArrayBuffer(), impl.patches->GetPatchIndexBuffer(),
        impl.patches->GetPatchParamBuffer());
}

size_t LatticeEvaluator::patch_count() const {
    return impl_->patch_count;
}

Lattice scale_detail(const std::vector<Lattice>& levels, Span<const float> weights) {
    Lattice sum;
    for (size_t l = 0; l < levels.size(); ++l) {
        const float w = l < weights.size ? weights[l] : 1.0f;
        if (l > 0)
            sum = refine(sum);
        else
            sum = Lattice{levels[0].columns, levels[0].cells,
                          std::vector<float>(levels[0].control.size(), 0.0f)};
        for (size_t i = 0; i < sum.control.size() && i < levels[l].control.size(); ++i)
            sum.control[i] += w * levels[l].control[i];
    }
    return sum;
}

}  // namespace sweepskin
