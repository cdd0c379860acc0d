// Running the sweepskin tool and Node scripts from tests, in a fresh temporary directory.
#pragma once

#include <sys/wait.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

namespace sweepskin::testing {

// A single-quoted shell word.
inline std::string shell_word(const std::string& s) {
    std::string out = "'";
    for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
    return out + "'";
}

// Runs a shell command; returns its exit status, with stdout and stderr together in `output`.
inline int run(const std::string& command, std::string* output) {
    FILE* pipe = popen((command + " 2>&1").c_str(), "r");
    if (!pipe) return -1;
    output->clear();
    char buf[4096];
    for (size_t n; (n = std::fread(buf, 1, sizeof buf, pipe)) > 0;) output->append(buf, n);
    const int status = pclose(pipe);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `sweepskin ARGS` (the binary under test is SWEEPSKIN_BINARY).
inline int sweepskin(const std::string& args, std::string* output) {
    return run(shell_word(SWEEPSKIN_BINARY) + " " + args, output);
}

// `sweepskin bake` of the fixture `name` (in tests/data) into `out`, as sweepskin() runs it.
inline int bake_fixture(const std::string& name, const std::string& out, std::string* output) {
    return sweepskin("bake " + shell_word(std::string(SWEEPSKIN_TEST_DATA) + "/" + name) + " -o " +
                         shell_word(out),
                     output);
}

// A test fixture with a fresh temporary directory `dir_`, removed afterwards.
class TempDirTest : public ::testing::Test {
  protected:
    void SetUp() override {
        std::string pattern =
            (std::filesystem::temp_directory_path() / "sweepskin_test_XXXXXX").string();
        ASSERT_NE(mkdtemp(pattern.data()), nullptr) << std::strerror(errno);
        dir_ = pattern;
    }
    void TearDown() override {
        std::error_code ec;
        if (!dir_.empty()) std::filesystem::remove_all(dir_, ec);
    }
    std::filesystem::path dir_;
};

}  // namespace sweepskin::testing
