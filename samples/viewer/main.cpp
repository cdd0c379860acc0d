// sweepskin-viewer: plays a character's clips in a window (GLFW) with the sweep, linear blend or
// dual quaternion deformer on the CPU or the GPU, overlays of the sweep model and per-limb shape
// controls, drawn by the libraries as `sweepskin render` draws its pictures (sweepskin::render's
// DeformedCharacter and CharacterDrawing over the runtime's Character). Keys and mouse are listed
// in the window; `--screenshot FILE.png --frames N` draws N frames, saves the last and exits (for
// tests and docs).
#include <epoxy/gl.h>  // before GLFW, which then includes no GL header of its own
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "sweepskin/asset.h"
#include "sweepskin/file_output.h"
#include "sweepskin/gltf/load.h"
#include "sweepskin/limb_motion.h"
#include "sweepskin/render/character_drawing.h"
#include "sweepskin/render/deformed_character.h"
#include "sweepskin/render/renderer.h"

namespace sweepskin::viewer {
namespace {

// One sentence for the status line, or for stderr before the window opens.
struct ViewerError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

constexpr float kScrubSeconds = 1.0f / 30.0f;
constexpr float kScaleStep = 0.1f, kMuscleStep = 0.1f, kTwistStep = 30.0f, kBendStep = 15.0f,
                kDetailStep = 0.25f;
constexpr float kGlyphWidth = 6.0f;  // stb_easy_font's advance at scale 1, about
const char* const kHelp[] = {
    "space play  left/right scrub  [ ] speed  C clip  1 2 3 sweep/lbs/dqs  G cpu/gpu  "
    "drag orbit  wheel zoom",
    "K bones  E ellipsoids  B base  H heat  V volume  Tab limb  F/T fat/thin  U/J muscle  "
    "N/M bend  W/S twist",
    "L detail level  -/= its weight  X lattice-only/exact  R reset  Esc quit",
};
constexpr size_t kHelpLines = sizeof(kHelp) / sizeof(kHelp[0]);

struct Args {
    std::string input;
    std::string clip;  // name or index; empty: the first clip, if any
    bool bind = false;
    std::string mode = "sweep";
    std::string backend = "cpu";
    bool no_volume = false;
    std::string size = "1024x768";
    std::vector<std::string> overlays;
    std::string keys;  // pressed before the first frame
    std::string screenshot;
    int frames = 1;
};

// A --keys character as the GLFW key it stands for: letters, digits, space and brackets are
// their own codes in GLFW; '+' is Tab.
int scripted_key(char c) {
    if (c == '+') return GLFW_KEY_TAB;
    return c >= 'a' && c <= 'z' ? c - 'a' + 'A' : c;
}

class Viewer {
  public:
    Viewer(const Args& args, SweepAsset&& asset, bool baked, GLFWwindow* window)
        : args_(args), window_(window), asset_(std::move(asset)), baked_(baked) {
        std::string error;
        if (!render::Renderer::create(asset_.scene, &renderer_, &error))
            throw ViewerError("The viewer cannot draw: " + error);
        std::string unknown;
        if (!render::parse_overlays(args.overlays, &overlays_, &unknown))
            throw ViewerError("--overlay '" + unknown +
                              "' is none of skeleton, ellipsoids, base and heat.");
        if (overlays_.of_sweep() && !baked_)
            throw ViewerError(args.input +
                              ": --overlay ellipsoids, base and heat show the sweep "
                              "model, which needs a baked .sweep asset.");
        if (!args.clip.empty()) {
            clip_ = asset_.scene.find_clip(args.clip);
            if (clip_ < 0)
                throw ViewerError(args.input + ": has no clip named or numbered '" + args.clip +
                                  "'.");
        }
        Deformer mode = Deformer::lbs;
        parse_deformer(args.mode, &mode);  // CLI11 admits only the deformers' names
        if (mode == Deformer::sweep && !baked_)
            throw ViewerError(args.input + ": --mode sweep needs a baked .sweep asset.");
        if (baked_) {
            rig_ = make_sweep_rig(asset_, &error);
            if (!rig_) throw ViewerError(args.input + ": cannot draw its sweep: " + error + ".");
        }
        make_drawn(mode, args.backend == "gpu" ? render::Backend::gpu : render::Backend::cpu);
        shape().keep_volume = !args.no_volume;
        bend_degrees_.assign(asset_.limbs.size(), 0.0f);
        twist_degrees_.assign(asset_.limbs.size(), 0.0f);
        // Per limb: each lattice level's detail weight, coarse first, then the residuals'.
        for (const Limb& limb : asset_.limbs) {
            size_t levels = 0;
            for (const DisplacementLayer& layer : limb.layers)
                levels = std::max(levels, layer.levels.size());
            detail_.emplace_back(levels + 1, 1.0f);
        }
        time_ = clip_ >= 0 ? asset_.scene.clips[size_t(clip_)].start : 0.0f;
        frame_camera();
    }

