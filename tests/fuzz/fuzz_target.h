// What every fuzz target shares: the libFuzzer entry point each defines, and the check that turns
// a broken invariant into a finding. A target is built two ways: with libFuzzer (SWEEPSKIN_FUZZ,
// scripts/fuzz.sh) and, in every normal build, with replay.cpp's main, which runs it on the
// checked-in corpus and on the regression inputs (tests/fuzz/CMakeLists.txt).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size);

namespace sweepskin::fuzz {

// A finding past "no crash": reported, then abort(), which libFuzzer and the replay both catch.
#define SWEEPSKIN_FUZZ_CHECK(condition, what)                                           \
    do {                                                                                \
        if (!(condition)) {                                                             \
            std::fprintf(stderr, "fuzz invariant broken: %s (%s)\n", what, #condition); \
            std::abort();                                                               \
        }                                                                               \
    } while (0)

// An error message as the readers promise it: one sentence, naming the input, ending in a period.
inline bool one_sentence(const std::string& error, const std::string& name) {
    return error.rfind(name, 0) == 0 && !error.empty() && error.back() == '.' &&
           error.find('\n') == std::string::npos;
}

// The readers that take a path: `bytes` written to a file of this process with `extension`
// (their format is told by it or by the first bytes), its path returned.
std::string write_input(const uint8_t* data, size_t size, const char* extension);

}  // namespace sweepskin::fuzz
