// sweepskin: bake, pose, inspect, export, measure and render characters; one subcommand per job.
#include <cstdio>

#include "commands.h"

int main(int argc, char** argv) {
    CLI::App app{"sweepskin: ellipsoidal-sweep limbs and glTF skinning for characters"};
    app.require_subcommand(1);
    sweepskin::cli::add_bake_command(app);
    sweepskin::cli::add_pose_command(app);
    sweepskin::cli::add_inspect_command(app);
    sweepskin::cli::add_export_command(app);
    sweepskin::cli::add_quality_command(app);
    sweepskin::cli::add_render_command(app);
    sweepskin::cli::add_rig_command(app);
    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        return app.exit(e);
    } catch (const sweepskin::cli::CommandError& e) {
        std::fprintf(stderr, "sweepskin: %s\n", e.what());
        return 1;
    }
    return 0;
}
