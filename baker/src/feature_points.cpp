#include "feature_points.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>

#include <glm/geometric.hpp>

namespace sweepskin::baker {
namespace {

constexpr size_t kMaxSamples = 400000;
constexpr float kCellsPerHeight = 100.0f;

// Occupied cells of a 2D grid and their 8-connected blobs.
struct Blob {
    size_t count = 0;  // points
    float xmin = INFINITY, xmax = -INFINITY, zmin = INFINITY, zmax = -INFINITY;
    glm::vec2 sum{0.0f};
    glm::vec2 center() const { return sum / float(count); }
};

class SliceGrid {
  public:
    SliceGrid(float x0, float z0, float cell, int nx, int nz)
        : x0_(x0), z0_(z0), cell_(cell), nx_(nx), nz_(nz), label_(size_t(nx) * nz, -1) {}

    // Labels the cells that `points` (x, z used) fall in; returns the blobs.
    std::vector<Blob> label(const std::vector<glm::vec3>& points) {
        std::fill(label_.begin(), label_.end(), -1);
        std::vector<int> occupied;
        for (const glm::vec3& p : points) {
            const int c = cell_of(p);
            if (label_[c] == -1) label_[c] = -2, occupied.push_back(c);
        }
        int blobs = 0;
        std::vector<int> stack;
        for (int start : occupied) {
            if (label_[start] != -2) continue;
            label_[start] = blobs;
            stack.push_back(start);
            while (!stack.empty()) {
                const int c = stack.back();
                stack.pop_back();
                for (int dz = -1; dz <= 1; ++dz)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int ix = c % nx_ + dx, iz = c / nx_ + dz;
                        if (ix < 0 || iz < 0 || ix >= nx_ || iz >= nz_) continue;
                        const int n = iz * nx_ + ix;
                        if (label_[n] == -2) label_[n] = blobs, stack.push_back(n);
                    }
            }
            ++blobs;
        }
        std::vector<Blob> out(static_cast<size_t>(blobs));
        for (const glm::vec3& p : points) {
            Blob& b = out[size_t(label_[cell_of(p)])];
            ++b.count;
            b.xmin = std::min(b.xmin, p.x), b.xmax = std::max(b.xmax, p.x);
            b.zmin = std::min(b.zmin, p.z), b.zmax = std::max(b.zmax, p.z);
            b.sum += glm::vec2(p.x, p.z);
        }
        return out;
    }
    int blob_at(float x, float z) const { return label_[cell_of({x, 0.0f, z})]; }
    int columns() const { return nx_; }
    int column_of(float x) const { return std::clamp(int((x - x0_) / cell_), 0, nx_ - 1); }
    float column_x(int column) const { return x0_ + (float(column) + 0.5f) * cell_; }

