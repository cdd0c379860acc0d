#include "sweepskin/file_output.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace sweepskin {

bool write_file_atomically(const std::string& path, const std::string& contents,
                           std::string* error) {
    const std::filesystem::path target(path);
    std::string temp =
        (target.parent_path() / ("." + target.filename().string() + ".XXXXXX")).string();
    if (target.parent_path().empty()) temp = "." + target.filename().string() + ".XXXXXX";
    const int fd = mkstemp(temp.data());
    if (fd < 0) {
        *error = path + ": cannot create the output file (" + std::strerror(errno) + ").";
        return false;
    }
    size_t written = 0;
    while (written < contents.size()) {
        const ssize_t n = ::write(fd, contents.data() + written, contents.size() - written);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        written += size_t(n);
    }
    const bool ok = written == contents.size() && ::fsync(fd) == 0;
    const int saved = errno;
    ::close(fd);
    if (!ok || std::rename(temp.c_str(), path.c_str()) != 0) {
        *error =
            path + ": cannot write the output file (" + std::strerror(ok ? errno : saved) + ").";
        std::remove(temp.c_str());
        return false;
    }
    // mkstemp creates the file 0600; give it the permissions a plain create would.
    const mode_t mask = ::umask(0);
    ::umask(mask);
    ::chmod(path.c_str(), 0666 & ~mask);
    return true;
}

}  // namespace sweepskin
