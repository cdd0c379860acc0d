#include "gl_context.h"

#include <cstdio>

#include <epoxy/gl.h>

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

std::vector<uint8_t> read_buffer(unsigned buffer, size_t bytes) {
    std::vector<uint8_t> out(bytes);
    glBindBuffer(GL_COPY_READ_BUFFER, buffer);
    glGetBufferSubData(GL_COPY_READ_BUFFER, 0, GLsizeiptr(bytes), out.data());
    glBindBuffer(GL_COPY_READ_BUFFER, 0);
    return out;
}

}  // namespace sweepskin::testing
