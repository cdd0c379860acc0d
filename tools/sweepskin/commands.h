// Subcommands of the sweepskin tool. Each registers its options on the app and returns the
// callback state; the command runs from CLI11's callback and reports errors as one sentence.
#pragma once

#include <CLI/CLI.hpp>

namespace sweepskin::cli {

void add_bake_command(CLI::App& app);
void add_pose_command(CLI::App& app);
void add_inspect_command(CLI::App& app);
void add_export_command(CLI::App& app);
void add_quality_command(CLI::App& app);
void add_render_command(CLI::App& app);
void add_rig_command(CLI::App& app);

// Thrown by a command to end with a one-sentence error on stderr and exit code 1.
struct CommandError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

}  // namespace sweepskin::cli
