#include "engine_loop.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include <epoxy/gl.h>

#include "sweepskin/baker/bake.h"
#include "sweepskin/gltf/load.h"

namespace sweepskin::engine_loop {
namespace {

Deformer deformer_for(Mode mode, float distance, float near) {
    switch (mode) {
        case Mode::sweep:
            return Deformer::sweep;
        case Mode::lbs:
            return Deformer::lbs;
        case Mode::dqs:
            return Deformer::dqs;
        case Mode::mixed:
            break;
    }
    return distance < near ? Deformer::sweep : Deformer::lbs;
}

}  // namespace

bool load_crowd_asset(const std::string& path, CrowdAsset* out, std::string* error) {
    CrowdAsset a;
    a.name = path.substr(path.find_last_of('/') + 1);
    bool baked = false;
    if (!gltf::load_character(path, &a.asset, &baked, error)) return false;
    if (!baked) {
        const Scene scene = std::move(a.asset.scene);
        baker::BakeReport report;
        std::string why;
        if (!baker::bake(scene, {}, &a.asset, &report, &why)) {
            *error = path + ": cannot be baked: " + why;
            return false;
        }
    }
    std::string why;
    a.rig = make_sweep_rig(a.asset, &why);
    if (!a.rig) {
        *error = path + ": its sweep rig cannot be made: " + why;
        return false;
    }
    *out = std::move(a);
    return true;
}

std::unique_ptr<Crowd> Crowd::create(const std::vector<const CrowdAsset*>& assets,
                                     const Options& options, std::string* error) {
    if (assets.empty() || options.characters == 0 || options.threads == 0) {
        *error = "The crowd needs an asset, a character and a thread at least.";
        return nullptr;
    }
    std::unique_ptr<Crowd> crowd(new Crowd(options.threads));
    Crowd& c = *crowd;
    c.options_ = options;
    c.assets_ = assets;
    for (const CrowdAsset* a : assets)
        c.layouts_.push_back(interleaved_layout(a->asset.scene, kStride, 0, kNormalOffset));

    // A grid of rows before the camera, one character height apart, the nearest row two away.
    // Character i stands at cell i * stride mod N, which spreads the near (swept, dearer)
    // characters evenly over the vertex buffer and so over the threads' ranges.
    std::mt19937 random(options.seed);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f);
    const size_t count = options.characters;
    const size_t columns = size_t(std::ceil(std::sqrt(double(count))));
    size_t stride = std::max<size_t>(1, size_t(std::lround(0.618 * double(count))));
    while (std::gcd(stride, count) != 1) ++stride;
    c.members_.resize(count);
    for (size_t i = 0; i < count; ++i) {
        Member& m = c.members_[i];
        m.asset = i % assets.size();
        const SweepAsset& asset = assets[m.asset]->asset;
        const size_t cell = i * stride % count;
        const float x = float(cell % columns) - 0.5f * float(columns - 1),
                    z = 2.0f + float(cell / columns);
        m.distance = std::sqrt(x * x + z * z);
        const Deformer deformer = deformer_for(options.mode, m.distance, options.near);
        if (!make_character(asset, assets[m.asset]->rig, deformer, &m.character, error))
            return nullptr;
        m.character.shape.keep_volume = options.keep_volume;
        const size_t clips = asset.scene.clips.size();
        m.clip = clips ? int32_t(std::min(size_t(unit(random) * float(clips)), clips - 1)) : -1;
        m.phase = clips ? unit(random) * asset.scene.clips[size_t(m.clip)].duration : 0.0f;
        m.speed = 0.8f + 0.4f * unit(random);
        m.first_vertex = c.vertex_count_;
        c.vertex_count_ += sweepskin::vertex_count(asset.scene);
    }

    // The engine's uvs, which no step writes.
    c.vertices_.assign(c.vertex_count_ * kStride / sizeof(float), 0.0f);
    for (const Member& m : c.members_) {
        const Scene& scene = assets[m.asset]->asset.scene;
        size_t v = m.first_vertex;
        for (const MeshInstance& inst : scene.instances)
            for (const Primitive& p : scene.meshes[inst.mesh].primitives)
                for (size_t k = 0; k < p.positions.size(); ++k, ++v)
                    if (k < p.uvs.size())
                        std::memcpy(&c.vertices_[(v * kStride + kUvOffset) / sizeof(float)],
                                    &p.uvs[k], 2 * sizeof(float));
    }

