// One headless GL context for the whole test program, created on first use and current on the
// test thread; without one, GPU tests skip and say why.
#pragma once

#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sweepskin/gpu/context.h"

namespace sweepskin::testing {

// The context, or null with the reason none could be created.
const gpu::Context* gl_context(std::string* reason);

// The first `bytes` bytes of GL buffer `buffer` (the current context's), through
// GL_COPY_READ_BUFFER, which is left unbound.
std::vector<uint8_t> read_buffer(unsigned buffer, size_t bytes);

}  // namespace sweepskin::testing

#define SWEEPSKIN_SKIP_WITHOUT_GL()                               \
    do {                                                          \
        std::string reason_;                                      \
        if (!::sweepskin::testing::gl_context(&reason_))          \
            GTEST_SKIP() << "no OpenGL 4.3 context: " << reason_; \
    } while (0)
