// The GL compute deformer: buffers in layout.h, kernels in shaders/.
#include "sweepskin/gpu/deformer.h"

#include <algorithm>
#include <cstring>
#include <utility>

#include <epoxy/gl.h>

#include "layout.h"
#include "program.h"
#include "sweepskin/internal/sweep_rig.h"

namespace sweepskin::gpu {
namespace {

constexpr GLuint kGroupSize = 64;         // local_size_x of both kernels
constexpr GLuint kMaxGroupsX = 65535;     // GL's minimum for GL_MAX_COMPUTE_WORK_GROUP_COUNT
constexpr GLsizeiptr kMinimumBytes = 16;  // no zero-sized buffers: they cannot be bound
constexpr GLint kOutFirstLocation = 3, kOutStrideLocation = 4;  // both kernels' uniforms
constexpr GLuint kOutBinding = 6, kSweepOutBinding = 2;
constexpr GLuint kStorageBindings = 10;  // the most a kernel (or OpenSubdiv's evaluator) binds
static_assert(sizeof(layout::OutVertex) == kOutputStride &&
                  sizeof(layout::TangentOutVertex) == kTangentOutputStride &&
                  offsetof(layout::TangentOutVertex, normal) == kNormalOffset &&
                  offsetof(layout::TangentOutVertex, tangent) == kTangentOffset,
              "the output records are the header's layout");
// The kernels' variant that writes tangents too.
constexpr const char* kTangents = "#define TANGENTS 1\n";

bool fail(std::string* error, const std::string& sentence) {
    if (error) *error = sentence;
    return false;
}

template <typename T>
void upload(GLuint buffer, const std::vector<T>& data, GLenum usage) {
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    const GLsizeiptr bytes = GLsizeiptr(data.size() * sizeof(T));
    glBufferData(GL_COPY_WRITE_BUFFER, std::max(bytes, kMinimumBytes), nullptr, usage);
    if (bytes > 0) glBufferSubData(GL_COPY_WRITE_BUFFER, 0, bytes, data.data());
}

void allocate(GLuint buffer, size_t bytes, GLenum usage) {
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    glBufferData(GL_COPY_WRITE_BUFFER, std::max(GLsizeiptr(bytes), kMinimumBytes), nullptr, usage);
}

// One invocation per item; grids wider than GL's guaranteed 65535 groups wrap into y, which
// the kernels fold back into one index.
void dispatch(size_t items) {
    const size_t groups = (items + kGroupSize - 1) / kGroupSize;
    if (groups == 0) return;
    const size_t x = std::min<size_t>(groups, kMaxGroupsX);
    glDispatchCompute(GLuint(x), GLuint((groups + x - 1) / x), 1);
}

// Makes the output visible to what follows (the next kernel, drawing, reading back).
void finish_dispatch() {
    glMemoryBarrier(GL_SHADER_STORAGE_BARRIER_BIT | GL_VERTEX_ATTRIB_ARRAY_BARRIER_BIT |
                    GL_BUFFER_UPDATE_BARRIER_BIT);
}

// The GL state the deformer's calls change (deformer.h), saved while one runs and put back when
// it returns, so that the engine's own bindings survive it. None of our programs is left current
// either: a program deleted while current lives on, and on Mesa 22 OpenSubdiv's next evaluation
// then failed (GL_INVALID_VALUE in glUseProgram).
class RestoredState {
  public:
    RestoredState() {
        for (GLuint i = 0; i < kStorageBindings; ++i) {
            glGetIntegeri_v(GL_SHADER_STORAGE_BUFFER_BINDING, i, &storage_[i].buffer);
            glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_START, i, &storage_[i].start);
            glGetInteger64i_v(GL_SHADER_STORAGE_BUFFER_SIZE, i, &storage_[i].size);
        }
        glGetIntegerv(GL_SHADER_STORAGE_BUFFER_BINDING, &storage_buffer_);
        glGetIntegerv(GL_COPY_READ_BUFFER_BINDING, &copy_read_);
        glGetIntegerv(GL_COPY_WRITE_BUFFER_BINDING, &copy_write_);
        glGetIntegerv(GL_CURRENT_PROGRAM, &program_);
    }
    ~RestoredState() {
        for (GLuint i = 0; i < kStorageBindings; ++i) {
            const Binding& b = storage_[i];
            if (b.buffer && b.size > 0)  // a range; size 0 is a glBindBufferBase of the whole
                glBindBufferRange(GL_SHADER_STORAGE_BUFFER, i, GLuint(b.buffer), GLintptr(b.start),
                                  GLsizeiptr(b.size));
            else
                glBindBufferBase(GL_SHADER_STORAGE_BUFFER, i, GLuint(b.buffer));
        }
        glBindBuffer(GL_SHADER_STORAGE_BUFFER, GLuint(storage_buffer_));  // after: Base sets it
        glBindBuffer(GL_COPY_READ_BUFFER, GLuint(copy_read_));
        glBindBuffer(GL_COPY_WRITE_BUFFER, GLuint(copy_write_));
        glUseProgram(GLuint(program_));
    }
    RestoredState(const RestoredState&) = delete;
    RestoredState& operator=(const RestoredState&) = delete;

