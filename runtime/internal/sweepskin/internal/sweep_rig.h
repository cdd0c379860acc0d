// Internal to sweepskin (the runtime, its GPU backend and the tests): the layout of the sweep's
// runtime data behind the opaque SweepRig and SweepState of sweep_deformer.h — the SIMD blocks
// the vertex kernels read, the section table as the CPU kernels and the GPU's std430 buffers
// read it, and the per-primitive job that character.h's jobs run. Not installed.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <glm/mat3x3.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>
#include <glm/vec4.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/closed_surface.h"
#include "sweepskin/export.h"
#include "sweepskin/lattice_evaluator.h"
#include "sweepskin/limb.h"
#include "sweepskin/scene.h"
#include "sweepskin/skinning.h"
#include "sweepskin/sweep_deformer.h"

namespace sweepskin {

// Cross-section planes are sampled this many times along each limb per frame, and every limb
// vertex blends the two entries around its rest plane: the sweep is two-influence skinning over a
// per-frame palette of posed sections, as fast as skinning. The samples are dense enough that
// the blend's chords stay within 0.1 % of the limb's radius in a 150-degree bend fan (the paper
// samples "more densely when the angle gets more acute"; a fixed dense table is simpler).
constexpr uint32_t kSectionsPerLimb = 64;

// A posed cross-section of the per-frame table, with the limb's controls and volume bulge in it,
// as the vertex kernels read it (seven rows of four floats; the GPU's std430 layout too). A
// vertex with coordinates q in its rest plane lands at p = origin + q.x x + q.y y + q.z c normal,
// and its normal goes through the cofactor of (x, y, c normal) (which leaves out the twist's shear
// around the limb: 14 degrees off at most inside a bend fan twisted 90), where c = stretch0 +
// stretch_x q.x + stretch_y q.y is the stretch across the planes: the bone's on straight parts, in
// the bend fan the planes' turn times the distance from the hinge line. Where an acute bend presses
// the two bones' flesh together, p is kept on its bone's side of the joint's bisector plane,
// side (contact.xyz . p + contact.w) <= 0 with side 1 for the upper bone and -1 for the lower
// one, the plane's equation scaled so that its unit is the gap the two sides keep: a point a
// depth d past it is moved back to 1 + 0.3 d behind it (so that the two sides touch without
// crossing, and the pressed flesh keeps its layers apart), its normal along side contact. All
// sections of a limb hold the same plane, zero where no flesh can cross it
// (LimbPose::hinge_inside false). In an acute bend fan (from 90
// degrees, all of it from 140) the flesh nearer the hinge line than the skeleton is lifted off
// the line before all this, so that the planes meeting on it never cross the surface there: with
// rho = lift.x + lift.y q.x + lift.z q.y its distance from the line (1 at the skeleton), q moves
// along rho's gradient until rho is rho + lift.w (1 / (2 - rho) - rho); lift is zero outside fans.
// The shape controls scale x and y about the ellipse's center, which would scale the detail too:
// `detail` (1 / kx - 1, 1 / ky - 1, 0, 0) with kx, ky the controls' scales along x and y, and a
// vertex's displacement offset d (BoundVertex::detail) moving q by detail.xy * d first, keeps the
// detail at its baked size (zero without controls).
// `extras` is 1 where the limb has a contact plane, the entry lifts or it scales the detail, else
// 0: where its blend is 0 for all of a batch of vertices the kernels read none of them.
struct SectionTransform {
    glm::vec3 x;
    float stretch0;
    glm::vec3 y;
    float stretch_x;
    glm::vec3 normal;
    float stretch_y;
    glm::vec3 origin;
    float extras;
    glm::vec4 contact;
    glm::vec4 lift;
    glm::vec4 detail;
};

// What the runtime precomputes from an asset (the lattices evaluated once: the cached fast path).
struct SweepRig {
    // A limb vertex: its coordinates in the plane interpolated between table entries `section`
    // and section + 1 at the bind pose (weight of the second: `weight`), those of its point on
    // the sweep (the ellipse plus its displacement, DetailPoint), and its rest normal in that
    // frame; `detail` is the part of q.xy that its displacement makes (what the shape controls
    // keep unscaled).
    struct BoundVertex {
        float q[3];
        float weight;
        float normal[3];
        // limb * kSectionsPerLimb + entry, with kLowerBone set for a vertex past the middle
        // joint (which side of the contact plane it keeps to).
        uint32_t section;
        float detail[2];
    };
    static constexpr uint32_t kLowerBone = 0x80000000u;
    // A limb vertex in the seam band at the torso cut, blended into the skinning about the
    // ellipse's center (in the coordinates of q) by `seam`: 0 at the cut, 1 inside the limb.
    struct SeamVertex {
        BoundVertex bound;
        uint32_t local;  // index in its primitive
        float seam;
        float center_x, center_y;
    };
    // Four bound vertices, one per lane, in the structure-of-arrays form the kernels read
    // (BoundVertex's fields across the lanes), with their indices in the primitive, increasing.
    // A list's last block repeats its last vertex in the spare lanes.
    struct alignas(16) BoundBlock {
        float q[3][4];
        float weight[4];
        float normal[3][4];
        uint32_t section[4];
        uint32_t local[4];
        float detail[2][4];