  private:
    int cell_of(const glm::vec3& p) const {
        const int ix = std::clamp(int((p.x - x0_) / cell_), 0, nx_ - 1);
        const int iz = std::clamp(int((p.z - z0_) / cell_), 0, nz_ - 1);
        return iz * nx_ + ix;
    }
    float x0_, z0_, cell_;
    int nx_, nz_;
    std::vector<int> label_;
};

// Points in horizontal slices one cell thick.
struct Slices {
    std::vector<std::vector<glm::vec3>> points;
    float y0, thickness;
    float y_of(size_t k) const { return y0 + float(k) * thickness; }
    size_t at(float y) const {
        return size_t(std::clamp(int((y - y0) / thickness), 0, int(points.size()) - 1));
    }
};

Slices make_slices(const BodySamples& body) {
    Slices s{{}, body.min.y, body.cell};
    s.points.resize(size_t(std::ceil(body.height / body.cell)) + 1);
    for (const glm::vec3& p : body.points) s.points[s.at(p.y)].push_back(p);
    return s;
}

SliceGrid make_grid(const BodySamples& body) {
    const glm::vec3 ext = body.max - body.min;
    return SliceGrid(body.min.x, body.min.z, body.cell, int(ext.x / body.cell) + 1,
                     int(ext.z / body.cell) + 1);
}

// Blobs holding a real share of the slice (not stray points).
std::vector<Blob> big_blobs(std::vector<Blob> blobs, size_t total, float share) {
    blobs.erase(
        std::remove_if(blobs.begin(), blobs.end(),
                       [&](const Blob& b) { return float(b.count) < share * float(total); }),
        blobs.end());
    std::sort(blobs.begin(), blobs.end(), [](const Blob& a, const Blob& b) {
        return a.count != b.count ? a.count > b.count : a.sum.x < b.sum.x;
    });
    return blobs;
}

// Blobs of the points within `fraction` of the extent from one end of `axis`.
size_t blobs_at_end(const std::vector<glm::vec3>& samples, int axis, bool low, float fraction) {
    float lo = INFINITY, hi = -INFINITY;
    for (const glm::vec3& p : samples) lo = std::min(lo, p[axis]), hi = std::max(hi, p[axis]);
    const float cut = low ? lo + fraction * (hi - lo) : hi - fraction * (hi - lo);
    std::vector<glm::vec3> end;
    const int a = (axis + 1) % 3, b = (axis + 2) % 3;
    glm::vec3 mn(INFINITY), mx(-INFINITY);
    for (const glm::vec3& p : samples)
        if (low ? p[axis] <= cut : p[axis] >= cut) {
            end.push_back({p[a], 0.0f, p[b]});
            mn = glm::min(mn, end.back()), mx = glm::max(mx, end.back());
        }
    if (end.empty()) return 0;
    const float cell = (hi - lo) / kCellsPerHeight;
    SliceGrid grid(mn.x, mn.z, cell, int((mx.x - mn.x) / cell) + 1, int((mx.z - mn.z) / cell) + 1);
    return big_blobs(grid.label(end), end.size(), 0.1f).size();
}

glm::vec3 axis_vector(int axis, float sign) {
    glm::vec3 v(0.0f);
    v[axis] = sign;
    return v;
}

// The blob of `blobs` that continues `below` (a section one slice down): the one at its center,
// or where the center is empty (a hollow shell) the nearest one of a real share of its points;
// -1 for none.
int follow(const SliceGrid& grid, const std::vector<Blob>& blobs, const Blob& below) {
    const glm::vec2 c = below.center();
    int next = grid.blob_at(c.x, c.y);
    if (next >= 0) return next;
    float best = INFINITY;
    for (size_t b = 0; b < blobs.size(); ++b) {
        const float d = glm::distance(blobs[b].center(), c);
        if (d < best && blobs[b].count > below.count / 4) best = d, next = int(b);
    }
    return next;
}

// The middle, front to back, of the points of a slice within a cell of x.
float column_middle(const std::vector<glm::vec3>& slice, float x, float cell) {
    float lo = INFINITY, hi = -INFINITY;
    for (const glm::vec3& p : slice)
        if (std::abs(p.x - x) < cell) lo = std::min(lo, p.z), hi = std::max(hi, p.z);
    return lo <= hi ? 0.5f * (lo + hi) : 0.0f;
}

// Where the two legs, followed up from the shins, merge (paper §4.1: the crotch point "based on
// its geometric definition"): the first of two slices running in which one blob holds both (a
// stray point between the thighs of a sparse cloud joins them for one slice only).
struct LegsMeet {
    size_t slice = 0;  // the first merged slice
    Blob legs[2];      // the last separate sections, [0] left
    Blob merged;       // the section holding both
    glm::vec3 crotch{0.0f};
};

bool legs_merge(const BodySamples& body, const Slices& slices, SliceGrid& grid, LegsMeet* meet,
                std::string* error) {
    size_t k = slices.at(body.min.y + 0.15f * body.height);
    std::vector<Blob> legs = big_blobs(grid.label(slices.points[k]), slices.points[k].size(), 0.1f);
    if (legs.size() < 2) {
        *error = "no two legs found (the body's lower part is not two separate blobs)";
        return false;
    }
    legs.resize(2);
    if (legs[0].center().x < legs[1].center().x) std::swap(legs[0], legs[1]);
    int merged_run = 0;
    for (++k; k < slices.points.size() && slices.y_of(k) < body.min.y + 0.8f * body.height; ++k) {
        const std::vector<Blob> blobs = grid.label(slices.points[k]);
        const int next[2] = {follow(grid, blobs, legs[0]), follow(grid, blobs, legs[1])};
        if (next[0] < 0 || next[1] < 0) break;
        if (next[0] != next[1]) {
            merged_run = 0;
            legs[0] = blobs[size_t(next[0])], legs[1] = blobs[size_t(next[1])];
            continue;
        }
        if (++merged_run == 1) {
            const Blob& merged = blobs[size_t(next[0])];
            *meet = {k,
                     {legs[0], legs[1]},
                     merged,
                     {0.5f * (legs[0].xmin + legs[1].xmax), slices.y_of(k), merged.center().y}};
        }
        if (merged_run == 2) return true;
    }
    *error = "no crotch found (the two legs never meet below 80 % of the height)";
    return false;
}

// Thighs that touch merge into one blob below the crotch (down to the knees when the legs are
// closed), but their section stays two lobes: front to back, the body is thinner at the seam
// between them than through either thigh. Up from where the legs merged, the first slice (of two
// running) whose section is one lobe is the pelvis, as deep at the seam as through its sides; the
// crotch lies in the saddle below it, halfway down to the last slice that is clearly two.
glm::vec3 pelvis_crotch(const BodySamples& body, const Slices& slices, SliceGrid& grid,
                        const LegsMeet& meet) {
    const float seam = meet.crotch.x;
    const float spacing = meet.legs[0].center().x - meet.legs[1].center().x;
    const float reach = std::max(body.cell, 0.25f * spacing);  // of the seam, either way
    std::vector<float> front(size_t(grid.columns())), back(front.size());
    Blob section = meet.merged;
    int one_lobe_run = 0;
    glm::vec3 crotch = meet.crotch;
    float two_lobes_y = meet.crotch.y - body.cell;  // the last slice clearly two lobes
    for (size_t k = meet.slice;
         k < slices.points.size() && slices.y_of(k) < body.min.y + 0.8f * body.height; ++k) {
        const std::vector<Blob> blobs = grid.label(slices.points[k]);
        const int b = follow(grid, blobs, section);
        if (b < 0) break;
        section = blobs[size_t(b)];
        std::fill(front.begin(), front.end(), -INFINITY);
        std::fill(back.begin(), back.end(), INFINITY);
        for (const glm::vec3& p : slices.points[k])
            if (grid.blob_at(p.x, p.z) == b) {
                const size_t c = size_t(grid.column_of(p.x));
                front[c] = std::max(front[c], p.z), back[c] = std::min(back[c], p.z);
            }
        float at_seam = INFINITY, thigh[2] = {0.0f, 0.0f};
        for (int c = 0; c < grid.columns(); ++c) {
            const float off = grid.column_x(c) - seam;
            const float depth =
                front[size_t(c)] > back[size_t(c)] ? front[size_t(c)] - back[size_t(c)] : 0.0f;
            float& side = thigh[off > 0 ? 0 : 1];
            if (std::abs(off) <= reach)
                at_seam = std::min(at_seam, depth);
            else if (std::abs(off) <= spacing)
                side = std::max(side, depth);
        }
        // Thinner at the seam than through the thinner thigh (by 5 %, the noise of a cloud's
        // extents): still two; by a quarter, clearly two.
        const float thinner = std::min(thigh[0], thigh[1]);
        if (at_seam < 0.75f * thinner) two_lobes_y = slices.y_of(k);
        if (at_seam < 0.95f * thinner) {
            one_lobe_run = 0;
            continue;
        }
        // The seam fills where the thighs' surfaces join, a saddle up to 2 % of the height tall
        // (thighs pressed together stay a little under one lobe far below it): the crotch is its
        // middle.
        const float y = slices.y_of(k);
        if (++one_lobe_run == 1)
            crotch = {seam, 0.5f * (std::max(two_lobes_y, y - 0.02f * body.height) + y),
                      section.center().y};
        if (one_lobe_run == 2) return crotch;
    }
    return meet.crotch;
}

}  // namespace