  private:
    struct Binding {
        GLint buffer = 0;
        GLint64 start = 0, size = 0;
    };
    Binding storage_[kStorageBindings];
    GLint storage_buffer_ = 0, copy_read_ = 0, copy_write_ = 0, program_ = 0;
};

void copy3(float out[3], const glm::vec3& v) {
    out[0] = v.x, out[1] = v.y, out[2] = v.z;
}

std::string where(size_t instance, size_t primitive) {
    return "primitive " + std::to_string(primitive) + " of instance " + std::to_string(instance);
}

}  // namespace

ComputeDeformer::ComputeDeformer(ComputeDeformer&& other) noexcept {
    *this = std::move(other);
}

ComputeDeformer& ComputeDeformer::operator=(ComputeDeformer&& other) noexcept {
    if (this != &other) {
        release();
        std::copy(std::begin(other.buffers_), std::end(other.buffers_), std::begin(buffers_));
        std::fill(std::begin(other.buffers_), std::end(other.buffers_), 0u);
        output_ = std::exchange(other.output_, {});
        skin_program_ = std::exchange(other.skin_program_, 0u);
        dual_quaternion_program_ = std::exchange(other.dual_quaternion_program_, 0u);
        sweep_program_ = std::exchange(other.sweep_program_, 0u);
        tangents_ = other.tangents_;
        vertex_count_ = other.vertex_count_, sweep_vertex_count_ = other.sweep_vertex_count_;
        skin_matrix_count_ = other.skin_matrix_count_, model_count_ = other.model_count_;
        weight_count_ = other.weight_count_, limb_count_ = other.limb_count_;
        section_count_ = other.section_count_;
        twisted_bone_count_ = other.twisted_bone_count_;
        skin_joint_counts_ = std::move(other.skin_joint_counts_);
        first_primitive_ = std::move(other.first_primitive_);
        primitive_first_ = std::move(other.primitive_first_);
        detail_layers_ = std::move(other.detail_layers_);
    }
    return *this;
}

ComputeDeformer::~ComputeDeformer() {
    release();
}

void ComputeDeformer::release() {
    detail_layers_.clear();  // their GL objects first, while the context is current
    if (buffers_[kRest]) glDeleteBuffers(kBufferCount, buffers_);
    for (GLuint program : {skin_program_, dual_quaternion_program_, sweep_program_})
        if (program) glDeleteProgram(program);
    std::fill(std::begin(buffers_), std::end(buffers_), 0u);
    output_ = {};
    skin_program_ = dual_quaternion_program_ = sweep_program_ = 0;
}

bool ComputeDeformer::create(const Scene& scene, ComputeDeformer* out, std::string* error,
                             const DeformerOptions& options) {
    const RestoredState restored;
    ComputeDeformer d;
    d.tangents_ = options.tangents;
    if (!d.create_skinning(scene, error)) return false;
    *out = std::move(d);
    return true;
}

bool ComputeDeformer::create(const SweepAsset& asset, const SweepRig& rig, ComputeDeformer* out,
                             std::string* error, const DeformerOptions& options) {
    const RestoredState restored;
    ComputeDeformer d;
    d.tangents_ = options.tangents;
    if (!d.create_skinning(asset.scene, error) || !d.create_sweep(asset, rig, error)) return false;
    *out = std::move(d);
    return true;
}