        BoundVertex vertex(uint32_t lane) const {
            BoundVertex v;
            for (int c = 0; c < 3; ++c) v.q[c] = q[c][lane], v.normal[c] = normal[c][lane];
            v.weight = weight[lane], v.section = section[lane];
            v.detail[0] = detail[0][lane], v.detail[1] = detail[1][lane];
            return v;
        }
    };
    struct SeamBlock {
        BoundBlock bound;
        float seam[4], center_x[4], center_y[4];
    };
    // One (instance, primitive). A vertex bound to two limbs keeps the binding deeper inside its
    // limb (the larger seam weight). Vertex i of a list is lane i % 4 of its block i / 4.
    struct Binding {
        std::vector<BoundBlock> swept;  // vertices on the sweep alone, by index
        std::vector<SeamBlock> seams;   // vertices in a seam band, by index
        uint32_t swept_count = 0, seam_count = 0;
        std::vector<VertexRange>
            skinned;  // runs of vertices that skinning moves: not bound, or seams
        // Per vertex of `swept` and of `seams` (by list index), where the primitive has tangents:
        // its rest tangent in the frame of BoundVertex::q, which the section's frame (after the
        // lift) takes to its bind tangent (w: the bitangent's sign). Empty without tangents.
        std::vector<glm::vec4> swept_tangents, seam_tangents;
        // The primitive's joint indices as the sweep skins them (empty: its own). A skinned
        // vertex that a limb's lower bone shares with the end joint or a joint past it (the
        // ring where the forearm's weights hand over to the hand's) has that influence on the
        // lower bone as the sweep's end turns it, twisted with the end joint (skin joint
        // count + limb, SweepState::skin_matrices): blending the untwisted bone with the hand
        // collapses a twisted wrist there as linear blend skinning does.
        std::vector<uint16_t> joints;
    };
    std::vector<glm::mat4> bind_models;         // per skeleton node
    std::vector<glm::mat4> bind_skin_matrices;  // ScenePose::skin_matrices at the bind pose
    std::vector<LimbPose> rest_limbs;           // per limb, at the bind pose
    std::vector<int32_t> lower_joints;  // per skin, per limb: its middle joint in the skin, or -1
    // Per limb, kSectionsPerLimb entries: what each frame's table needs of the rest sections: the
    // ellipse's center, the muscle control's weight, and the centroid (in the plane frame) of
    // the cross-section the limb's vertices sample, about which the volume option stretches it.
    struct RestSection {
        float center_x, center_y, muscle;
        float centroid_x;
    };
    std::vector<RestSection> sections;
    // Per limb, kSectionsPerLimb: twist_share (limb.h) at each entry's rest arc length.
    std::vector<float> twist_shares;
    // Per limb, kSectionsPerLimb: the twist shares at the ends of the chords through each entry
    // that turn the most: the mesh edge across its rest plane, and its blend with a neighbouring
    // entry. A twisted chord passes nearer the bone than its ends, so a coarse mesh thins where
    // its edges turn far; the table widens each entry by what keeps the mean area between chord
    // ends turned that far (section_table.h).
    struct TwistChords {
        float edge_from, edge_to, blend_from, blend_to;
    };
    std::vector<TwistChords> twist_chords;
    // Per limb, 2 kSectionsPerLimb: the largest angle (radians) that an edge across each entry's
    // rest plane turns around the limb already, forward (the way a positive twist turns its far
    // end) and then backward: the diagonal of a quad split in two, which a twist that way widens
    // further, so that the section half way along it shrinks faster than between the rings'
    // own edges (section_table.h).
    std::vector<float> twist_diagonals;
    // Per limb, its surface as the volume option measures it: the triangles whose vertices are
    // all on the limb, welded and closed (closed_surface.h), each welded vertex bound to this limb,
    // and the volume it encloses at the bind pose.
    struct LimbSurface {
        std::vector<BoundVertex> vertices;
        // The same in blocks for the sweep's kernels, their sections counted from the limb's
        // first table entry and their locals their indices in `vertices`, and per block the
        // entries its vertices read (bit k: entry k), so that the volume option moves only the
        // blocks that a change of some entries moves.
        std::vector<BoundBlock> blocks;
        std::vector<uint64_t> block_entries;
        std::vector<uint32_t> limb_vertices;  // per vertex: its index in Limb::vertices
        ClosedSurface surface;
        double rest_volume = 0;
        // Where the table's entries are one affine map of the rest table's (a straight stretch
        // of a bone, untwisted and unbulged), the triangles there enclose det(A) times their rest
        // share, moved (update_sweep): per triangle its first and last entry read (0 and
        // kSectionsPerLimb for one with a seam vertex, which skinning moves), and by entry k the
        // sums over the triangles wholly before k (`before`) and wholly from k on (`from`) of
        // det(a, b, c) and of b x c + c x a + a x b, with a, b, c the triangle's corners at the
        // bind pose (rest table, no controls) less `rest_reference`. The rest table's first and
        // last entries' frames (x, y, stretch0 normal; origin) and how many entries from each
        // end share them.
        struct AffineSums {
            std::array<double, kSectionsPerLimb + 1> volume{};
            std::array<glm::dvec3, kSectionsPerLimb + 1> moment{};
        };
        std::vector<uint8_t> triangle_first, triangle_last;
        AffineSums before, from;
        glm::vec3 rest_reference{0.0f};
        glm::mat3 rest_frame[2];
        glm::vec3 rest_origin[2];
        uint32_t rest_uniform[2] = {0, 0};  // leading and trailing entries like the end's
        // Its vertices in the torso seam band, which the volume option blends into their
        // skinning as the deformer does: skinned from their bind positions (without morph
        // targets) by `influences` [first_influence, + influence_count) of skin `skin`.
        struct SeamPoint {
            uint32_t vertex;  // in `vertices`
            float seam, center_x, center_y;
            glm::vec3 bind;
            uint32_t skin, first_influence, influence_count;
        };
        struct Influence {
            uint32_t joint;  // of the skin
            float weight;
        };
        std::vector<SeamPoint> seams;
        std::vector<Influence> influences;
    };
    std::vector<LimbSurface> surfaces;
    std::vector<uint32_t> first_primitive;  // per instance: its first entry in `primitives`
    std::vector<Binding> primitives;        // per (instance, primitive)
    // Per limb, per LimbVertex: its primitive entry and index in `swept` (or in `seams`, with
    // kSeamSlot set); kUnboundSlot where the vertex is bound to another limb instead.
    struct Slot {
        uint32_t primitive, index;
    };
    static constexpr uint32_t kSeamSlot = 0x80000000u, kUnboundSlot = 0xFFFFFFFFu;
    std::vector<std::vector<Slot>> slots;
    // The paper's representation of a limb vertex, from which its BoundVertex is made: its point
    // on the sweep at the bind pose as a function of its displacement D along the ray at its
    // polar angle, q = base + D ray in the coordinates of BoundVertex::q (exact: the rest frame
    // is affine in the plane), and D's two parts: its layer's lattice under the current detail
    // weights, evaluated through OpenSubdiv, and its residual (zero in lattice-only assets) times
    // the residual's weight. Per limb, per LimbVertex.
    struct DetailPoint {
        float base[3], ray[3];
        float lattice, residual;
    };
    std::vector<std::vector<DetailPoint>> detail;
    // Per limb, per displacement layer: OpenSubdiv's patch table of its lattice with its bound
    // vertices (`members`, indices in Limb::vertices) located on it, made once and shared.
    struct DetailLayer {
        std::shared_ptr<const LatticeEvaluator> evaluator;
        std::vector<uint32_t> members;
    };
    std::vector<std::vector<DetailLayer>> detail_layers;
    // Per limb: the weights its detail is drawn with (set_detail's; at first every weight 1).
    struct DetailWeights {
        std::vector<float> levels;  // per lattice level; missing weights are 1
        float residual = 1;
    };
    std::vector<DetailWeights> detail_weights;
    std::vector<uint32_t> detail_edits;  // per limb: how many times set_detail redrew it
};

// Vertex i < b.swept_count of a binding's swept list, and its index in the primitive; vertex
// i < b.seam_count of its seam list.
SWEEPSKIN_RUNTIME_API SweepRig::BoundVertex swept_vertex(const SweepRig::Binding& b, uint32_t i,
                                                         uint32_t* local);
SWEEPSKIN_RUNTIME_API SweepRig::SeamVertex seam_vertex(const SweepRig::Binding& b, uint32_t i);

// A displacement layer's lattice under a limb's detail weights, as the rig draws it (CPU and
// GPU): scale_detail of its levels (the collapsed lattice where it keeps none). Allocates.
SWEEPSKIN_RUNTIME_API Lattice weighted_lattice(const DisplacementLayer& layer,
                                               const SweepRig::DetailWeights& weights);

// One frame of posed limbs: update_sweep writes all of it, and the sweep's jobs read it. Nothing
// in it outlives the frame, so a crowd can pose and deform its characters one after another
// through one SweepState per thread (mannequiny's: 31 KB, 57 KB with the volume option's
// scratch), which then stays in cache instead of each character's table going out to memory and
// back every frame.
struct SweepState {
    std::vector<LimbPose> limbs;
    // section_tables(scene) tables of kSectionsPerLimb entries per limb (s_begin..s_end).
    std::vector<SectionTransform> sections;
    std::vector<float> bulge;  // per limb: this frame's gain g (SweepShape)
    // The joint matrices the sweep skins by (SweepRig::Binding::joints): per skin, from
    // skin_offsets[skin], ScenePose's for its joints and then one per limb, its lower bone's
    // turned about the bone by LimbPose::end_twist (identity, never named, where the skin lacks
    // it).
    std::vector<glm::mat4> skin_matrices;
    std::vector<uint32_t> skin_offsets;
    // Scratch for the volume option.
    std::vector<glm::vec3> volume_positions, volume_motions;
    std::vector<uint8_t> volume_counted;  // per limb surface triangle
};

// World-space positions and normals of a range of one primitive's vertices, as a job
// (ozz-animation style): the sweep for its limb vertices, linear blend skinning (with morph
// targets) for the others, both across the seam bands; CharacterJob runs one per primitive part.
// The output streams cover the whole primitive; a job writes only its range, and ranges on threads
// give exactly what one job over the primitive gives. Morph targets are applied in the outputs (to
// the skinned vertices: the sweep does not morph), so no scratch is needed.
struct SWEEPSKIN_RUNTIME_API SweepJob {
    const SweepAsset* asset = nullptr;
    const SweepRig* rig = nullptr;
    const ScenePose* pose = nullptr;    // after update_matrices
    const SweepState* state = nullptr;  // after update_sweep
    size_t instance = 0, primitive = 0;
    size_t first = 0, count = 0;  // vertex range within the primitive
    VertexOutput out_positions;
    VertexOutput out_normals;   // optional
    VertexOutput out_tangents;  // optional, with normals; written where the primitive has them

    bool validate() const;
    // Deforms the range; false (writing nothing) if validate() fails. No allocation.
    bool run() const;
};

}  // namespace sweepskin
