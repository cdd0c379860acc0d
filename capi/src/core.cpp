// The library's version, the per-thread error, status names and the allocator hook.
#include <atomic>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>

#include "handles.h"

namespace sweepskin::c {
namespace {

void* default_allocate(void*, size_t size) {
    return std::aligned_alloc(kAlignment, (size + kAlignment - 1) / kAlignment * kAlignment);
}
void default_release(void*, void* memory) {
    std::free(memory);
}

sweepskin_allocator g_allocator = {sizeof(sweepskin_allocator), default_allocate, default_release,
                                   nullptr};
// Blocks from g_allocator not yet released: it may change only while there are none.
std::atomic<size_t> g_live_blocks{0};

// A trivial buffer, so that a thread's first use registers no destructor.
thread_local char t_error[1024];

}  // namespace

void* allocate(size_t size) {
    void* memory = g_allocator.allocate(g_allocator.user, size);
    if (!memory) {
        fail(SWEEPSKIN_OUT_OF_MEMORY, "sweepskin: the allocator returned no memory for %zu bytes.",
             size);
        return nullptr;
    }
    g_live_blocks.fetch_add(1, std::memory_order_relaxed);
    if (reinterpret_cast<uintptr_t>(memory) % kAlignment != 0) {
        release(memory);
        fail(SWEEPSKIN_INVALID_ARGUMENT,
             "sweepskin: the allocator returned memory that is not aligned to %zu bytes.",
             kAlignment);
        return nullptr;
    }
    return memory;
}

void release(void* memory) {
    if (!memory) return;
    g_allocator.release(g_allocator.user, memory);
    g_live_blocks.fetch_sub(1, std::memory_order_relaxed);
}

sweepskin_status fail(sweepskin_status status, const char* format, ...) {
    va_list args;
    va_start(args, format);
    std::vsnprintf(t_error, sizeof t_error, format, args);
    va_end(args);
    return status;
}

}  // namespace sweepskin::c

using namespace sweepskin::c;

const char* sweepskin_version(void) {
    return SWEEPSKIN_C_VERSION;
}

const char* sweepskin_last_error(void) {
    return t_error;
}

const char* sweepskin_status_name(sweepskin_status status) {
    switch (status) {
        case SWEEPSKIN_OK:
            return "OK";
        case SWEEPSKIN_INVALID_ARGUMENT:
            return "INVALID_ARGUMENT";
        case SWEEPSKIN_INVALID_HANDLE:
            return "INVALID_HANDLE";
        case SWEEPSKIN_FILE_ERROR:
            return "FILE_ERROR";
        case SWEEPSKIN_FORMAT_ERROR:
            return "FORMAT_ERROR";
        case SWEEPSKIN_OUT_OF_MEMORY:
            return "OUT_OF_MEMORY";
        case SWEEPSKIN_NOT_FOUND:
            return "NOT_FOUND";
        case SWEEPSKIN_UNSUPPORTED:
            return "UNSUPPORTED";
        case SWEEPSKIN_WRONG_STATE:
            return "WRONG_STATE";
        case SWEEPSKIN_GPU_ERROR:
            return "GPU_ERROR";
        case SWEEPSKIN_INTERNAL_ERROR:
            return "INTERNAL_ERROR";
    }
    return "?";
}

sweepskin_status sweepskin_set_allocator(const sweepskin_allocator* allocator) {
    if (g_live_blocks.load() != 0)
        return fail(SWEEPSKIN_WRONG_STATE,
                    "sweepskin_set_allocator: %zu blocks of the current allocator are still in "
                    "use; set it before creating any handle.",
                    g_live_blocks.load());
    if (!allocator) {
        g_allocator = {sizeof(sweepskin_allocator), default_allocate, default_release, nullptr};
        return SWEEPSKIN_OK;
    }
    if (allocator->struct_size < sizeof(sweepskin_allocator) || !allocator->allocate ||
        !allocator->release)
        return fail(SWEEPSKIN_INVALID_ARGUMENT,
                    "sweepskin_set_allocator: the allocator needs struct_size, allocate and "
                    "release.");
    g_allocator = *allocator;
    return SWEEPSKIN_OK;
}
