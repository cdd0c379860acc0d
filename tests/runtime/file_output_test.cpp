// Atomic output under faults: a full disk, a read-only folder and a writer killed mid-write keep
// the previous file whole and leave no half-written file under the output's name; a killed
// writer's temporary carries its pid and is removed by a later write once that process is gone.
#include "sweepskin/file_output.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

namespace sweepskin {
namespace {

namespace fs = std::filesystem;

// Where a writer may put this many bytes before the kernel refuses more (RLIMIT_FSIZE): far
// less than the writes below, so each fails part way through its temporary.
constexpr rlim_t kFileSizeLimit = 4096;

// A fresh folder with an output file that holds kPrevious, removed afterwards.
class FileOutput : public ::testing::Test {
  protected:
    static constexpr const char* kPrevious = "the previous output\n";

    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "sweepskin_output_XXXXXX").string();
        ASSERT_NE(mkdtemp(pattern.data()), nullptr) << std::strerror(errno);
        dir_ = pattern;
        target_ = (dir_ / "out.json").string();
        std::string error;
        ASSERT_TRUE(write_file_atomically(target_, kPrevious, &error)) << error;
    }
    void TearDown() override {
        std::error_code ec;
        fs::permissions(dir_, fs::perms::owner_all, ec);
        fs::remove_all(dir_, ec);
    }

    std::string target_contents() const {
        std::ifstream in(target_, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), {});
    }
    // The folder's files other than the target, sorted.
    std::vector<std::string> leftovers() const {
        std::vector<std::string> out;
        for (const fs::directory_entry& e : fs::directory_iterator(dir_))
            if (e.path().filename() != "out.json") out.push_back(e.path().filename().string());
        std::sort(out.begin(), out.end());
        return out;
    }
    // The beginning of the temporaries' names of `target` by the writer with process id `pid`.
    static std::string temporary_of(const std::string& target, pid_t pid) {
        return "." + target + ".sweepskin-tmp." + std::to_string(pid) + ".";
    }
    void touch(const std::string& name) const { std::ofstream((dir_ / name).string()) << "x"; }

    fs::path dir_;
    std::string target_;
};

// The process id of a process that has exited and been reaped.
pid_t gone_process() {
    const pid_t pid = fork();
    if (pid == 0) _exit(0);
    waitpid(pid, nullptr, 0);
    return pid;
}

// Runs `child` in a forked process and returns its exit status (-1 if it did not exit).
template <typename F>
int in_child(F child) {
    const pid_t pid = fork();
    if (pid == 0) _exit(child());
    int status = 0;
    if (waitpid(pid, &status, 0) != pid || !WIFEXITED(status)) return -1;
    return WEXITSTATUS(status);
}

void limit_file_size() {
    const rlimit limit = {kFileSizeLimit, kFileSizeLimit};
    setrlimit(RLIMIT_FSIZE, &limit);
}

// A full disk, as the kernel reports a file past the size limit (EFBIG, SIGXFSZ ignored): the
// write fails with the sentence, the previous file stays whole, and the temporary is removed.
TEST_F(FileOutput, FullDiskKeepsThePreviousFileAndNoTemporary) {
    const int status = in_child([&] {
        limit_file_size();
        std::signal(SIGXFSZ, SIG_IGN);
        std::string error;
        if (write_file_atomically(target_, std::string(1 << 20, 'n'), &error)) return 1;
        return error == target_ + ": cannot write the output file (" + std::strerror(EFBIG) + ")."
                   ? 0
                   : 2;
    });
    EXPECT_EQ(status, 0);
    EXPECT_EQ(target_contents(), kPrevious);
    EXPECT_EQ(leftovers(), std::vector<std::string>{});
}

// A folder the writer may not write into: as root, which permissions do not bind, the child
// writes as the unprivileged user `nobody` (65534).
TEST_F(FileOutput, ReadOnlyFolderKeepsThePreviousFile) {
    fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec | fs::perms::group_read |
                              fs::perms::group_exec | fs::perms::others_read |
                              fs::perms::others_exec);
    const int status = in_child([&] {
        if (geteuid() == 0 && (setgid(65534) != 0 || setuid(65534) != 0)) return 77;
        std::string error;
        if (write_file_atomically(target_, "new", &error)) return 1;
        return error == target_ + ": cannot create the output file (" + std::strerror(EACCES) + ")."
                   ? 0
                   : 2;
    });
    if (status == 77) GTEST_SKIP() << "running as root, and the user nobody cannot be taken on";
    EXPECT_EQ(status, 0);
    EXPECT_EQ(target_contents(), kPrevious);
    EXPECT_EQ(leftovers(), std::vector<std::string>{});
}

// The size limit's SIGXFSZ turned into SIGKILL: the writer dies in the middle of writing its
// temporary, as under `kill -9` or the OOM killer, but at a known point.
void die_of_sigkill(int) {
    std::raise(SIGKILL);
}

TEST_F(FileOutput, KilledWriterLeavesItsTemporaryUntilItIsGone) {
    const pid_t child = fork();
    ASSERT_GE(child, 0) << std::strerror(errno);
    if (child == 0) {
        limit_file_size();
        std::signal(SIGXFSZ, die_of_sigkill);
        std::string error;
        write_file_atomically(target_, std::string(1 << 20, 'n'), &error);
        _exit(1);  // not reached
    }
    // Dead but not reaped: the process still exists, as a zombie.
    siginfo_t info = {};
    ASSERT_EQ(waitid(P_PID, id_t(child), &info, WEXITED | WNOWAIT), 0) << std::strerror(errno);
    ASSERT_EQ(info.si_code, CLD_KILLED);
    ASSERT_EQ(info.si_status, SIGKILL);
    const std::vector<std::string> left = leftovers();
    ASSERT_EQ(left.size(), 1u);
    EXPECT_EQ(left[0].rfind(temporary_of("out.json", child), 0), 0u) << left[0];
    EXPECT_EQ(fs::file_size(dir_ / left[0]), kFileSizeLimit);
    EXPECT_EQ(target_contents(), kPrevious);

    std::string error;
    ASSERT_TRUE(write_file_atomically(target_, "second", &error)) << error;
    EXPECT_EQ(leftovers(), left);
    ASSERT_EQ(waitpid(child, nullptr, 0), child);
    ASSERT_TRUE(write_file_atomically(target_, "third", &error)) << error;
    EXPECT_EQ(leftovers(), std::vector<std::string>{});
    EXPECT_EQ(target_contents(), "third");
}

// A write removes only its own target's leftovers, and only those of processes that are gone.
TEST_F(FileOutput, LeftoversOfLiveWritersAndOtherTargetsStay) {
    const pid_t gone = gone_process();
    const std::string live = temporary_of("out.json", getpid()) + "7",
                      other_target = temporary_of("other.json", gone) + "7",
                      not_a_pid = ".out.json.sweepskin-tmp.x1.7";
    for (const std::string& name :
         {live, other_target, not_a_pid, temporary_of("out.json", gone) + "7"})
        touch(name);
    std::string error;
    ASSERT_TRUE(write_file_atomically(target_, "new", &error)) << error;
    std::vector<std::string> expected = {live, other_target, not_a_pid};
    std::sort(expected.begin(), expected.end());
    EXPECT_EQ(leftovers(), expected);
    EXPECT_EQ(target_contents(), "new");
}

}  // namespace
}  // namespace sweepskin