bool ComputeDeformer::create_skinning(const Scene& scene, std::string* error) {
    if (epoxy_gl_version() < 43)
        return fail(error, "The GPU deformer needs a current OpenGL 4.3 context.");
    const std::string defines = tangents_ ? kTangents : "";
    skin_program_ = compile_compute("skin.comp", shaders::kSkinKernel, defines, error);
    if (!skin_program_) return false;
    // Compiled here rather than on first use: update() must not allocate.
    dual_quaternion_program_ = compile_compute("skin.comp", shaders::kSkinKernel,
                                               defines + "#define DUAL_QUATERNIONS 1\n", error);
    if (!dual_quaternion_program_) return false;

    // Joint matrices of all skins, concatenated as in ScenePose::skin_matrices, then the model
    // matrix of every node for the rigid instances.
    std::vector<uint32_t> skin_offsets;
    for (const Skin& skin : scene.skins) {
        skin_offsets.push_back(uint32_t(skin_matrix_count_));
        skin_joint_counts_.push_back(uint32_t(skin.joints.size()));
        skin_matrix_count_ += skin.joints.size();
    }
    model_count_ = scene.skeleton.size();
    weight_count_ = scene.rest_weights.size();

    std::vector<layout::RestVertex> rest;
    std::vector<layout::PrimitiveInfo> primitives;
    std::vector<layout::Influence> influences;
    std::vector<layout::Delta> deltas;
    std::vector<glm::vec4> rest_tangents;
    std::vector<layout::TangentDelta> tangent_deltas;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        first_primitive_.push_back(uint32_t(primitives.size()));
        for (size_t p = 0; p < scene.meshes[inst.mesh].primitives.size(); ++p) {
            const Primitive& prim = scene.meshes[inst.mesh].primitives[p];
            const size_t n = prim.positions.size();
            if (prim.normals.size() != n)
                return fail(error, "The " + where(i, p) + " has no normal per position.");
            if (!prim.targets.empty() &&
                (prim.targets.size() != inst.weights_count ||
                 inst.weights_offset + inst.weights_count > scene.rest_weights.size()))
                return fail(error, "The " + where(i, p) + " has " +
                                       std::to_string(prim.targets.size()) +
                                       " morph targets but its instance " +
                                       std::to_string(inst.weights_count) + " weights.");
            layout::PrimitiveInfo info = {};
            info.first_vertex = uint32_t(rest.size());
            info.vertex_count = uint32_t(n);
            info.first_delta = uint32_t(deltas.size());
            info.targets = uint32_t(prim.targets.size());
            info.first_weight = inst.weights_offset;
            info.first_tangent_delta = layout::kNoTangentDeltas;
            if (inst.skin >= 0) {
                // deform_primitive skins by the primitive's influences (0: all follow joint 0).
                const size_t joints = scene.skins[inst.skin].joints.size();
                const size_t count = n * prim.influences;
                if (prim.joints.size() < count || prim.weights.size() < count ||
                    std::any_of(prim.joints.begin(), prim.joints.begin() + count,
                                [joints](uint16_t j) { return j >= joints; }))
                    return fail(error, "The " + where(i, p) + " has a joint outside its skin.");
                info.influences = prim.influences;
                info.first_influence = uint32_t(influences.size());
                info.matrix = skin_offsets[inst.skin];
                for (size_t k = 0; k < count; ++k)
                    influences.push_back({prim.joints[k], prim.weights[k]});
            } else {
                info.matrix = uint32_t(skin_matrix_count_ + inst.node);
            }
            primitives.push_back(info);
            primitive_first_.push_back(info.first_vertex);
            for (size_t v = 0; v < n; ++v) {
                layout::RestVertex r = {};
                copy3(r.position, prim.positions[v]);
                copy3(r.normal, prim.normals[v]);
                r.primitive = uint32_t(primitives.size() - 1);
                rest.push_back(r);
            }
            // Dense deltas, zero where a target lacks positions or normals: adding zero is what
            // morph_into does by skipping them.
            for (const MorphTarget& target : prim.targets)
                for (size_t v = 0; v < n; ++v) {
                    layout::Delta delta = {};
                    if (target.positions.size() == n) copy3(delta.position, target.positions[v]);
                    if (target.normals.size() == n) copy3(delta.normal, target.normals[v]);
                    deltas.push_back(delta);
                }
            if (!tangents_) continue;
            // A primitive without tangents gets zero ones, which no formula turns into others;
            // its targets' tangent deltas are ignored, as on the CPU.
            const bool has_tangents = !prim.tangents.empty();
            if (has_tangents && prim.tangents.size() != n)
                return fail(error, "The " + where(i, p) + " has no tangent per position.");
            rest_tangents.insert(rest_tangents.end(), prim.tangents.begin(), prim.tangents.end());
            rest_tangents.resize(rest.size(), glm::vec4(0.0f));
            if (!has_tangents ||
                std::none_of(prim.targets.begin(), prim.targets.end(),
                             [](const MorphTarget& t) { return !t.tangents.empty(); }))
                continue;
            primitives.back().first_tangent_delta = uint32_t(tangent_deltas.size());
            for (const MorphTarget& target : prim.targets)
                for (size_t v = 0; v < n; ++v) {
                    layout::TangentDelta delta = {};
                    if (target.tangents.size() == n) copy3(delta.tangent, target.tangents[v]);
                    tangent_deltas.push_back(delta);
                }
        }
    }
    vertex_count_ = rest.size();

    glGenBuffers(kBufferCount, buffers_);
    upload(buffers_[kRest], rest, GL_STATIC_DRAW);
    upload(buffers_[kPrimitives], primitives, GL_STATIC_DRAW);
    upload(buffers_[kInfluences], influences, GL_STATIC_DRAW);
    upload(buffers_[kDeltas], deltas, GL_STATIC_DRAW);
    upload(buffers_[kRestTangents], rest_tangents, GL_STATIC_DRAW);
    upload(buffers_[kTangentDeltas], tangent_deltas, GL_STATIC_DRAW);
    allocate(buffers_[kMatrices], (skin_matrix_count_ + model_count_) * sizeof(glm::mat4),
             GL_STREAM_DRAW);
    allocate(buffers_[kWeights], weight_count_ * sizeof(float), GL_STREAM_DRAW);
    allocate(buffers_[kDualQuaternions], skin_matrix_count_ * sizeof(DualQuaternion),
             GL_STREAM_DRAW);
    allocate(buffers_[kOut], vertex_count_ * output_stride(), GL_DYNAMIC_COPY);
    output_ = own_output();
    if (glGetError() != GL_NO_ERROR)
        return fail(error, "The GPU deformer's buffers could not be allocated.");
    return true;
}

