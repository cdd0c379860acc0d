// Atomic output for tools and pipelines: the bytes go to a temporary file beside the target, which
// is renamed over the target only when complete and synced, so a failed or interrupted run never
// leaves a partial file and the previous one stays whole.
#pragma once

#include <string>

#include "sweepskin/export.h"

namespace sweepskin {

// Writes `contents` to `path` through the temporary `.NAME.sweepskin-tmp.PID.N` in the target's
// folder (NAME the target's file name, PID the writer's process id). A process killed before the
// rename leaves its temporary behind; a later write to the same target removes those of
// processes that no longer exist (those of live ones, and of other targets, are left alone).
// Returns false and sets `error` (one sentence naming the file) if creating, writing, syncing or
// renaming fails; the target is then untouched and the temporary removed.
SWEEPSKIN_RUNTIME_API bool write_file_atomically(const std::string& path,
                                                 const std::string& contents, std::string* error);

}  // namespace sweepskin
