// sweepskin-viewer: plays a character's clips in a window (GLFW) with the sweep, linear blend or
// dual quaternion deformer on the CPU or the GPU, overlays of the sweep model and per-limb shape
// controls, drawn by the library's render::Renderer as `sweepskin render` draws its pictures. Keys
// and mouse are listed in the window; `--screenshot FILE.png --frames N` draws N frames, saves
// the last and exits (for tests and docs).
#include <epoxy/gl.h>  // before GLFW, which then includes no GL header of its own
#define GLFW_INCLUDE_NONE
#include <GLFW/glfw3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>

#include <glm/geometric.hpp>
#include <glm/gtc/quaternion.hpp>

#include "character_drawing.h"
#include "commands.h"
#include "output_file.h"
#include "posed_character.h"
#include "sweepskin/asset.h"
#include "sweepskin/render/renderer.h"

namespace sweepskin::viewer {
namespace {

using cli::CommandError;

constexpr float kScrubSeconds = 1.0f / 30.0f;
constexpr float kScaleStep = 0.1f, kMuscleStep = 0.1f, kTwistStep = 30.0f, kDetailStep = 0.25f;
constexpr float kGlyphWidth = 6.0f;  // stb_easy_font's advance at scale 1, about
const char* const kHelp[] = {
    "space play  left/right scrub  [ ] speed  C clip  1 2 3 sweep/lbs/dqs  G cpu/gpu  "
    "drag orbit  wheel zoom",
    "K bones  E ellipsoids  B base  H heat  V volume  Tab limb  F/T fat/thin  U/J muscle  "
    "W/S twist",
    "L detail level  -/= its weight  X lattice-only/exact  R reset  Esc quit",
};
constexpr size_t kHelpLines = sizeof(kHelp) / sizeof(kHelp[0]);

struct Args {
    std::string input;
    cli::PoseOptions pose;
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
    Viewer(const Args& args, cli::CharacterFile&& character, GLFWwindow* window)
        : args_(args), options_(args.pose), window_(window), character_(std::move(character)) {
        std::string error;
        if (!render::Renderer::create(character_.asset.scene, &renderer_, &error))
            throw CommandError("The viewer cannot draw: " + error);
        overlays_ = cli::parse_overlays(args.overlays, character_.baked, args.input);
        make_posed(options_);
        options_.scales.clear();  // applied once; the controls carry them from now on
        twist_degrees_.assign(character_.asset.limbs.size(), 0.0f);
        // Per limb: each lattice level's detail weight, coarse first, then the residuals'.
        for (const Limb& limb : character_.asset.limbs) {
            size_t levels = 0;
            for (const DisplacementLayer& layer : limb.layers)
                levels = std::max(levels, layer.levels.size());
            detail_.emplace_back(levels + 1, 1.0f);
        }
        time_ =
            posed_->clip() >= 0 ? character_.asset.scene.clips[size_t(posed_->clip())].start : 0.0f;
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
        } catch (const CommandError& e) {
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
    void make_posed(const cli::PoseOptions& options) {
        posed_ = std::make_unique<cli::PosedCharacter>(character_, args_.input, options);
        drawing_ = std::make_unique<cli::CharacterDrawing>(renderer_, *posed_);
    }

    // The camera on the character's box in its first pose.
    void frame_camera() {
        posed_->pose_at(time_);
        glm::vec3 lo(1e30f), hi(-1e30f);
        posed_->extend_bounds(lo, hi);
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
        const int32_t clip = posed_->clip();
        if (!playing_ || clip < 0) return;
        const Clip& c = character_.asset.scene.clips[size_t(clip)];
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
            posed_->pose_at(time_);
        } catch (const CommandError& e) {
            message_ = e.what();
        }
        const render::View view =
            render::orbit_view(target_, distance_, yaw_, pitch_, float(width) / float(height),
                               ground_, ground_radius_);
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        drawing_->draw(*posed_, overlays_, view, uint32_t(width), uint32_t(height));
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
        const Scene& scene = character_.asset.scene;
        const int32_t clip = posed_->clip();
        const std::string& clip_name = clip >= 0 ? scene.clips[size_t(clip)].name : no_clip_;
        int n = std::snprintf(status_, sizeof status_, "%s   clip %s %.2f s x%.2g %s   %s %s",
                              file_name_.c_str(), clip_name.c_str(), double(time_), double(speed_),
                              playing_ ? "playing" : "paused", deformer_name(posed_->mode()),
                              posed_->backend() == cli::Backend::gpu ? "GPU" : "CPU");
        if (!character_.asset.limbs.empty() && n > 0 && size_t(n) < sizeof status_) {
            const LimbControls& c = posed_->shape().controls[limb_];
            const std::vector<float>& detail = detail_[limb_];
            const std::string level = level_ + 1 == detail.size()
                                          ? std::string("residual")
                                          : "level " + std::to_string(level_);
            n += std::snprintf(status_ + n, sizeof status_ - size_t(n),
                               "   %s   %s: scale %.1f muscle %.1f twist %.0f %s detail %.2f",
                               posed_->shape().keep_volume ? "volume kept" : "volume free",
                               character_.asset.limbs[limb_].name.c_str(), double(c.scale),
                               double(c.muscle), double(twist_degrees_[limb_]), level.c_str(),
                               double(detail[level_]));
        }
        if (!message_.empty() && n > 0 && size_t(n) < sizeof status_)
            std::snprintf(status_ + n, sizeof status_ - size_t(n), "   | %s", message_.c_str());
        return status_;
    }