    const unsigned threads = options.threads;
    c.member_frames_.resize(c.members_.size());
    if (options.backend == Backend::gpu) {
        for (size_t i = 0; i < c.members_.size(); ++i)
            c.member_frames_[i] = make_sweep_state(assets[c.members_[i].asset]->asset);
        glGenBuffers(1, &c.gl_buffer_);
        glBindBuffer(GL_COPY_WRITE_BUFFER, c.gl_buffer_);
        glBufferData(GL_COPY_WRITE_BUFFER, GLsizeiptr(c.vertices_.size() * sizeof(float)),
                     c.vertices_.data(), GL_DYNAMIC_DRAW);
        glBindBuffer(GL_COPY_WRITE_BUFFER, 0);
        c.deformers_.resize(c.members_.size());
        for (size_t i = 0; i < c.members_.size(); ++i) {
            const CrowdAsset& a = *assets[c.members_[i].asset];
            if (!gpu::ComputeDeformer::create(a.asset, *a.rig, &c.deformers_[i], error) ||
                !c.deformers_[i].bind_output(c.gl_buffer_, c.members_[i].first_vertex * kStride,
                                             kStride, error))
                return nullptr;
        }
        c.pose_all_ = [&c](unsigned t) { c.pose_all(t); };
        return crowd;
    }

    // Even vertex ranges; a member in more than one is straddling, posed by the first.
    c.ranges_.resize(threads);
    c.straddling_.resize(threads);
    for (unsigned t = 0; t < threads; ++t)
        for (const CrowdAsset* a : assets) c.thread_frames_.push_back(make_sweep_state(a->asset));
    for (size_t i = 0; i < c.members_.size(); ++i) {
        const Member& m = c.members_[i];
        const size_t n = sweepskin::vertex_count(assets[m.asset]->asset.scene);
        const unsigned first = unsigned(m.first_vertex * threads / c.vertex_count_);
        const unsigned last = unsigned((m.first_vertex + n - 1) * threads / c.vertex_count_);
        const bool whole = first == last;
        if (!whole) {
            c.member_frames_[i] = make_sweep_state(assets[m.asset]->asset);
            c.straddling_[first].push_back(i);
        }
        for (unsigned t = first; t <= last; ++t) {
            const size_t begin = std::max(m.first_vertex, t * c.vertex_count_ / threads);
            const size_t end = std::min(m.first_vertex + n, (t + 1) * c.vertex_count_ / threads);
            if (end > begin)
                c.ranges_[t].push_back({i, begin - m.first_vertex, end - begin, whole});
        }
    }
    c.straddles_ = std::any_of(c.straddling_.begin(), c.straddling_.end(),
                               [](const std::vector<size_t>& s) { return !s.empty(); });
    c.pose_straddling_ = [&c](unsigned t) { c.pose_straddling(t); };
    c.deform_ranges_ = [&c](unsigned t) { c.deform_ranges(t); };
    return crowd;
}

Crowd::~Crowd() {
    deformers_.clear();  // their GL objects, then the buffer they write, while the context lives
    if (gl_buffer_) glDeleteBuffers(1, &gl_buffer_);
}

void Crowd::pose(Member& m) {
    const Scene& scene = assets_[m.asset]->asset.scene;
    const float seconds = float(steps_) * kStep;
    if (m.clip >= 0) {
        const Clip& clip = scene.clips[size_t(m.clip)];
        const float played = m.phase + m.speed * seconds;
        m.time = clip.start + (clip.duration > 0.0f ? std::fmod(played, clip.duration) : 0.0f);
    }
    pose_clip(m.character, m.clip, m.time);
}

void Crowd::deform(const Member& m, const SweepState* frame, size_t first, size_t count) {
    CharacterJob job;
    job.character = &m.character;
    job.frame = frame;
    job.first = first, job.count = count;
    job.layout = layouts_[m.asset];
    job.output = vertices_.data() + m.first_vertex * kStride / sizeof(float);
    job.output_size = sweepskin::vertex_count(assets_[m.asset]->asset.scene) * kStride;
    job.run();
}

void Crowd::pose_straddling(unsigned thread) {
    for (size_t i : straddling_[thread]) {
        pose(members_[i]);
        update_character(members_[i].character, member_frames_[i].get());
    }
}

void Crowd::deform_ranges(unsigned thread) {
    for (const Range& r : ranges_[thread]) {
        Member& m = members_[r.member];
        SweepState* own = thread_frames_[thread * assets_.size() + m.asset].get();
        if (r.whole) {
            pose(m);
            update_character(m.character, own);
        }
        deform(m, r.whole ? own : member_frames_[r.member].get(), r.first, r.count);
    }
}

void Crowd::pose_all(unsigned thread) {
    for (size_t i = thread; i < members_.size(); i += options_.threads) {
        pose(members_[i]);
        update_character(members_[i].character, member_frames_[i].get());
    }
}

void Crowd::step() {
    if (options_.backend == Backend::gpu) {
        pool_.run(pose_all_);
        for (size_t i = 0; i < members_.size(); ++i)
            deformers_[i].update(members_[i].character, member_frames_[i].get());
        glFlush();
    } else {
        if (straddles_) pool_.run(pose_straddling_);
        pool_.run(deform_ranges_);
    }
    ++steps_;
}

void Crowd::finish() const {
    if (gl_buffer_) glFinish();
}

}  // namespace sweepskin::engine_loop