    // Draws frames until the window closes, or the screenshot is taken. Returns the exit code.
    int run() {
        for (char c : args_.keys) {
            on_key(scripted_key(c), GLFW_PRESS);
            if (!message_.empty())
                std::fprintf(stderr, "sweepskin-viewer: key '%c': %s\n", c, message_.c_str());
        }
        double last = glfwGetTime();
        for (int frame = 1; !glfwWindowShouldClose(window_); ++frame) {
            const double now = glfwGetTime();
            // Screenshots advance a fixed 1/30 s per frame so they do not depend on the machine.
            advance(args_.screenshot.empty() ? float(now - last) : kScrubSeconds);
            last = now;
            draw();
            if (!args_.screenshot.empty() && frame >= args_.frames) return save_screenshot();
            glfwSwapBuffers(window_);
            glfwPollEvents();
        }
        return 0;
    }

    void on_key(int key, int action) {
        if (action == GLFW_RELEASE) return;
        message_.clear();
        try {
            handle_key(key);
        } catch (const ViewerError& e) {
            message_ = e.what();
        }
    }
    void on_mouse_button(int button, int action) {
        if (button == GLFW_MOUSE_BUTTON_LEFT) dragging_ = action == GLFW_PRESS;
        glfwGetCursorPos(window_, &cursor_x_, &cursor_y_);
    }
    void on_cursor(double x, double y) {
        if (dragging_) {
            yaw_ -= float(x - cursor_x_) * 0.4f;
            pitch_ = std::clamp(pitch_ + float(y - cursor_y_) * 0.4f, -85.0f, 85.0f);
        }
        cursor_x_ = x, cursor_y_ = y;
    }
    void on_scroll(double y) { distance_ *= std::pow(0.9f, float(y)); }

  private:
    SweepShape& shape() { return drawn_->character().shape; }

    // The character deformed by `mode` on `backend`, and its drawing.
    void make_drawn(Deformer mode, render::Backend backend) {
        auto drawn = std::make_unique<render::DeformedCharacter>();
        std::string error;
        if (!render::DeformedCharacter::create(asset_, rig_, mode, backend, drawn.get(), &error))
            throw ViewerError(args_.input + ": " + error + ".");
        drawn_ = std::move(drawn);
        drawing_ = std::make_unique<render::CharacterDrawing>(renderer_, *drawn_);
    }

    // The character at time_ on its clip (or its stored or bind pose), with the limbs' bends and
    // twists, deformed.
    void pose() {
        Character& c = drawn_->character();
        if (args_.bind) {
            set_bind_pose_per_skin(asset_.scene, c.pose);
            if (clip_ >= 0)
                sample(asset_.scene.clips[size_t(clip_)], time_, c.pose.locals, c.pose.weights);
        } else {
            pose_clip(c, clip_, time_);
        }
        for (size_t l = 0; l < asset_.limbs.size(); ++l) {
            if (bend_degrees_[l] != 0.0f)
                apply_limb_motion(asset_, l, LimbMotion::bend, bend_degrees_[l], c.pose);
            if (twist_degrees_[l] != 0.0f)
                apply_limb_motion(asset_, l, LimbMotion::twist, twist_degrees_[l], c.pose);
        }
        std::string error;
        if (!drawn_->deform(&error)) throw ViewerError(error);
    }

