// `sweepskin render`: shaded pictures of a posed character through a headless GL context, one
// PNG per frame and optionally a labelled contact sheet of all of them.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iterator>

#include "commands.h"
#include "numbers.h"
#include "posed_character.h"
#include "sweepskin/file_output.h"
#include "sweepskin/gpu/context.h"
#include "sweepskin/render/character_drawing.h"
#include "sweepskin/render/renderer.h"

namespace sweepskin::cli {
namespace {

constexpr size_t kMaxFrames = 10000;
constexpr uint32_t kSheetColumns = 6;
constexpr uint32_t kMaxSheetSide = 16384;  // pixels
constexpr float kLabelScale = 2.0f;

struct RenderArgs {
    std::string input;
    PoseOptions pose;
    double time = 0.0;
    std::string frames;
    std::vector<std::string> overlays;
    std::string size = "480x640";
    std::string camera;
    std::string contact_sheet;
    std::string out;
};

struct Camera {
    float yaw = 20.0f, pitch = 8.0f, zoom = 1.0f;
    std::string joint;               // empty: the character's bounding box
    glm::vec3 up{0.0f, 1.0f, 0.0f};  // the character's up axis (a scan's own, e.g. +z)
};

// x, y, z with an optional sign: the unit vector along that axis, or false.
bool parse_axis(const std::string& text, glm::vec3* axis) {
    const bool negative = !text.empty() && text[0] == '-';
    const std::string name = text.substr(!text.empty() && (text[0] == '-' || text[0] == '+'));
    if (name.size() != 1 || name[0] < 'x' || name[0] > 'z') return false;
    *axis = glm::vec3(0.0f);
    (*axis)[name[0] - 'x'] = negative ? -1.0f : 1.0f;
    return true;
}

bool ends_with_png(const std::string& path) {
    if (path.size() < 4) return false;
    std::string tail = path.substr(path.size() - 4);
    std::transform(tail.begin(), tail.end(), tail.begin(),
                   [](char c) { return char(std::tolower(static_cast<unsigned char>(c))); });
    return tail == ".png";
}

// A:B:STEP -> A, A + STEP, ... up to B.
std::vector<float> parse_frames(const std::string& spec) {
    const std::vector<std::string> items = split(spec, ':');
    double a, b, step;
    if (items.size() != 3 || !parse_number(items[0], -kMaxFloat, kMaxFloat, &a) ||
        !parse_number(items[1], a, kMaxFloat, &b) ||
        !parse_number(items[2], 0.0, kMaxFloat, &step) || !(step > 0.0) ||
        (b - a) / step >= double(kMaxFrames))
        throw CommandError("--frames '" + spec +
                           "' is not of the form START:END:STEP with START <= END, STEP > 0 and "
                           "at most " +
                           std::to_string(kMaxFrames) + " frames.");
    std::vector<float> times;
    // A little slack so END is included despite rounding (0:1:0.1 gives 11 frames).
    for (size_t k = 0; a + double(k) * step <= b + 1e-9 * std::max(1.0, std::fabs(b)); ++k)
        times.push_back(float(a + double(k) * step));
    return times;
}

void parse_size(const std::string& spec, uint32_t* width, uint32_t* height) {
    unsigned w, h;
    char tail;
    if (std::sscanf(spec.c_str(), "%ux%u%c", &w, &h, &tail) != 2 || w < 16 || h < 16 || w > 8192 ||
        h > 8192)
        throw CommandError("--size '" + spec +
                           "' is not of the form WIDTHxHEIGHT with each from 16 to 8192.");
    *width = w, *height = h;
}

// yaw=DEG,pitch=DEG,zoom=F,joint=NAME,up=AXIS in any order, each optional.
Camera parse_camera(const std::string& spec) {
    Camera c;
    if (spec.empty()) return c;
    for (const std::string& item : split(spec, ',')) {
        const size_t eq = item.find('=');
        const std::string key = item.substr(0, eq),
                          value = eq == std::string::npos ? "" : item.substr(eq + 1);
        if (key == "joint" && !value.empty()) {
            c.joint = value;
            continue;
        }
        if (key == "up" && parse_axis(value, &c.up)) continue;
        // Yaw a turn either way; pitch short of straight up or down, where the view has no up;
        // zoom from a hundredth to a hundred times the framing.
        const struct {
            const char* key;
            float* field;
            double min, max;
        } numbers[] = {{"yaw", &c.yaw, -kMaxDegrees, kMaxDegrees},
                       {"pitch", &c.pitch, -89.0, 89.0},
                       {"zoom", &c.zoom, 0.01, 100.0}};
        const auto number = std::find_if(std::begin(numbers), std::end(numbers),
                                         [&](const auto& n) { return key == n.key; });
        double v;
        if (number == std::end(numbers) || !parse_number(value, number->min, number->max, &v))
            throw CommandError("--camera '" + spec +
                               "' is not a list of yaw=DEGREES (from -360 to 360), pitch=DEGREES "
                               "(from -89 to 89), zoom=FACTOR (from 0.01 to 100), joint=NAME and "
                               "up=AXIS (x, y or z, signed).");
        *number->field = float(v);
    }
    return c;
}

void write_png(const std::string& path, const render::Image& image) {
    std::string error;
    if (!write_file_atomically(path, render::encode_png(image), &error)) throw CommandError(error);
}

void run_render(const RenderArgs& args) {
    const CharacterFile character = load_character(args.input);
    const Scene& scene = character.asset.scene;
    const std::vector<float> times =
        args.frames.empty() ? std::vector<float>{float(args.time)} : parse_frames(args.frames);
    uint32_t width, height;
    parse_size(args.size, &width, &height);
    const Camera camera = parse_camera(args.camera);
    render::Overlays overlays;
    std::string unknown;
    if (!render::parse_overlays(args.overlays, &overlays, &unknown))
        throw CommandError("--overlay '" + unknown +
                           "' is none of skeleton, ellipsoids, base and heat.");
    if (overlays.of_sweep() && !character.baked)
        throw CommandError(args.input +
                           ": --overlay ellipsoids, base and heat show the sweep model, which "
                           "needs a baked .sweep asset.");
    if (args.out.empty() && args.contact_sheet.empty())
        throw CommandError("Nothing to write: give -o OUT.png|DIR or --contact-sheet FILE.png.");
    const bool single_file = ends_with_png(args.out);
    if (single_file && times.size() != 1)
        throw CommandError("-o " + args.out + " names one picture but --frames gives " +
                           std::to_string(times.size()) + ": give a directory.");
    const uint32_t columns = std::min<uint32_t>(kSheetColumns, uint32_t(times.size()));
    const uint32_t rows = uint32_t((times.size() + columns - 1) / columns);
    if (!args.contact_sheet.empty() && !ends_with_png(args.contact_sheet))
        throw CommandError("--contact-sheet " + args.contact_sheet + " must name a .png file.");
    if (!args.contact_sheet.empty() &&
        (uint64_t(rows) * height > kMaxSheetSide || uint64_t(columns) * width > kMaxSheetSide))
        throw CommandError("--contact-sheet: " + std::to_string(times.size()) + " frames of " +
                           args.size + " make a sheet over " + std::to_string(kMaxSheetSide) +
                           " pixels across or down; use fewer frames or a smaller --size.");
    const int32_t joint = camera.joint.empty() ? -1 : scene.skeleton.find(camera.joint);
    if (!camera.joint.empty() && joint < 0)
        throw CommandError(args.input + ": has no joint named '" + camera.joint + "'.");

    gpu::Context context;
    std::string error;
    if (!gpu::Context::create(&context, &error))
        throw CommandError("render needs an OpenGL 4.3 context: " + error);
    PosedCharacter posed(character, args.input, args.pose);

    // Frame the character over all frames, so the camera holds still while it moves.
    glm::vec3 lo(INFINITY), hi(-INFINITY), joint_position(0.0f);
    for (size_t k = 0; k < times.size(); ++k) {
        posed.pose_at(times[k]);
        posed.extend_bounds(lo, hi);
        if (k == 0 && joint >= 0) joint_position = glm::vec3(posed.pose().models[joint][3]);
    }
    if (!(lo.x <= hi.x)) throw CommandError(args.input + ": has no vertices to render.");
    // Into the world, where y is up: the rotation only permutes and flips axes, so the box
    // stays one.
    const glm::mat4 model = render::up_rotation(camera.up);
    const glm::vec3 a(model * glm::vec4(lo, 1.0f)), b(model * glm::vec4(hi, 1.0f));
    lo = glm::min(a, b), hi = glm::max(a, b);
    joint_position = glm::vec3(model * glm::vec4(joint_position, 1.0f));
    const float aspect = float(width) / float(height);
    const float distance =
        render::framing_distance(lo, hi, camera.yaw, camera.pitch, aspect) / camera.zoom;
    const glm::vec3 target = joint >= 0 ? joint_position : 0.5f * (lo + hi);
    render::View view = render::orbit_view(target, distance, camera.yaw, camera.pitch, aspect, lo.y,
                                           glm::length(hi - lo));
    view.model = model;
    render::OffscreenTarget offscreen;
    render::Renderer renderer;
    if (!render::OffscreenTarget::create(width, height, &offscreen, &error) ||
        !render::Renderer::create(scene, &renderer, &error))
        throw CommandError("render cannot draw: " + error);
    render::CharacterDrawing drawing(renderer, posed.drawn());

    if (!single_file && !args.out.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(args.out, ec);
        if (ec || !std::filesystem::is_directory(args.out))
            throw CommandError(args.out + ": cannot create the output directory (" +
                               (ec ? ec.message() : "a file is in the way") + ").");
    }
    render::Image sheet, frame;
    if (!args.contact_sheet.empty()) {
        sheet.width = columns * width, sheet.height = rows * height;
        sheet.rgba.assign(size_t(4) * sheet.width * sheet.height, 235);
    }
    const std::string clip_name =
        posed.clip() >= 0 ? scene.clips[size_t(posed.clip())].name + " " : std::string();
    for (size_t k = 0; k < times.size(); ++k) {
        posed.pose_at(times[k]);
        offscreen.bind();
        drawing.draw(posed.drawn(), overlays, view, width, height);
        offscreen.read(&frame);
        if (!args.out.empty()) {
            char name[32];
            std::snprintf(name, sizeof name, "frame_%03zu.png", k);
            write_png(single_file ? args.out : (std::filesystem::path(args.out) / name).string(),
                      frame);
        }
        if (args.contact_sheet.empty()) continue;
        char label[128];
        std::snprintf(label, sizeof label, "%s%.2f s", clip_name.c_str(), double(times[k]));
        renderer.draw_text(8.0f, float(height) - 8.0f - 7.0f * kLabelScale, label, kLabelScale,
                           glm::vec3(1.0f));
        offscreen.read(&frame);
        paste(frame, uint32_t(k % columns) * width, uint32_t(k / columns) * height, sheet);
    }
    if (!args.out.empty())
        std::printf("wrote %zu frame%s to %s\n", times.size(), times.size() == 1 ? "" : "s",
                    args.out.c_str());
    if (!args.contact_sheet.empty()) {
        write_png(args.contact_sheet, sheet);
        std::printf("wrote the contact sheet %s (%ux%u)\n", args.contact_sheet.c_str(), sheet.width,
                    sheet.height);
    }
}

}  // namespace

void add_render_command(CLI::App& app) {
    auto a = std::make_shared<RenderArgs>();
    a->pose.backend = "gpu";
    CLI::App* cmd = app.add_subcommand(
        "render", "Draw shaded pictures of a posed character (PNG, headless OpenGL)");
    cmd->add_option("input", a->input, "character file (.glb, .gltf) or baked .sweep asset")
        ->required();
    add_pose_options(cmd, a->pose);
    cmd->add_option("--time", a->time, "one frame at this time in seconds on the clip's timeline")
        ->check(number_from(-kMaxFloat, kMaxFloat));
    cmd->add_option("--frames", a->frames, "START:END:STEP: a frame every STEP seconds")
        ->excludes("--time");
    cmd->add_option("--overlay", a->overlays,
                    "skeleton, ellipsoids (key ellipsoids), base (sweep without displacement), "
                    "heat (displacement magnitude); comma-separated or repeated")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    cmd->add_option("--size", a->size, "picture size WIDTHxHEIGHT")->capture_default_str();
    cmd->add_option("--camera", a->camera,
                    "yaw=DEG,pitch=DEG,zoom=F,joint=NAME,up=AXIS: orbit and zoom (default "
                    "yaw=20, pitch=8; zoom on a joint for a close-up); up=z for a scan in its "
                    "own z-up coordinates (default y, glTF's)");
    cmd->add_option("--contact-sheet", a->contact_sheet,
                    "also write all frames, labelled, side by side into this .png");
    cmd->add_option("-o,--out", a->out,
                    "OUT.png for one frame, or a directory for frame_000.png, frame_001.png, ...");
    cmd->callback([a] { run_render(*a); });
}

}  // namespace sweepskin::cli