bool ComputeDeformer::create_sweep(const SweepAsset& asset, const SweepRig& rig,
                                   std::string* error) {
    // The #line directives keep the driver's messages on each file's own lines (source 1:
    // sweep_math.h).
    const std::string sweep_math =
        std::string("#define SWEEPSKIN_GLSL 1\n#line 1 1\n") + shaders::kSweepMath + "#line 2 0\n";
    sweep_program_ = compile_compute("sweep.comp", shaders::kSweepKernel,
                                     (tangents_ ? kTangents : "") + sweep_math, error);
    if (!sweep_program_) return false;
    limb_count_ = asset.limbs.size();
    section_count_ = section_tables(asset.scene) * limb_count_ * kSectionsPerLimb;
    allocate(buffers_[kSections], section_count_ * sizeof(SectionTransform), GL_STREAM_DRAW);
    if (rig.primitives.size() != primitive_first_.size())
        return fail(error, "The sweep rig was not made for this asset (its sizes differ).");
    // The influences in create_skinning's order, those SweepRig::Binding::joints remaps naming
    // the twisted lower bones after the node matrices (relative to the skin's first matrix).
    const Scene& scene = asset.scene;
    const size_t twisted_first = skin_matrix_count_ + model_count_;
    twisted_bone_count_ = scene.skins.size() * limb_count_;
    std::vector<size_t> skin_first;
    for (size_t s = 0, first = 0; s < scene.skins.size(); first += scene.skins[s++].joints.size())
        skin_first.push_back(first);
    std::vector<layout::Influence> influences;
    for (size_t i = 0; i < scene.instances.size(); ++i) {
        const MeshInstance& inst = scene.instances[i];
        if (inst.skin < 0) continue;
        const size_t joints = scene.skins[inst.skin].joints.size();
        for (size_t p = 0; p < scene.meshes[inst.mesh].primitives.size(); ++p) {
            const Primitive& prim = scene.meshes[inst.mesh].primitives[p];
            const std::vector<uint16_t>& remapped = rig.primitives[first_primitive_[i] + p].joints;
            const std::vector<uint16_t>& own = remapped.empty() ? prim.joints : remapped;
            const size_t count = prim.positions.size() * prim.influences;
            if (own.size() < count ||
                std::any_of(own.begin(), own.begin() + count,
                            [&](uint16_t j) { return j >= joints + limb_count_; }))
                return fail(error, "The sweep rig was not made for this asset (a joint of " +
                                       where(i, p) + " is out of range).");
            for (size_t k = 0; k < count; ++k) {
                const size_t bone = own[k] < joints ? 0 : own[k] - joints;  // limb, if twisted
                const size_t twisted = twisted_first + size_t(inst.skin) * limb_count_ + bone;
                influences.push_back(
                    {uint32_t(own[k] < joints ? own[k] : twisted - skin_first[inst.skin]),
                     prim.weights[k]});
            }
        }
    }
    upload(buffers_[kSweepInfluences], influences, GL_STATIC_DRAW);
    allocate(buffers_[kMatrices], (twisted_first + twisted_bone_count_) * sizeof(glm::mat4),
             GL_STREAM_DRAW);
    if (rig.sections.size() != limb_count_ * kSectionsPerLimb || rig.slots.size() != limb_count_ ||
        rig.detail.size() != limb_count_ || rig.detail_layers.size() != limb_count_ ||
        rig.detail_weights.size() != limb_count_)
        return fail(error, "The sweep rig was not made for this asset (its sizes differ).");

    // Each limb vertex's lattice value has its place in kDisplacements, layer by layer in the
    // order of the layer's members (what its evaluator writes).
    std::vector<std::vector<uint32_t>> displacement(limb_count_);
    size_t displacement_count = 0;
    detail_layers_.resize(limb_count_);
    for (size_t l = 0; l < limb_count_; ++l) {
        const Limb& limb = asset.limbs[l];
        if (rig.slots[l].size() != limb.vertices.size() ||
            rig.detail[l].size() != limb.vertices.size() ||
            rig.detail_layers[l].size() != limb.layers.size())
            return fail(error, "The sweep rig was not made for this asset (its limbs differ).");
        displacement[l].resize(limb.vertices.size());
        for (size_t k = 0; k < limb.layers.size(); ++k) {
            const std::vector<uint32_t>& members = rig.detail_layers[l][k].members;
            DetailLayer layer;
            layer.first = displacement_count;
            LatticePoints points;
            for (uint32_t i : members) {
                displacement[l][i] = uint32_t(displacement_count++);
                points.u.push_back(limb.vertices[i].u), points.v.push_back(limb.vertices[i].v);
            }
            if (!members.empty() && !LatticeEvaluator::create(limb.layers[k].lattice.columns,
                                                              limb.layers[k].lattice.cells, points,
                                                              &layer.evaluator, error))
                return false;
            detail_layers_[l].push_back(std::move(layer));
        }
    }
    allocate(buffers_[kDisplacements], displacement_count * sizeof(float), GL_DYNAMIC_COPY);
    allocate(buffers_[kResidualWeights], limb_count_ * sizeof(float), GL_DYNAMIC_DRAW);

    // The limb vertex each bound vertex of a primitive is (SweepRig::slots reversed).
    struct Owner {
        uint32_t limb, vertex;
    };
    constexpr Owner kNoOwner = {~0u, ~0u};
    std::vector<std::vector<Owner>> swept_owner(rig.primitives.size()),
        seam_owner(rig.primitives.size());
    for (size_t k = 0; k < rig.primitives.size(); ++k) {
        swept_owner[k].assign(rig.primitives[k].swept_count, kNoOwner);
        seam_owner[k].assign(rig.primitives[k].seam_count, kNoOwner);
    }
    bool in_range = true;
    for (uint32_t l = 0; l < limb_count_; ++l)
        for (uint32_t i = 0; i < rig.slots[l].size(); ++i) {
            const SweepRig::Slot slot = rig.slots[l][i];
            if (slot.primitive == SweepRig::kUnboundSlot) continue;
            const uint32_t index = slot.index & ~SweepRig::kSeamSlot;
            std::vector<std::vector<Owner>>& owners =
                slot.index & SweepRig::kSeamSlot ? seam_owner : swept_owner;
            in_range &= slot.primitive < owners.size() && index < owners[slot.primitive].size();
            if (in_range) owners[slot.primitive][index] = {l, i};
        }

    // The rig binds a rest tangent to every bound vertex of a primitive with tangents, unless it
    // was made before they were added (the CPU's SweepJob refuses it then).
    for (size_t i = 0; i < scene.instances.size() && tangents_; ++i)
        for (size_t p = 0; p < scene.meshes[scene.instances[i].mesh].primitives.size(); ++p) {
            const SweepRig::Binding& b = rig.primitives[first_primitive_[i] + p];
            if (!scene.meshes[scene.instances[i].mesh].primitives[p].tangents.empty() &&
                (b.swept_tangents.size() != b.swept_count ||
                 b.seam_tangents.size() != b.seam_count))
                return fail(error, "The sweep rig was made without the tangents of the " +
                                       where(i, p) + ".");
        }

    std::vector<layout::SweepVertex> vertices;
    std::vector<glm::vec4> tangents;  // per entry of `vertices`, with tangents
    for (size_t k = 0; k < rig.primitives.size() && in_range; ++k) {
        const size_t end =
            k + 1 < primitive_first_.size() ? primitive_first_[k + 1] : vertex_count_;
        const SweepRig::Binding& b = rig.primitives[k];
        const auto add = [&](const SweepRig::BoundVertex& v, Owner owner, uint32_t local,
                             float seam, float center_x, float center_y,
                             const std::vector<glm::vec4>& rest_tangents, uint32_t i) {
            const uint32_t section = v.section & ~SweepRig::kLowerBone;
            in_range &= owner.limb < limb_count_ && primitive_first_[k] + local < end &&
                        section % kSectionsPerLimb + 1 < kSectionsPerLimb &&
                        section < section_count_ &&
                        section / kSectionsPerLimb % limb_count_ == owner.limb;
            if (!in_range) return;
            const SweepRig::DetailPoint& p = rig.detail[owner.limb][owner.vertex];
            layout::SweepVertex g = {};
            std::copy(p.base, p.base + 3, g.base), g.weight = v.weight;
            std::copy(v.normal, v.normal + 3, g.normal), g.section = v.section;
            std::copy(p.ray, p.ray + 3, g.ray), g.index = primitive_first_[k] + local;
            g.seam = seam, g.center_x = center_x, g.center_y = center_y;
            g.residual = asset.limbs[owner.limb].vertices[owner.vertex].residual;
            g.displacement = displacement[owner.limb][owner.vertex];
            vertices.push_back(g);
            if (tangents_)
                tangents.push_back(i < rest_tangents.size() ? rest_tangents[i] : glm::vec4(0.0f));
        };
        in_range &=
            b.swept.size() == (b.swept_count + 3) / 4 && b.seams.size() == (b.seam_count + 3) / 4;
        for (uint32_t i = 0; i < b.swept_count && in_range; ++i) {
            uint32_t local;
            const SweepRig::BoundVertex v = swept_vertex(b, i, &local);
            add(v, swept_owner[k][i], local, 1.0f, 0.0f, 0.0f, b.swept_tangents, i);
        }
        for (uint32_t i = 0; i < b.seam_count && in_range; ++i) {
            const SweepRig::SeamVertex s = seam_vertex(b, i);
            add(s.bound, seam_owner[k][i], s.local, s.seam, s.center_x, s.center_y, b.seam_tangents,
                i);
        }
    }
    if (!in_range)
        return fail(error, "The sweep rig was not made for this asset (a vertex is out of range).");
    sweep_vertex_count_ = vertices.size();
    upload(buffers_[kSweepVertices], vertices, GL_STATIC_DRAW);
    upload(buffers_[kSweepTangents], tangents, GL_STATIC_DRAW);
    if (glGetError() != GL_NO_ERROR)
        return fail(error, "The GPU deformer's buffers could not be allocated.");
    for (size_t l = 0; l < limb_count_; ++l)
        if (!update_detail(asset, rig, l, error)) return false;
    return true;
}

