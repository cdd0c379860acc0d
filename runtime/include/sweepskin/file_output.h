// Atomic output for tools and pipelines: the bytes go to a temporary file beside the target, which
// is renamed over the target only when complete and synced, so a failed or interrupted run never
// leaves a partial file and the previous one stays whole.
#pragma once

#include <string>

namespace sweepskin {

// Returns false and sets `error` (one sentence naming the file) if writing or renaming fails.
bool write_file_atomically(const std::string& path, const std::string& contents,
                           std::string* error);

}  // namespace sweepskin