glm::vec3 BodyAxes::to_body(const glm::vec3& p) const {
    return {glm::dot(p, left), glm::dot(p, up), glm::dot(p, forward)};
}

glm::vec3 BodyAxes::to_scan(const glm::vec3& b) const {
    return b.x * left + b.y * up + b.z * forward;
}

std::vector<glm::vec3> surface_samples(const ScanGeometry& scan) {
    std::vector<glm::vec3> out;
    const size_t stride = scan.faces.empty() ? (scan.positions.size() - 1) / kMaxSamples + 1 : 1;
    for (size_t i = 0; i < scan.positions.size(); i += stride) out.push_back(scan.positions[i]);
    if (scan.faces.empty() || out.size() >= kMaxSamples) return out;
    // Faces: a regular barycentric pattern of n(n+1)/2 points, n from the face's share of area.
    double area = 0;
    for (const auto& f : scan.faces)
        area += 0.5 * glm::length(glm::cross(scan.positions[f[1]] - scan.positions[f[0]],
                                             scan.positions[f[2]] - scan.positions[f[0]]));
    if (!(area > 0)) return out;
    const double per_point = area / double(kMaxSamples - out.size());
    for (const auto& f : scan.faces) {
        const glm::vec3 a = scan.positions[f[0]], b = scan.positions[f[1]],
                        c = scan.positions[f[2]];
        const double face = 0.5 * glm::length(glm::cross(b - a, c - a));
        const int n = std::min(64, int(std::sqrt(2.0 * face / per_point)));
        for (int i = 1; i < n; ++i)
            for (int j = 1; i + j < n; ++j) {
                const float u = float(i) / float(n), v = float(j) / float(n);
                out.push_back(a + u * (b - a) + v * (c - a));
            }
    }
    return out;
}

