// One headless GL context for the whole test program, created on first use and current on the
// test thread; without one, GPU tests skip and say why.
#pragma once

#include <gtest/gtest.h>

#include <string>

#include "sweepskin/gpu/context.h"

namespace sweepskin::testing {

// The context, or null with the reason none could be created.
const gpu::Context* gl_context(std::string* reason);

}  // namespace sweepskin::testing

#define SWEEPSKIN_SKIP_WITHOUT_GL()                               \
    do {                                                          \
        std::string reason_;                                      \
        if (!::sweepskin::testing::gl_context(&reason_))          \
            GTEST_SKIP() << "no OpenGL 4.3 context: " << reason_; \
    } while (0)