bool ComputeDeformer::update_detail(const SweepAsset& asset, const SweepRig& rig, size_t limb_index,
                                    std::string* error) {
    if (!sweep_program_) return fail(error, "The GPU deformer was made without a sweep rig.");
    const RestoredState restored;
    if (limb_index >= limb_count_ || asset.limbs.size() != limb_count_ ||
        rig.detail_weights.size() != limb_count_ ||
        asset.limbs[limb_index].layers.size() != detail_layers_[limb_index].size())
        return fail(error, "The limb's lattices were not made for this deformer's asset.");
    const Limb& limb = asset.limbs[limb_index];
    const SweepRig::DetailWeights& weights = rig.detail_weights[limb_index];
    for (size_t k = 0; k < limb.layers.size(); ++k) {
        DetailLayer& layer = detail_layers_[limb_index][k];
        if (layer.evaluator.point_count() == 0) continue;
        if (!layer.evaluator.evaluate(weighted_lattice(limb.layers[k], weights),
                                      buffers_[kDisplacements], layer.first))
            return fail(error, limb.name + ": its lattices do not match this deformer's.");
    }
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffers_[kResidualWeights]);
    glBufferSubData(GL_COPY_WRITE_BUFFER, GLintptr(limb_index * sizeof(float)), sizeof(float),
                    &weights.residual);
    return true;
}