    // The camera on the character's box in its first pose.
    void frame_camera() {
        pose();
        glm::vec3 lo(1e30f), hi(-1e30f);
        drawn_->extend_bounds(lo, hi);
        if (!(lo.x <= hi.x)) lo = hi = glm::vec3(0.0f);
        int width, height;
        glfwGetFramebufferSize(window_, &width, &height);
        target_ = 0.5f * (lo + hi);
        ground_ = lo.y;
        ground_radius_ = std::max(glm::length(hi - lo), 1e-3f);
        distance_ = render::framing_distance(
            lo, hi, yaw_, pitch_, float(std::max(width, 1)) / float(std::max(height, 1)));
    }

    void advance(float seconds) {
        if (!playing_ || clip_ < 0) return;
        const Clip& c = asset_.scene.clips[size_t(clip_)];
        time_ += seconds * speed_;
        if (c.duration > 0.0f)
            time_ = c.start +
                    std::fmod(std::fmod(time_ - c.start, c.duration) + c.duration, c.duration);
    }

    void draw() {
        int width, height;
        glfwGetFramebufferSize(window_, &width, &height);
        if (width <= 0 || height <= 0) return;
        try {
            pose();
        } catch (const ViewerError& e) {
            message_ = e.what();
        }
        const render::View view =
            render::orbit_view(target_, distance_, yaw_, pitch_, float(width) / float(height),
                               ground_, ground_radius_);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        drawing_->draw(*drawn_, overlays_, view, uint32_t(width), uint32_t(height));
        // Text as large as the help lines fit the window's width.
        const float scale = std::clamp(float(width - 16) / (kGlyphWidth * 100.0f), 1.0f, 2.0f);
        const float line = 7.0f * scale + 6.0f;
        renderer_.draw_text(8.0f, 8.0f, status(), scale, glm::vec3(1.0f));
        for (size_t i = 0; i < kHelpLines; ++i)
            renderer_.draw_text(8.0f, float(height) - float(kHelpLines - i) * line, kHelp[i], scale,
                                glm::vec3(1.0f, 0.95f, 0.7f));
    }

    // The status line: file, clip and time, deformer and backend, the selected limb's controls.
    const char* status() {
        const Scene& scene = asset_.scene;
        const std::string& clip_name = clip_ >= 0 ? scene.clips[size_t(clip_)].name : no_clip_;
        int n = std::snprintf(status_, sizeof status_, "%s   clip %s %.2f s x%.2g %s   %s %s",
                              file_name_.c_str(), clip_name.c_str(), double(time_), double(speed_),
                              playing_ ? "playing" : "paused",
                              deformer_name(drawn_->character().deformer),
                              drawn_->backend() == render::Backend::gpu ? "GPU" : "CPU");
        if (!asset_.limbs.empty() && n > 0 && size_t(n) < sizeof status_) {
            const LimbControls& c = shape().controls[limb_];
            const std::vector<float>& detail = detail_[limb_];
            const std::string level = level_ + 1 == detail.size()
                                          ? std::string("residual")
                                          : "level " + std::to_string(level_);
            n += std::snprintf(status_ + n, sizeof status_ - size_t(n),
                               "   %s   %s: scale %.1f muscle %.1f bend %.0f twist %.0f %s detail "
                               "%.2f",
                               shape().keep_volume ? "volume kept" : "volume free",
                               asset_.limbs[limb_].name.c_str(), double(c.scale), double(c.muscle),
                               double(bend_degrees_[limb_]), double(twist_degrees_[limb_]),
                               level.c_str(), double(detail[level_]));
        }
        if (!message_.empty() && n > 0 && size_t(n) < sizeof status_)
            std::snprintf(status_ + n, sizeof status_ - size_t(n), "   | %s", message_.c_str());
        return status_;
    }

    // The other backend, with the same deformer, shape and detail.
    void toggle_backend() {
        const render::Backend backend =
            drawn_->backend() == render::Backend::cpu ? render::Backend::gpu : render::Backend::cpu;
        const Character kept = drawn_->character();
        make_drawn(kept.deformer, backend);
        drawn_->character().shape = kept.shape;
        for (size_t l = 0; l < detail_.size(); ++l) apply_detail(l);
    }