BodyAxes find_axes(const std::vector<glm::vec3>& samples, const glm::vec3* given_up,
                   std::vector<std::string>* notes) {
    BodyAxes axes;
    if (given_up) {
        axes.up = glm::normalize(*given_up);
    } else {
        // Feet below (two blobs), head above (one); hands at both ends of the arm span (one
        // each); the front-back extent is the smallest and never up.
        glm::vec3 lo(INFINITY), hi(-INFINITY);
        for (const glm::vec3& p : samples) lo = glm::min(lo, p), hi = glm::max(hi, p);
        const glm::vec3 ext = hi - lo;
        int best = -1;
        float best_sign = 1.0f, best_extent = 0.0f;
        for (int axis = 0; axis < 3; ++axis) {
            if (ext[axis] <= std::min({ext.x, ext.y, ext.z})) continue;
            const size_t low = blobs_at_end(samples, axis, true, 0.06f);
            const size_t high = blobs_at_end(samples, axis, false, 0.06f);
            const bool feet_low = low >= 2 && high == 1, feet_high = high >= 2 && low == 1;
            if ((feet_low || feet_high) && (best < 0 || ext[axis] > best_extent))
                best = axis, best_sign = feet_low ? 1.0f : -1.0f, best_extent = ext[axis];
        }
        if (best < 0) {
            best = ext.x >= ext.y && ext.x >= ext.z ? 0 : ext.y >= ext.z ? 1 : 2;
            if (notes)
                notes->push_back(
                    "no axis has two feet at one end and a head at the other; took "
                    "the longest extent, +" +
                    std::string(1, char('x' + best)) + ", as up");
        }
        axes.up = axis_vector(best, best_sign);
    }
    // Lateral: the horizontal direction of most spread (arms and legs spread sideways), taken
    // as the coordinate axis within 10 degrees of it, so axis-aligned scans stay aligned.
    const glm::vec3 h1 = glm::normalize(glm::cross(axes.up, std::abs(axes.up.x) < 0.9f
                                                                ? glm::vec3(1, 0, 0)
                                                                : glm::vec3(0, 1, 0))),
                    h2 = glm::cross(axes.up, h1);
    glm::dvec2 mean(0.0);
    for (const glm::vec3& p : samples) mean += glm::dvec2(glm::dot(p, h1), glm::dot(p, h2));
    mean /= double(samples.size());
    double c11 = 0, c12 = 0, c22 = 0;
    for (const glm::vec3& p : samples) {
        const glm::dvec2 q = glm::dvec2(glm::dot(p, h1), glm::dot(p, h2)) - mean;
        c11 += q.x * q.x, c12 += q.x * q.y, c22 += q.y * q.y;
    }
    const float angle = 0.5f * float(std::atan2(2.0 * c12, c11 - c22));
    glm::vec3 side = std::cos(angle) * h1 + std::sin(angle) * h2;
    for (int axis = 0; axis < 3; ++axis) {
        glm::vec3 a = axis_vector(axis, 1.0f);
        a -= glm::dot(a, axes.up) * axes.up;
        if (glm::length(a) > 0.5f && std::abs(glm::dot(glm::normalize(a), side)) > 0.985f)
            side = glm::normalize(a);
    }
    glm::vec3 depth = glm::cross(side, axes.up);
    // Forward: the feet (lowest 4 %) reach farther along it than the shins (10-20 %).
    float ymin = INFINITY, ymax = -INFINITY;
    for (const glm::vec3& p : samples)
        ymin = std::min(ymin, glm::dot(p, axes.up)), ymax = std::max(ymax, glm::dot(p, axes.up));
    double feet = 0, shins = 0;
    size_t nf = 0, ns = 0;
    for (const glm::vec3& p : samples) {
        const float t = (glm::dot(p, axes.up) - ymin) / (ymax - ymin);
        if (t < 0.04f) feet += glm::dot(p, depth), ++nf;
        if (t > 0.1f && t < 0.2f) shins += glm::dot(p, depth), ++ns;
    }
    if (nf && ns && feet / double(nf) < shins / double(ns)) depth = -depth;
    axes.forward = depth;
    axes.left = glm::cross(axes.up, axes.forward);
    return axes;
}