    void toggle_backend() {
        const bool to_gpu = posed_->backend() == cli::Backend::cpu;
        cli::PoseOptions options = options_;
        options.backend = to_gpu ? "gpu" : "cpu";
        options.mode = deformer_name(posed_->mode());
        options.clip.clear();
        const std::vector<LimbControls> controls = posed_->shape().controls;
        const bool keep_volume = posed_->shape().keep_volume;
        const int32_t clip = posed_->clip();
        const auto motions = posed_->extra_motions;
        make_posed(options);
        for (size_t l = 0; l < detail_.size(); ++l) apply_detail(l);
        posed_->shape().controls = controls;
        posed_->shape().keep_volume = keep_volume;
        posed_->set_clip(clip);
        posed_->extra_motions = motions;
    }

    void toggle_overlay(bool* flag, bool needs_sweep) {
        if (needs_sweep && !character_.baked)
            throw CommandError("this overlay shows the sweep model: open a baked .sweep asset");
        *flag = !*flag;
    }

    // A limb's detail weights (detail_) drawn: its lattices re-evaluated through OpenSubdiv.
    void apply_detail(size_t limb) {
        const std::vector<float>& w = detail_[limb];
        posed_->set_detail(limb, std::vector<float>(w.begin(), w.end() - 1), w.back());
    }

    // The twist controls as extra motions: each limb's wrist or ankle about its lower bone.
    void update_twists() {
        posed_->extra_motions.clear();
        for (size_t l = 0; l < twist_degrees_.size(); ++l)
            if (twist_degrees_[l] != 0.0f)
                posed_->extra_motions.push_back({l, cli::LimbMotion::twist, twist_degrees_[l]});
    }

    void handle_key(int key) {
        const Scene& scene = character_.asset.scene;
        LimbControls* controls =
            character_.asset.limbs.empty() ? nullptr : &posed_->shape().controls[limb_];
        const auto need_limbs = [&] {
            if (!controls || !character_.baked)
                throw CommandError("shape controls act on sweep limbs: open a baked .sweep asset");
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
                const int32_t next = posed_->clip() + 1;
                posed_->set_clip(next < int32_t(scene.clips.size()) ? next : -1);
                time_ = posed_->clip() >= 0 ? scene.clips[size_t(posed_->clip())].start : 0.0f;
                break;
            }
            case GLFW_KEY_1:
                posed_->set_mode(Deformer::sweep);
                break;
            case GLFW_KEY_2:
                posed_->set_mode(Deformer::lbs);
                break;
            case GLFW_KEY_3:
                posed_->set_mode(Deformer::dqs);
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
                posed_->shape().keep_volume = !posed_->shape().keep_volume;
                break;
            case GLFW_KEY_TAB:
                need_limbs();
                limb_ = (limb_ + 1) % character_.asset.limbs.size();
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
                update_twists();
                break;
            case GLFW_KEY_R:
                need_limbs();
                *controls = LimbControls();
                twist_degrees_[limb_] = 0.0f;
                update_twists();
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
        if (!cli::write_file_atomically(args_.screenshot, render::encode_png(image), &error))
            throw CommandError(error);
        std::printf("wrote %s (%dx%d, frame %d)\n", args_.screenshot.c_str(), width, height,
                    args_.frames);
        return 0;
    }

    const Args& args_;
    cli::PoseOptions options_;
    GLFWwindow* window_;
    cli::CharacterFile character_;
    render::Renderer renderer_;
    std::unique_ptr<cli::PosedCharacter> posed_;
    std::unique_ptr<cli::CharacterDrawing> drawing_;
    cli::Overlays overlays_;
    float time_ = 0.0f, speed_ = 1.0f;
    bool playing_ = true;
    float yaw_ = 20.0f, pitch_ = 8.0f, distance_ = 1.0f, ground_ = 0.0f, ground_radius_ = 1.0f;
    glm::vec3 target_{0.0f};
    bool dragging_ = false;
    double cursor_x_ = 0.0, cursor_y_ = 0.0;
    size_t limb_ = 0;
    std::vector<float> twist_degrees_;        // per limb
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
        throw CommandError("--size '" + args.size +
                           "' is not of the form WIDTHxHEIGHT with each from 64 to 8192.");
    if (args.frames < 1) throw CommandError("--frames must be at least 1.");
    if (!args.screenshot.empty() && args.screenshot.size() < 4)
        throw CommandError("--screenshot " + args.screenshot + " must name a .png file.");
    cli::CharacterFile character = cli::load_character(args.input);
    // A glTF character opens with skinning unless told otherwise: the sweep needs a baked asset.
    if (!mode_given && !character.baked) args.pose.mode = "lbs";
    if (!glfwInit()) throw CommandError("GLFW cannot start: is there a display (DISPLAY)?");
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
    if (!window) throw CommandError("The display cannot open a window with OpenGL 4.3 core.");
    glfwMakeContextCurrent(window);
    glfwSwapInterval(args.screenshot.empty() ? 1 : 0);
    int code = 0;
    {
        Viewer viewer(args, std::move(character),
                      window);  // its GL objects go before the window and its context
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
    args.pose.mode = "sweep";
    app.add_option("input", args.input, "character file (.glb, .gltf) or baked .sweep asset")
        ->required();
    cli::add_pose_options(&app, args.pose);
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
    } catch (const cli::CommandError& e) {
        std::fprintf(stderr, "sweepskin-viewer: %s\n", e.what());
        return 1;
    }
}