    void toggle_overlay(bool* flag, bool needs_sweep) {
        if (needs_sweep && !baked_)
            throw ViewerError("this overlay shows the sweep model: open a baked .sweep asset");
        *flag = !*flag;
    }

    // A limb's detail weights (detail_) drawn: its lattices re-evaluated through OpenSubdiv.
    void apply_detail(size_t limb) {
        const std::vector<float>& w = detail_[limb];
        std::string error;
        if (!drawn_->set_detail(limb, Span<const float>(w.data(), w.size() - 1), w.back(), &error))
            throw ViewerError(args_.input + ": " + error + ".");
    }

    // Switches the deformer; the sweep needs a baked asset.
    void set_mode(Deformer mode) {
        if (!set_deformer(drawn_->character(), mode))
            throw ViewerError("the sweep deformer needs a baked .sweep asset");
    }

    void handle_key(int key) {
        const Scene& scene = asset_.scene;
        LimbControls* controls = asset_.limbs.empty() ? nullptr : &shape().controls[limb_];
        const auto need_limbs = [&] {
            if (!controls || !baked_)
                throw ViewerError("shape controls act on sweep limbs: open a baked .sweep asset");
        };
        switch (key) {
            case GLFW_KEY_ESCAPE:
            case GLFW_KEY_Q:
                glfwSetWindowShouldClose(window_, GLFW_TRUE);
                break;
            case GLFW_KEY_SPACE:
                playing_ = !playing_;
                break;
            case GLFW_KEY_LEFT:
            case GLFW_KEY_RIGHT:
                playing_ = true;  // advance() wraps the time into the clip
                advance((key == GLFW_KEY_LEFT ? -kScrubSeconds : kScrubSeconds) / speed_);
                playing_ = false;
                break;
            case GLFW_KEY_LEFT_BRACKET:
                speed_ = std::max(speed_ / 2.0f, 1.0f / 16.0f);
                break;
            case GLFW_KEY_RIGHT_BRACKET:
                speed_ = std::min(speed_ * 2.0f, 16.0f);
                break;
            case GLFW_KEY_C: {
                // Every clip in turn, then none (the stored pose).
                const int32_t next = clip_ + 1;
                clip_ = next < int32_t(scene.clips.size()) ? next : -1;
                time_ = clip_ >= 0 ? scene.clips[size_t(clip_)].start : 0.0f;
                break;
            }
            case GLFW_KEY_1:
                set_mode(Deformer::sweep);
                break;
            case GLFW_KEY_2:
                set_mode(Deformer::lbs);
                break;
            case GLFW_KEY_3:
                set_mode(Deformer::dqs);
                break;
            case GLFW_KEY_G:
                toggle_backend();
                break;
            case GLFW_KEY_K:
                toggle_overlay(&overlays_.skeleton, false);
                break;
            case GLFW_KEY_E:
                toggle_overlay(&overlays_.ellipsoids, true);
                break;
            case GLFW_KEY_B:
                toggle_overlay(&overlays_.base, true);
                break;
            case GLFW_KEY_H:
                toggle_overlay(&overlays_.heat, true);
                break;
            case GLFW_KEY_V:  // the sweep's volume keeping off, or back on
                need_limbs();
                shape().keep_volume = !shape().keep_volume;
                break;
            case GLFW_KEY_TAB:
                need_limbs();
                limb_ = (limb_ + 1) % asset_.limbs.size();
                level_ = std::min(level_, detail_[limb_].size() - 1);
                break;
            case GLFW_KEY_L:
                need_limbs();
                level_ = (level_ + 1) % detail_[limb_].size();
                break;
            case GLFW_KEY_MINUS:
            case GLFW_KEY_EQUAL: {
                need_limbs();
                float& w = detail_[limb_][level_];
                w = std::clamp(w + (key == GLFW_KEY_EQUAL ? kDetailStep : -kDetailStep), 0.0f,
                               2.0f);
                apply_detail(limb_);
                break;
            }
            case GLFW_KEY_X: {  // every limb's residuals off, or back on
                need_limbs();
                const float residual = detail_[limb_].back() > 0.0f ? 0.0f : 1.0f;
                for (size_t l = 0; l < detail_.size(); ++l) {
                    detail_[l].back() = residual;
                    apply_detail(l);
                }
                break;
            }
            case GLFW_KEY_F:
            case GLFW_KEY_T:
                need_limbs();
                controls->scale = std::clamp(
                    controls->scale + (key == GLFW_KEY_F ? kScaleStep : -kScaleStep), 0.2f, 3.0f);
                break;
            case GLFW_KEY_U:
            case GLFW_KEY_J:
                need_limbs();
                controls->muscle =
                    std::clamp(controls->muscle + (key == GLFW_KEY_U ? kMuscleStep : -kMuscleStep),
                               -0.5f, 2.0f);
                break;
            case GLFW_KEY_W:
            case GLFW_KEY_S:
                need_limbs();
                twist_degrees_[limb_] += key == GLFW_KEY_W ? kTwistStep : -kTwistStep;
                break;
            case GLFW_KEY_N:
            case GLFW_KEY_M:
                need_limbs();
                bend_degrees_[limb_] += key == GLFW_KEY_N ? kBendStep : -kBendStep;
                break;
            case GLFW_KEY_R:
                need_limbs();
                *controls = LimbControls();
                bend_degrees_[limb_] = twist_degrees_[limb_] = 0.0f;
                std::fill(detail_[limb_].begin(), detail_[limb_].end(), 1.0f);
                apply_detail(limb_);
                break;
            default:
                break;
        }
    }