BodySamples to_body(const std::vector<glm::vec3>& samples, const BodyAxes& axes) {
    BodySamples body;
    body.points.reserve(samples.size());
    body.min = glm::vec3(INFINITY), body.max = glm::vec3(-INFINITY);
    for (const glm::vec3& p : samples) {
        body.points.push_back(axes.to_body(p));
        body.min = glm::min(body.min, body.points.back());
        body.max = glm::max(body.max, body.points.back());
    }
    body.height = body.max.y - body.min.y;
    // A sparse cloud needs coarser cells to stay connected: a few times the mean spacing of
    // points over a body's surface (about 0.6 height^2).
    body.cell = std::max(1.0f / kCellsPerHeight, 2.5f * std::sqrt(0.6f / float(samples.size()))) *
                body.height;
    return body;
}

bool find_feature_points(const BodySamples& body, const Rig& given, const BodyAxes& axes,
                         FeaturePoints* fp, std::string* error) {
    const Slices slices = make_slices(body);
    SliceGrid grid = make_grid(body);
    const float h = body.height;
    auto given_point = [&](const char* name, glm::vec3* out) {
        const glm::vec3* p = given.feature(name);
        if (p) *out = axes.to_body(*p);
        return p != nullptr;
    };

    LegsMeet meet;
    const bool crotch_given = given_point("crotch", &fp->crotch);
    if (!crotch_given) {
        if (!legs_merge(body, slices, grid, &meet, error)) return false;
        fp->crotch = pelvis_crotch(body, slices, grid, meet);
        fp->crotch_rule = fp->crotch.y > meet.crotch.y ? "pelvis_sections" : "legs_merge";
        if (glm::distance(fp->crotch, meet.crotch) > kDisagreement * h)
            fp->disagreements.push_back(
                {"crotch", fp->crotch_rule, "legs_merge", meet.crotch,
                 glm::distance(fp->crotch, meet.crotch) / h,
                 "the legs' sections are two thighs side by side up to the pelvis: they touch, or "
                 "their gap is narrower than the slices' cells"});
    }

    // Armpits: the torso's half-width on each side, from the crotch up, jumps where the arm
    // joins it. The torso is every blob overlapping its extent in the slice below (a sparse
    // cloud can break its ring into pieces), starting from those across the crotch.
    const size_t k0 = slices.at(fp->crotch.y + 0.05f * h);
    std::vector<float> width[2];
    std::vector<glm::vec2> centers;
    std::vector<size_t> ks;
    float lo = fp->crotch.x, hi = fp->crotch.x;
    for (size_t k = k0; k < slices.points.size(); ++k) {
        Blob torso;
        for (const Blob& b : grid.label(slices.points[k]))
            if (b.count * 50 >= slices.points[k].size() && b.xmax >= lo && b.xmin <= hi) {
                torso.count += b.count, torso.sum += b.sum;
                torso.xmin = std::min(torso.xmin, b.xmin),
                torso.xmax = std::max(torso.xmax, b.xmax);
            }
        if (!torso.count) continue;
        lo = torso.xmin, hi = torso.xmax;
        width[0].push_back(torso.xmax - fp->crotch.x);
        width[1].push_back(fp->crotch.x - torso.xmin);
        centers.push_back(torso.center());
        ks.push_back(k);
    }
    if (ks.size() < 2) {
        *error = "no torso found above the crotch";
        return false;
    }
    size_t armpit_index[2] = {1, 1};
    for (int s = 0; s < 2; ++s) {
        const char* armpit_name = s == 0 ? "armpit_left" : "armpit_right";
        const char* shoulder_name = s == 0 ? "shoulder_left" : "shoulder_right";
        const float sign = s == 0 ? 1.0f : -1.0f;
        if (!given_point(armpit_name, &fp->armpit[s])) {
            size_t jump = 0;
            // Wider by 4 % of the height at once, and still in the next slice.
            for (size_t i = 1; i + 1 < width[s].size() && !jump; ++i)
                if (std::min(width[s][i], width[s][i + 1]) - width[s][i - 1] > 0.04f * h) jump = i;
            if (!jump) {
                *error = std::string("no ") + (s == 0 ? "left" : "right") +
                         " arm found (the torso never widens suddenly on that side)";
                return false;
            }
            // The side of the torso is where the widening begins: below the jump, slices wider
            // by more than a cell than the one under them hold the arm's underside (a surface
            // more horizontal than 45 degrees), not the torso's side.
            size_t side = jump - 1;
            while (side > 0 && width[s][side] - width[s][side - 1] > body.cell) --side;
            fp->armpit[s] = {fp->crotch.x + sign * width[s][side], slices.y_of(ks[jump]),
                             centers[jump - 1].y};
        }
        armpit_index[s] = 1;  // the slice of the armpit (a given one too)
        while (armpit_index[s] + 1 < ks.size() &&
               slices.y_of(ks[armpit_index[s]]) < fp->armpit[s].y)
            ++armpit_index[s];
        if (!given_point(shoulder_name, &fp->shoulder[s])) {
            // Above the armpit the torso holds the arm until its top: the first slice no wider
            // than the torso below the armpit, or narrower at once by 4 % of the height (a head
            // wider than the torso above a T-posed arm), lies above the shoulder. The shoulder
            // point is the highest point below it in the column of the armpit, in the middle of
            // the column front to back a cell lower (the top of a flat shoulder is anywhere
            // along it).
            const float below = width[s][armpit_index[s] - 1];
            float limit = body.max.y;
            for (size_t i = armpit_index[s]; i < width[s].size(); ++i)
                if (width[s][i] <= below + body.cell || width[s][i] < width[s][i - 1] - 0.04f * h) {
                    limit = slices.y_of(ks[i]) + body.cell;
                    break;
                }
            glm::vec3 top = fp->armpit[s];
            for (const glm::vec3& p : body.points)
                if (std::abs(p.x - fp->armpit[s].x) < body.cell && p.y > top.y && p.y < limit)
                    top = p;
            fp->shoulder[s] = {fp->armpit[s].x, top.y,
                               column_middle(slices.points[slices.at(top.y - body.cell)],
                                             fp->armpit[s].x, body.cell)};
        }
    }

    // Checked against the armpits: a standing human's crotch lies at about 47 % of the height and
    // the armpits at 75 %, so at 63 % of the armpits' height (quaternius, mannequiny, CesiumMan:
    // 0.61-0.65). A big head lowers the first share, not the second: RobotExpressive's crotch lies
    // at 31 % of its height, below the 40 % no human's is under, but at 0.59 of its armpits'.
    // Below half the armpits' height the legs cannot have been told apart from the pelvis (thighs
    // fused into one section down to the knees): the crotch goes where the proportions put it.
    const float soles = body.min.y, armpits = 0.5f * (fp->armpit[0].y + fp->armpit[1].y) - soles;
    glm::vec3 proportional(fp->crotch.x, soles + 0.63f * armpits, 0.0f);
    proportional.z =
        column_middle(slices.points[slices.at(proportional.y)], proportional.x, body.cell);
    if (!crotch_given && fp->crotch.y - soles < 0.5f * armpits) {
        for (RigDisagreement& d : fp->disagreements) d.kept = "armpit_proportions";
        fp->disagreements.push_back(
            {"crotch", "armpit_proportions", fp->crotch_rule, fp->crotch,
             glm::distance(fp->crotch, proportional) / h,
             "below half the armpits' height, where no standing human's crotch lies"});
        fp->crotch = proportional;
        fp->crotch_rule = "armpit_proportions";
    } else if (glm::distance(fp->crotch, proportional) > kDisagreement * h) {
        fp->disagreements.push_back({"crotch", fp->crotch_rule, "armpit_proportions", proportional,
                                     glm::distance(fp->crotch, proportional) / h,
                                     "kept the geometry: proportions vary between bodies"});
    }
    return true;
}

