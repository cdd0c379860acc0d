#include "gl_context.h"

#include <cstdio>

namespace sweepskin::testing {

const gpu::Context* gl_context(std::string* reason) {
    struct Made {
        gpu::Context context;
        std::string error;
        bool ok = false;
    };
    static const Made made = [] {
        Made m;
        m.ok = gpu::Context::create(&m.context, &m.error);
        if (m.ok) std::printf("GL: %s\n", m.context.description().c_str());
        return m;
    }();
    if (!made.ok) *reason = made.error;
    return made.ok ? &made.context : nullptr;
}

}  // namespace sweepskin::testing