size_t ComputeDeformer::first_vertex(size_t instance, size_t primitive) const {
    return primitive_first_[first_primitive_[instance] + primitive];
}

ComputeDeformer::OutputBinding ComputeDeformer::own_output() const {
    return {buffers_[kOut], 0, vertex_count_ * output_stride(), 0, uint32_t(output_stride() / 4)};
}

bool ComputeDeformer::bind_output(unsigned buffer, size_t offset, size_t stride,
                                  std::string* error) {
    if (!buffers_[kOut]) return fail(error, "The GPU deformer was not created.");
    if (buffer == 0) {
        output_ = own_output();
        return true;
    }
    const std::string name = "GL buffer " + std::to_string(buffer);
    if (offset % 4 != 0 || stride % 4 != 0 || stride < output_stride())
        return fail(error, "The output into " + name +
                               " needs an offset and a stride that are "
                               "multiples of 4 bytes, the stride at least " +
                               std::to_string(output_stride()) + " bytes, not " +
                               std::to_string(offset) + " and " + std::to_string(stride) + ".");
    const RestoredState restored;
    if (!glIsBuffer(buffer)) return fail(error, name + " is not a buffer of the current context.");
    GLint64 size = 0, largest_block = 0;
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffer);
    glGetBufferParameteri64v(GL_COPY_WRITE_BUFFER, GL_BUFFER_SIZE, &size);
    GLint alignment = 1;
    glGetIntegerv(GL_SHADER_STORAGE_BUFFER_OFFSET_ALIGNMENT, &alignment);
    glGetInteger64v(GL_MAX_SHADER_STORAGE_BLOCK_SIZE, &largest_block);
    const bool fits = vertex_count_ == 0 || stride <= (SIZE_MAX - offset) / vertex_count_;
    const size_t needed = fits ? offset + vertex_count_ * stride : SIZE_MAX;
    if (!fits || size_t(size) < needed)
        return fail(error, name + " holds " + std::to_string(size) + " bytes, too few for " +
                               std::to_string(vertex_count_) + " vertex records of " +
                               std::to_string(stride) + " bytes from byte " +
                               std::to_string(offset) + ".");
    OutputBinding out;
    out.buffer = buffer;
    out.start = offset - offset % size_t(std::max(alignment, 1));
    out.size = needed - out.start;
    out.first = uint32_t((offset - out.start) / 4), out.stride = uint32_t(stride / 4);
    if (out.size > size_t(largest_block))
        return fail(error, "The output into " + name + " spans " + std::to_string(out.size) +
                               " bytes, more than the driver's largest shader storage block (" +
                               std::to_string(largest_block) + " bytes).");
    output_ = out;
    return true;
}