std::vector<char> in_limb(const BodySamples& body, const FeaturePoints& fp, bool arm, int side,
                          const std::vector<glm::vec3>& points) {
    const float sign = side == 0 ? 1.0f : -1.0f;
    auto beyond = [&](const glm::vec3& p) {
        return arm ? sign * (p.x - fp.armpit[side].x) > 0.0f && p.y > fp.crotch.y
                   : p.y < fp.crotch.y && sign * (p.x - fp.crotch.x) > 0.0f;
    };
    // Voxels of the samples beyond the cut, flood-filled from those next to the cut.
    const glm::vec3 ext = body.max - body.min;
    const int n[3] = {int(ext.x / body.cell) + 1, int(ext.y / body.cell) + 1,
                      int(ext.z / body.cell) + 1};
    auto voxel = [&](const glm::vec3& p) {
        int i[3];
        for (int a = 0; a < 3; ++a)
            i[a] = std::clamp(int((p[a] - body.min[a]) / body.cell), 0, n[a] - 1);
        return (size_t(i[2]) * n[1] + i[1]) * n[0] + i[0];
    };
    std::vector<char> state(static_cast<size_t>(n[0]) * n[1] * n[2], 0);  // 1 occupied, 2 reached
    std::vector<size_t> stack;
    for (const glm::vec3& p : body.points) {
        if (!beyond(p)) continue;
        const size_t v = voxel(p);
        const bool seed = arm ? sign * (p.x - fp.armpit[side].x) < 2.0f * body.cell &&
                                    p.y > fp.armpit[side].y - body.cell &&
                                    p.y < fp.shoulder[side].y + body.cell
                              : fp.crotch.y - p.y < 2.0f * body.cell;
        if (seed && state[v] != 2) state[v] = 2, stack.push_back(v);
        if (!state[v]) state[v] = 1;
    }
    while (!stack.empty()) {
        const size_t v = stack.back();
        stack.pop_back();
        const int x = int(v % n[0]), y = int(v / n[0] % n[1]), z = int(v / n[0] / n[1]);
        for (int dz = -1; dz <= 1; ++dz)
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int a = x + dx, b = y + dy, c = z + dz;
                    if (a < 0 || b < 0 || c < 0 || a >= n[0] || b >= n[1] || c >= n[2]) continue;
                    const size_t w = (size_t(c) * n[1] + b) * n[0] + a;
                    if (state[w] == 1) state[w] = 2, stack.push_back(w);
                }
    }
    std::vector<char> out(points.size(), 0);
    for (size_t i = 0; i < points.size(); ++i)
        out[i] = beyond(points[i]) && state[voxel(points[i])] == 2;
    return out;
}

