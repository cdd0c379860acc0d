#include "posed_character.h"

#include <algorithm>
#include <cmath>

#include "commands.h"
#include "numbers.h"
#include "sweepskin/asset.h"

namespace sweepskin::cli {

void add_pose_options(CLI::App* command, PoseOptions& o) {
    command->add_option("--clip", o.clip,
                        "clip name or index (default: no clip, the stored node pose)");
    command->add_flag("--bind", o.bind,
                      "start from the bind pose given by the inverse bind matrices");
    command
        ->add_option("--mode", o.mode,
                     "deformer: lbs (linear blend skinning), dqs (dual quaternion skinning) or "
                     "sweep (ellipsoidal sweep limbs; needs a .sweep asset)")
        ->capture_default_str()
        ->check(CLI::IsMember({"lbs", "dqs", "sweep"}));
    command
        ->add_option("--backend", o.backend,
                     "cpu (the runtime's jobs) or gpu (GL 4.3 compute shaders)")
        ->capture_default_str()
        ->check(CLI::IsMember({"cpu", "gpu"}));
    command
        ->add_option(
            "--scale", o.scales,
            "LIMB=FACTOR[,muscle=AMOUNT]: scale a sweep limb's moving ellipse (arm_left=1.2: "
            "20 % fatter), and bulge it mid-bone (muscle=0.3: 30 % more there)")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    command
        ->add_option("--detail", o.details,
                     "LIMB=W0,W1,...[,residual=R]: weigh a sweep limb's lattice levels (coarse "
                     "first; later levels take the last weight) and its residuals (default 1); "
                     "`all` for every limb, all=0,residual=0 for the base sweep")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    command->add_flag("--volume,!--no-volume", o.volume,
                      "sweep: bulge bent elbows and knees so each limb keeps its volume (the "
                      "default), or not");
    command->add_option("--pose-file", o.pose_file,
                        "POSE.json: {\"rotations\": [{\"joint\": NAME, \"axis\": [x, y, z], "
                        "\"degrees\": D}, ...]}, each applied as one --rotate, before --rotate");
    command
        ->add_option(
            "--rotate", o.rotations,
            "JOINT=x,y,z,DEG: rotate a joint about an axis of its local frame, after the clip")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    command
        ->add_option("--bend", o.bends,
                     "LIMB=DEG: bend a limb's elbow (forward) or knee (backward), after --rotate")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    command
        ->add_option("--flex", o.flexes,
                     "LIMB=DEG: bend a limb's elbow or knee as --bend does until DEG lie between "
                     "its bones, after --bend")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
    command
        ->add_option("--twist", o.twists,
                     "LIMB=DEG: turn a limb's wrist or ankle about the forearm or shin")
        ->expected(1)
        ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
}

namespace {

// The shape controls' ranges: from a hundredth to ten times the ellipse, and from nearly no
// flesh mid-bone to ten times more (--scale); detail weighed from none to ten times (--detail).
constexpr double kMinScale = 0.01, kMaxScale = 10.0, kMinMuscle = -0.99, kMaxMuscle = 10.0,
                 kMaxDetail = 10.0;

// The limbs that LIMB names (`all`: every one), or CommandError.
std::vector<size_t> named_limbs(const SweepAsset& asset, const std::string& name) {
    std::vector<size_t> out;
    for (size_t l = 0; l < asset.limbs.size(); ++l)
        if (name == "all" || asset.limbs[l].name == name) out.push_back(l);
    if (!out.empty()) return out;
    std::string names;
    for (const Limb& l : asset.limbs) names += (names.empty() ? "" : ", ") + l.name;
    throw CommandError(asset.scene.source + ": has no sweep limb '" + name + "' (limbs: " + names +
                       ").");
}

}  // namespace

void apply_scale(const SweepAsset& asset, const std::string& spec, SweepShape& shape) {
    const size_t eq = spec.find('=');
    const std::vector<std::string> items =
        split(eq == std::string::npos ? "" : spec.substr(eq + 1), ',');
    double factor = 0.0, muscle = 0.0;
    const bool parsed =
        eq != std::string::npos && items.size() <= 2 &&
        parse_number(items[0], kMinScale, kMaxScale, &factor) &&
        (items.size() == 1 || (items[1].rfind("muscle=", 0) == 0 &&
                               parse_number(items[1].substr(7), kMinMuscle, kMaxMuscle, &muscle)));
    if (!parsed)
        throw CommandError("--scale '" + spec +
                           "' is not of the form LIMB=FACTOR[,muscle=AMOUNT] with a factor " +
                           range_text(kMinScale, kMaxScale) + " and an amount " +
                           range_text(kMinMuscle, kMaxMuscle) + ".");
    for (size_t l : named_limbs(asset, spec.substr(0, eq))) {
        shape.controls[l].scale = float(factor);
        shape.controls[l].muscle = float(muscle);
    }
}

void apply_detail(const SweepAsset& asset, const std::string& spec, SweepRig& rig) {
    const size_t eq = spec.find('=');
    std::vector<float> levels;
    double residual = 1.0;
    bool parsed = eq != std::string::npos;
    for (const std::string& item : split(parsed ? spec.substr(eq + 1) : "", ',')) {
        const bool is_residual = item.rfind("residual=", 0) == 0;
        double w = 0.0;
        parsed = parsed && parse_number(is_residual ? item.substr(9) : item, 0.0, kMaxDetail, &w) &&
                 (is_residual || levels.size() < 32);
        if (is_residual)
            residual = w;
        else
            levels.push_back(float(w));
    }
    if (!parsed)
        throw CommandError("--detail '" + spec +
                           "' is not of the form LIMB=W0,W1,...[,residual=R] with at most 32 "
                           "weights, each " +
                           range_text(0.0, kMaxDetail) + ".");
    // Levels past the last weight given take it, so that LIMB=0 turns them all off.
    std::vector<float> weights(32, levels.empty() ? 1.0f : levels.back());
    std::copy(levels.begin(), levels.end(), weights.begin());
    std::string error;
    for (size_t l : named_limbs(asset, spec.substr(0, eq)))
        if (!set_detail(asset, rig, l, weights, float(residual), &error))
            throw CommandError(asset.scene.source + ": " + error + ".");
}

PosedCharacter::PosedCharacter(const CharacterFile& file, const std::string& input,
                               const PoseOptions& options)
    : input_(input), bind_(options.bind) {
    const SweepAsset& asset = file.asset;
    const Scene& scene = asset.scene;
    Deformer mode = Deformer::lbs;
    parse_deformer(options.mode, &mode);  // CLI11 admits only the deformers' names
    if (mode == Deformer::sweep && !file.baked)
        throw CommandError(
            input + ": --mode sweep needs a baked .sweep asset (run `sweepskin bake` first).");
    if (mode != Deformer::sweep &&
        (!options.scales.empty() || !options.details.empty() || options.volume != 0))
        throw CommandError(
            "--scale, --detail and --[no-]volume control the sweep deformer: use them with --mode "
            "sweep.");
    if (!options.clip.empty()) {
        clip_ = scene.find_clip(options.clip);
        if (clip_ < 0)
            throw CommandError(input + ": has no clip named or numbered '" + options.clip + "' (" +
                               std::to_string(scene.clips.size()) +
                               " clips; see `sweepskin inspect`).");
    }
    std::string error;
    std::shared_ptr<SweepRig> rig;
    if (file.baked) {
        rig = make_sweep_rig(asset, &error);
        if (!rig) throw CommandError(input + ": cannot draw its sweep: " + error + ".");
        for (const std::string& spec : options.details) apply_detail(asset, spec, *rig);
    }
    const render::Backend backend =
        options.backend == "gpu" ? render::Backend::gpu : render::Backend::cpu;
    if (!render::DeformedCharacter::create(asset, rig, mode, backend, &drawn_, &error))
        throw CommandError(input + ": " + error + ".");
    SweepShape& shape = drawn_.character().shape;
    shape.keep_volume = options.volume >= 0;
    for (const std::string& spec : options.scales) apply_scale(asset, spec, shape);
    if (!options.pose_file.empty()) rotations_ = read_pose_file(scene, options.pose_file);
    for (const std::string& r : options.rotations) rotations_.push_back(parse_rotation(scene, r));
    for (const std::string& b : options.bends)
        motions_.push_back(parse_limb_motion(asset, b, LimbMotion::bend));
    for (const std::string& f : options.flexes)
        motions_.push_back(parse_limb_motion(asset, f, LimbMotion::flex));
    for (const std::string& t : options.twists)
        motions_.push_back(parse_limb_motion(asset, t, LimbMotion::twist));
}

void PosedCharacter::pose_at(float time) {
    Character& character = drawn_.character();
    const SweepAsset& asset = *character.asset;
    if (!std::isfinite(time)) throw CommandError("--time must be a finite number of seconds.");
    ScenePose& pose = character.pose;
    if (bind_) {
        set_bind_pose_per_skin(asset.scene, pose);
        if (clip_ >= 0) sample(asset.scene.clips[size_t(clip_)], time, pose.locals, pose.weights);
    } else {
        pose_clip(character, clip_, time);
    }
    for (const JointRotation& r : rotations_) apply_rotation(r, pose);
    for (const LimbMotionSpec& m : motions_) apply_limb_motion(asset, m, pose);
    std::string error;
    if (!drawn_.deform(&error)) throw CommandError(input_ + ": " + error + ".");
}

const std::vector<float>& PosedCharacter::vertices() {
    const std::vector<float>& v = drawn_.vertices();
    if (v.empty() && drawn_.backend() == render::Backend::gpu)
        throw CommandError(input_ + ": the GPU backend's output cannot be read back.");
    return v;
}

}  // namespace sweepskin::cli