void ComputeDeformer::bind_output_to(unsigned binding) const {
    glBindBufferRange(GL_SHADER_STORAGE_BUFFER, binding, output_.buffer, GLintptr(output_.start),
                      GLsizeiptr(output_.size));
    glUniform1ui(kOutFirstLocation, output_.first);
    glUniform1ui(kOutStrideLocation, output_.stride);
}

bool ComputeDeformer::update(const Character& character, const SweepState* frame) {
    const RestoredState restored;
    if (character.deformer != Deformer::sweep)
        return skin(character.pose, character.deformer == Deformer::dqs, nullptr);
    if (!frame) return false;
    const ScenePose& pose = character.pose;
    const SweepState& state = *frame;
    if (!sweep_program_ || state.limbs.size() != limb_count_ ||
        state.sections.size() != section_count_ ||
        state.skin_offsets.size() != skin_joint_counts_.size())
        return false;
    for (size_t s = 0; s < skin_joint_counts_.size(); ++s)  // each skin's twisted bones
        if (state.skin_offsets[s] + skin_joint_counts_[s] + limb_count_ >
            state.skin_matrices.size())
            return false;
    // The sweep reads the skinning at the seams: skin()'s barrier orders the two kernels.
    if (!skin(pose, false, &state)) return false;
    if (sweep_vertex_count_ == 0) return true;

    // Orphaned first, so that a frame still reading last frame's table never stalls this one.
    const GLsizeiptr bytes = GLsizeiptr(state.sections.size() * sizeof(SectionTransform));
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffers_[kSections]);
    glBufferData(GL_COPY_WRITE_BUFFER, bytes, nullptr, GL_STREAM_DRAW);
    glBufferSubData(GL_COPY_WRITE_BUFFER, 0, bytes, state.sections.data());

    glUseProgram(sweep_program_);
    const std::pair<GLuint, Buffer> inputs[] = {{0, kSweepVertices},
                                                {1, kSections},
                                                {3, kDisplacements},
                                                {4, kResidualWeights},
                                                {5, kSweepTangents}};
    for (const auto& [binding, buffer] : inputs)
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, binding, buffers_[buffer]);
    bind_output_to(kSweepOutBinding);
    glUniform1ui(0, GLuint(sweep_vertex_count_));
    glUniform1ui(1, GLuint(kSectionsPerLimb));
    glUniform1ui(2, GLuint(limb_count_));
    dispatch(sweep_vertex_count_);
    finish_dispatch();
    return true;
}