    int save_screenshot() {
        int width, height;
        glfwGetFramebufferSize(window_, &width, &height);
        glReadBuffer(GL_BACK);
        render::Image image;
        render::read_framebuffer(uint32_t(width), uint32_t(height), &image);
        std::string error;
        if (!write_file_atomically(args_.screenshot, render::encode_png(image), &error))
            throw ViewerError(error);
        std::printf("wrote %s (%dx%d, frame %d)\n", args_.screenshot.c_str(), width, height,
                    args_.frames);
        return 0;
    }

    const Args& args_;
    GLFWwindow* window_;
    SweepAsset asset_;
    bool baked_ = false;
    std::shared_ptr<SweepRig> rig_;  // baked assets only
    render::Renderer renderer_;
    std::unique_ptr<render::DeformedCharacter> drawn_;
    std::unique_ptr<render::CharacterDrawing> drawing_;
    render::Overlays overlays_;
    int32_t clip_ = -1;
    float time_ = 0.0f, speed_ = 1.0f;
    bool playing_ = true;
    float yaw_ = 20.0f, pitch_ = 8.0f, distance_ = 1.0f, ground_ = 0.0f, ground_radius_ = 1.0f;
    glm::vec3 target_{0.0f};
    bool dragging_ = false;
    double cursor_x_ = 0.0, cursor_y_ = 0.0;
    size_t limb_ = 0;
    std::vector<float> bend_degrees_, twist_degrees_;  // per limb
    std::vector<std::vector<float>> detail_;  // per limb: level weights, then the residuals'
    size_t level_ = 0;                        // the selected entry of detail_[limb_]
    std::string message_;
    const std::string no_clip_ = "(none)";
    const std::string file_name_ = std::filesystem::path(args_.input).filename().string();
    char status_[512] = {};
};

Viewer* viewer_of(GLFWwindow* window) {
    return static_cast<Viewer*>(glfwGetWindowUserPointer(window));
}

int run(Args args, bool mode_given) {
    unsigned width, height;
    char tail;
    if (std::sscanf(args.size.c_str(), "%ux%u%c", &width, &height, &tail) != 2 || width < 64 ||
        height < 64 || width > 8192 || height > 8192)
        throw ViewerError("--size '" + args.size +
                          "' is not of the form WIDTHxHEIGHT with each from 64 to 8192.");
    if (args.frames < 1) throw ViewerError("--frames must be at least 1.");
    if (!args.screenshot.empty() && args.screenshot.size() < 4)
        throw ViewerError("--screenshot " + args.screenshot + " must name a .png file.");
    SweepAsset asset;
    bool baked = false;
    std::string error;
    std::vector<std::string> warnings;
    if (!gltf::load_character(args.input, &asset, &baked, &error, &warnings))
        throw ViewerError(error);
    for (const std::string& w : warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    // A glTF character opens with skinning unless told otherwise: the sweep needs a baked asset.
    if (!mode_given && !baked) args.mode = "lbs";
    if (!glfwInit()) throw ViewerError("GLFW cannot start: is there a display (DISPLAY)?");
    struct Terminate {
        ~Terminate() { glfwTerminate(); }
    } terminate;
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 3);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_SAMPLES, 4);
    glfwWindowHint(GLFW_STENCIL_BITS, 8);
    glfwWindowHint(GLFW_DEPTH_BITS, 24);
    GLFWwindow* window = glfwCreateWindow(
        int(width), int(height), ("sweepskin viewer: " + args.input).c_str(), nullptr, nullptr);
    if (!window) throw ViewerError("The display cannot open a window with OpenGL 4.3 core.");
    glfwMakeContextCurrent(window);
    glfwSwapInterval(args.screenshot.empty() ? 1 : 0);
    int code = 0;
    {
        // Its GL objects go before the window and its context.
        Viewer viewer(args, std::move(asset), baked, window);
        glfwSetWindowUserPointer(window, &viewer);
        glfwSetKeyCallback(window, [](GLFWwindow* w, int key, int, int action, int) {
            viewer_of(w)->on_key(key, action);
        });
        glfwSetMouseButtonCallback(window, [](GLFWwindow* w, int button, int action, int) {
            viewer_of(w)->on_mouse_button(button, action);
        });
        glfwSetCursorPosCallback(
            window, [](GLFWwindow* w, double x, double y) { viewer_of(w)->on_cursor(x, y); });
        glfwSetScrollCallback(window,
                              [](GLFWwindow* w, double, double y) { viewer_of(w)->on_scroll(y); });
        code = viewer.run();
    }
    glfwDestroyWindow(window);
    return code;
}

}  // namespace
}  // namespace sweepskin::viewer