std::vector<glm::vec3> limb_samples(const BodySamples& body, const FeaturePoints& fp, bool arm,
                                    int side) {
    const std::vector<char> in = in_limb(body, fp, arm, side, body.points);
    std::vector<glm::vec3> out;
    for (size_t i = 0; i < in.size(); ++i)
        if (in[i]) out.push_back(body.points[i]);
    return out;
}

bool rig_body(const Rig& rig, BodyAxes* axes, FeaturePoints* fp, std::string* error) {
    const char* names[5] = {"crotch", "armpit_left", "armpit_right", "shoulder_left",
                            "shoulder_right"};
    const glm::vec3* p[5];
    for (int i = 0; i < 5; ++i)
        if (!(p[i] = rig.feature(names[i]))) {
            *error = std::string("the rig has no feature point \"") + names[i] + "\"";
            return false;
        }
    const glm::vec3 across = *p[3] - *p[4];
    if (!rig.up || !(glm::length(across) > 0) ||
        !(glm::length(glm::cross(across, *rig.up)) > 1e-6f * glm::length(across))) {
        *error = "the rig has no up axis, or its shoulder points coincide or lie along it";
        return false;
    }
    axes->up = glm::normalize(*rig.up);
    axes->forward = glm::normalize(glm::cross(across, axes->up));
    axes->left = glm::cross(axes->up, axes->forward);
    fp->crotch = axes->to_body(*p[0]);
    for (int s = 0; s < 2; ++s)
        fp->armpit[s] = axes->to_body(*p[1 + s]), fp->shoulder[s] = axes->to_body(*p[3 + s]);
    return true;
}

}  // namespace sweepskin::baker