bool ComputeDeformer::skin(const ScenePose& pose, bool dual_quaternions, const SweepState* sweep) {
    if (!skin_program_ || pose.skin_matrices.size() != skin_matrix_count_ ||
        pose.models.size() != model_count_ || pose.weights.size() != weight_count_)
        return false;
    if (dual_quaternions && ((skin_matrix_count_ > 0 && !pose.dual_quaternions) ||
                             pose.skin_dual_quaternions.size() != skin_matrix_count_))
        return false;
    if (vertex_count_ == 0) return true;  // nothing to write, and no empty range can be bound
    // Each skinning reads only its own form of the joints: the other is not uploaded.
    const GLsizeiptr skin_bytes = GLsizeiptr(skin_matrix_count_ * sizeof(glm::mat4));
    if (dual_quaternions) {
        glBindBuffer(GL_COPY_WRITE_BUFFER, buffers_[kDualQuaternions]);
        glBufferSubData(GL_COPY_WRITE_BUFFER, 0,
                        GLsizeiptr(skin_matrix_count_ * sizeof(DualQuaternion)),
                        pose.skin_dual_quaternions.data());
    }
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffers_[kMatrices]);
    if (!dual_quaternions)
        glBufferSubData(GL_COPY_WRITE_BUFFER, 0, skin_bytes, pose.skin_matrices.data());
    glBufferSubData(GL_COPY_WRITE_BUFFER, skin_bytes, GLsizeiptr(model_count_ * sizeof(glm::mat4)),
                    pose.models.data());
    if (sweep)
        for (size_t s = 0; s < sweep->skin_offsets.size(); ++s)
            glBufferSubData(
                GL_COPY_WRITE_BUFFER,
                GLsizeiptr((skin_matrix_count_ + model_count_ + s * limb_count_) *
                           sizeof(glm::mat4)),
                GLsizeiptr(limb_count_ * sizeof(glm::mat4)),
                sweep->skin_matrices.data() + sweep->skin_offsets[s] + skin_joint_counts_[s]);
    glBindBuffer(GL_COPY_WRITE_BUFFER, buffers_[kWeights]);
    glBufferSubData(GL_COPY_WRITE_BUFFER, 0, GLsizeiptr(weight_count_ * sizeof(float)),
                    pose.weights.data());

    glUseProgram(dual_quaternions ? dual_quaternion_program_ : skin_program_);
    static_assert(GLuint(kOut - kRest) == kOutBinding, "skin.comp's bindings are the Buffer order");
    for (GLuint b = kRest; b <= kTangentDeltas; ++b)
        if (b != kOut) glBindBufferBase(GL_SHADER_STORAGE_BUFFER, b - kRest, buffers_[b]);
    bind_output_to(kOutBinding);
    if (sweep)
        glBindBufferBase(GL_SHADER_STORAGE_BUFFER, kInfluences - kRest, buffers_[kSweepInfluences]);
    glUniform1ui(0, GLuint(vertex_count_));
    if (dual_quaternions) glUniform1ui(1, GLuint(skin_matrix_count_));
    dispatch(vertex_count_);
    finish_dispatch();
    return true;
}

bool ComputeDeformer::read_back(std::vector<glm::vec3>* positions, std::vector<glm::vec3>* normals,
                                std::vector<glm::vec4>* tangents) const {
    if (!buffers_[kOut] || (tangents && !tangents_)) return false;
    positions->resize(vertex_count_);
    normals->resize(vertex_count_);
    if (tangents) tangents->resize(vertex_count_);
    if (vertex_count_ == 0) return true;  // a mapping cannot be empty
    const RestoredState restored;
    glBindBuffer(GL_COPY_READ_BUFFER, output_.buffer);
    const size_t first = output_.start + 4 * size_t(output_.first), stride = 4 * output_.stride;
    const auto* out = static_cast<const char*>(glMapBufferRange(
        GL_COPY_READ_BUFFER, GLintptr(first), GLsizeiptr(vertex_count_ * stride), GL_MAP_READ_BIT));
    if (!out) return false;
    for (size_t i = 0; i < vertex_count_; ++i) {
        const char* record = out + i * stride;
        std::memcpy(&(*positions)[i], record + kPositionOffset, sizeof(glm::vec3));
        std::memcpy(&(*normals)[i], record + kNormalOffset, sizeof(glm::vec3));
        if (tangents) std::memcpy(&(*tangents)[i], record + kTangentOffset, sizeof(glm::vec4));
    }
    glUnmapBuffer(GL_COPY_READ_BUFFER);
    return true;
}

}  // namespace sweepskin::gpu