int main(int argc, char** argv) {
    using namespace sweepskin;
    CLI::App app{"sweepskin-viewer: play a character's clips with the sweep, LBS or DQS deformer"};
    viewer::Args args;
    app.add_option("input", args.input, "character file (.glb, .gltf) or baked .sweep asset")
        ->required();
    app.add_option("--clip", args.clip, "clip name or index (default: the stored node pose)");
    app.add_flag("--bind", args.bind,
                 "start from the bind pose given by the inverse bind matrices");
    app.add_option("--mode", args.mode,
                   "deformer: sweep (a .sweep asset's default), lbs or dqs (keys 1 2 3)")
        ->capture_default_str()
        ->check(CLI::IsMember({"lbs", "dqs", "sweep"}));
    app.add_option("--backend", args.backend, "cpu or gpu (key G)")
        ->capture_default_str()
        ->check(CLI::IsMember({"cpu", "gpu"}));
    app.add_flag("--no-volume", args.no_volume,
                 "the plain sweep, without keeping each limb's volume (key V)");
    app.add_option("--overlay", args.overlays,
                   "skeleton, ellipsoids, base, heat at start (keys K E B H toggle them)")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    app.add_option("--size", args.size, "window size WIDTHxHEIGHT")->capture_default_str();
    app.add_option("--keys", args.keys,
                   "keys to press before the first frame, e.g. G3KF (letters, digits, space, "
                   "[ ], + for Tab)");
    app.add_option("--screenshot", args.screenshot,
                   "draw --frames frames, save the last as this .png and exit");
    app.add_option("--frames", args.frames, "frames to draw before the screenshot")
        ->capture_default_str();
    try {
        app.parse(argc, argv);
        return viewer::run(args, app.count("--mode") > 0);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const viewer::ViewerError& e) {
        std::fprintf(stderr, "sweepskin-viewer: %s\n", e.what());
        return 1;
    }
}
