// A headless OpenGL 4.3+ core context for tools, tests and servers that have no window: EGL's
// surfaceless platform (EGL_MESA_platform_surfaceless, which Mesa's llvmpipe and the GPU drivers
// offer), else the default EGL display. Nothing is drawn to a surface, so none is made; the
// compute backend only needs a current context. An application with a window uses its own
// context instead and never needs this.
#pragma once

#include <string>

#include "sweepskin/export.h"

namespace sweepskin::gpu {

class SWEEPSKIN_GPU_API Context {
  public:
    Context() = default;
    Context(Context&& other) noexcept;
    Context& operator=(Context&& other) noexcept;
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ~Context();  // destroys the context (and its pbuffer)

    // Creates a context and makes it current on the calling thread. On failure returns false with
    // one sentence in `error` saying which step failed (no EGL, no GL 4.3 core context, ...).
    static bool create(Context* out, std::string* error);

    // Makes the context current on the calling thread (a context is current on one thread at a
    // time).
    bool make_current() const;
    bool valid() const { return context_ != nullptr; }
    // GL_RENDERER and GL_VERSION, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa".
    const std::string& description() const { return description_; }

  private:
    void release();

    // EGLDisplay, EGLContext and EGLSurface (a 1x1 pbuffer where the driver cannot make a
    // context current without a surface), kept opaque so this header does not pull in EGL.
    void* display_ = nullptr;
    void* context_ = nullptr;
    void* surface_ = nullptr;
    std::string description_;
};

}  // namespace sweepskin::gpu
