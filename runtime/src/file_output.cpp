#include "sweepskin/file_output.h"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <signal.h>
#include <unistd.h>

namespace sweepskin {

namespace {

// Removes the temporaries named `prefix`PID.* in `folder` whose writer is gone: a crash or a kill
// between create and rename leaves one. A live writer's (or one whose pid another process has
// taken since) is left alone; a folder that cannot be listed only means nothing is removed.
void remove_stale_temporaries(const std::filesystem::path& folder, const std::string& prefix) {
    std::error_code ec;
    for (std::filesystem::directory_iterator it(folder, ec), end; !ec && it != end;
         it.increment(ec)) {
        const std::string name = it->path().filename().string();
        if (name.compare(0, prefix.size(), prefix) != 0) continue;
        const char* digits = name.c_str() + prefix.size();
        char* rest = nullptr;
        const long pid = std::strtol(digits, &rest, 10);
        if (*digits < '0' || *digits > '9' || *rest != '.' || pid <= 0 || pid_t(pid) != pid)
            continue;
        if (::kill(pid_t(pid), 0) != 0 && errno == ESRCH) ::unlink(it->path().c_str());
    }
}

}  // namespace

bool write_file_atomically(const std::string& path, const std::string& contents,
                           std::string* error) {
    const std::filesystem::path target(path);
    const std::filesystem::path folder =
        target.parent_path().empty() ? std::filesystem::path(".") : target.parent_path();
    const std::string prefix = "." + target.filename().string() + ".sweepskin-tmp.";
    remove_stale_temporaries(folder, prefix);

    // Our pid keeps other processes off the name and the serial other calls of ours, so O_EXCL
    // fails only on a leftover of a dead process that had our pid; the mode is what a plain
    // create gives under the umask.
    static std::atomic<unsigned> serial{0};
    const std::string own_prefix = (folder / prefix).string() + std::to_string(::getpid()) + ".";
    std::string temp;
    int fd = -1;
    for (int attempt = 0; fd < 0 && attempt < 100; ++attempt) {
        temp = own_prefix + std::to_string(serial++);
        fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
        if (fd < 0 && errno != EEXIST) break;
    }
    if (fd < 0) {
        *error = path + ": cannot create the output file (" + std::strerror(errno) + ").";
        return false;
    }
    int failure = 0;  // errno of the first step that failed
    for (size_t written = 0; !failure && written < contents.size();) {
        const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
        if (n > 0)
            written += size_t(n);
        else if (n == 0)
            failure = EIO;
        else if (errno != EINTR)
            failure = errno;
    }
    if (!failure && ::fsync(fd) != 0) failure = errno;
    if (::close(fd) != 0 && !failure) failure = errno;
    if (!failure && std::rename(temp.c_str(), path.c_str()) != 0) failure = errno;
    if (failure) {
        ::unlink(temp.c_str());
        *error = path + ": cannot write the output file (" + std::strerror(failure) + ").";
        return false;
    }
    return true;
}

}  // namespace sweepskin
