// The C API's memory: an instance takes exactly sweepskin_instance_size's bytes from the
// allocator (none in place) and cpp_bytes from operator new, a file's bytes go through the
// allocator while it loads, frames allocate nothing anywhere, and an allocator out of memory is
// a status. This program replaces the global operator new to count and size its blocks.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <new>
#include <vector>

#include "sweepskin/sweepskin.h"

namespace {
std::atomic<size_t> g_news{0};
std::atomic<long long> g_new_bytes{0};  // live bytes from operator new
constexpr size_t kHeader = 16;          // each block's size, before it
}  // namespace

void* operator new(size_t size) {
    g_news.fetch_add(1, std::memory_order_relaxed);
    g_new_bytes.fetch_add((long long)size, std::memory_order_relaxed);
    if (void* p = std::malloc(size + kHeader)) {
        *static_cast<size_t*>(p) = size;
        return static_cast<char*>(p) + kHeader;
    }
    throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
    if (!p) return;
    char* block = static_cast<char*>(p) - kHeader;
    g_new_bytes.fetch_sub((long long)*reinterpret_cast<size_t*>(block), std::memory_order_relaxed);
    std::free(block);
}
void operator delete(void* p, size_t) noexcept {
    operator delete(p);
}

namespace {

using sweepskin_c::Owned;

const char* const kSweep = SWEEPSKIN_TEST_DATA "/RiggedFigure.v3.sweep";

// An allocator that counts what it gives and can be told to give nothing. Its own list is
// reserved up front, so that it adds nothing to what operator new counts.
struct Counting {
    Counting() { blocks.reserve(1024); }
    size_t calls = 0, live_blocks = 0, live_bytes = 0, peak_bytes = 0;
    bool refuse = false;
    std::vector<std::pair<void*, size_t>> blocks;
};
void* counting_allocate(void* user, size_t size) {
    Counting& c = *static_cast<Counting*>(user);
    ++c.calls;
    if (c.refuse) return nullptr;
    void* p = std::aligned_alloc(16, (size + 15) / 16 * 16);
    c.blocks.push_back({p, size});
    ++c.live_blocks;
    c.live_bytes += size;
    c.peak_bytes = std::max(c.peak_bytes, c.live_bytes);
    return p;
}
void counting_release(void* user, void* memory) {
    Counting& c = *static_cast<Counting*>(user);
    for (auto& [p, size] : c.blocks)
        if (p == memory) {
            --c.live_blocks;
            c.live_bytes -= size;
            p = nullptr;
        }
    std::free(memory);
}

class CApiMemory : public ::testing::Test {
  protected:
    void SetUp() override {
        sweepskin_allocator allocator = {sizeof(sweepskin_allocator), counting_allocate,
                                         counting_release, &counting_};
        ASSERT_EQ(sweepskin_set_allocator(&allocator), SWEEPSKIN_OK) << sweepskin_last_error();
    }
    void TearDown() override {
        EXPECT_EQ(counting_.live_blocks, 0u);
        EXPECT_EQ(sweepskin_set_allocator(nullptr), SWEEPSKIN_OK);
    }
    Counting counting_;
};

TEST_F(CApiMemory, AFilesBytesGoThroughTheAllocatorWhileItLoads) {
    std::ifstream in(kSweep, std::ios::binary | std::ios::ate);
    const size_t file_size = size_t(in.tellg());
    sweepskin_asset* asset = nullptr;
    ASSERT_EQ(sweepskin_asset_load_file(kSweep, &asset), SWEEPSKIN_OK);
    EXPECT_GE(counting_.peak_bytes, file_size);
    EXPECT_EQ(counting_.live_blocks, 1u);  // the handle only
    EXPECT_EQ(sweepskin_set_allocator(nullptr), SWEEPSKIN_WRONG_STATE);
    ASSERT_EQ(sweepskin_asset_destroy(asset), SWEEPSKIN_OK);
}

TEST_F(CApiMemory, AnInstanceTakesTheBytesItsSizeSays) {
    sweepskin_asset* raw = nullptr;
    ASSERT_EQ(sweepskin_asset_load_file(kSweep, &raw), SWEEPSKIN_OK);
    const Owned<sweepskin_asset> asset(raw);
    size_t bytes = 0, cpp_bytes = 0;
    ASSERT_EQ(sweepskin_instance_size(asset.get(), &bytes, &cpp_bytes), SWEEPSKIN_OK);
    EXPECT_GT(cpp_bytes, 0u);

    const size_t allocator_before = counting_.live_bytes;
    const long long new_before = g_new_bytes.load();
    sweepskin_instance* instance = nullptr;
    ASSERT_EQ(sweepskin_instance_create(asset.get(), nullptr, &instance), SWEEPSKIN_OK);
    EXPECT_EQ(counting_.live_bytes - allocator_before, bytes);
    EXPECT_EQ(g_new_bytes.load() - new_before, (long long)cpp_bytes);
    ASSERT_EQ(sweepskin_instance_destroy(instance), SWEEPSKIN_OK);
    EXPECT_EQ(counting_.live_bytes, allocator_before);
    EXPECT_EQ(g_new_bytes.load(), new_before);

    std::vector<unsigned char> memory(bytes + 16);
    void* aligned = memory.data() + (16 - reinterpret_cast<uintptr_t>(memory.data()) % 16) % 16;
    const size_t calls = counting_.calls;
    const long long new_in_place = g_new_bytes.load();
    ASSERT_EQ(sweepskin_instance_create_in_place(asset.get(), nullptr, aligned, bytes, &instance),
              SWEEPSKIN_OK);
    EXPECT_EQ(counting_.calls, calls);
    EXPECT_EQ(g_new_bytes.load() - new_in_place, (long long)cpp_bytes);
    ASSERT_EQ(sweepskin_instance_destroy(instance), SWEEPSKIN_OK);
    EXPECT_EQ(g_new_bytes.load(), new_in_place);
}

TEST_F(CApiMemory, FramesAllocateNothing) {
    sweepskin_asset* raw = nullptr;
    ASSERT_EQ(sweepskin_asset_load_file(kSweep, &raw), SWEEPSKIN_OK);
    const Owned<sweepskin_asset> asset(raw);
    sweepskin_asset_info info;
    sweepskin_asset_info_init(&info);
    ASSERT_EQ(sweepskin_asset_get_info(asset.get(), &info), SWEEPSKIN_OK);
    sweepskin_scratch* scratch = nullptr;
    ASSERT_EQ(sweepskin_scratch_create(asset.get(), &scratch), SWEEPSKIN_OK);
    const Owned<sweepskin_scratch> owned_scratch(scratch);
    std::vector<float> out(6 * info.vertex_count);
    for (const sweepskin_deformer deformer :
         {SWEEPSKIN_DEFORMER_LBS, SWEEPSKIN_DEFORMER_DQS, SWEEPSKIN_DEFORMER_SWEEP}) {
        sweepskin_instance_desc desc;
        sweepskin_instance_desc_init(&desc);
        desc.deformer = deformer;
        sweepskin_instance* instance = nullptr;
        ASSERT_EQ(sweepskin_instance_create(asset.get(), &desc, &instance), SWEEPSKIN_OK);
        const Owned<sweepskin_instance> owned(instance);
        sweepskin_limb_controls controls;
        sweepskin_limb_controls_init(&controls);
        controls.scale = 1.2f;
        const size_t news = g_news.load(), calls = counting_.calls;
        for (int f = 0; f < 20; ++f) {
            ASSERT_EQ(sweepskin_instance_pose_clip(instance, 0, float(f) / 20.0f), SWEEPSKIN_OK);
            ASSERT_EQ(sweepskin_instance_set_limb_controls(instance, 0, &controls), SWEEPSKIN_OK);
            ASSERT_EQ(sweepskin_instance_set_keep_volume(instance, f % 2), SWEEPSKIN_OK);
            ASSERT_EQ(sweepskin_instance_update(instance, scratch), SWEEPSKIN_OK);
            ASSERT_EQ(sweepskin_instance_deform(instance, scratch, out.data(), out.size() * 4, 0,
                                                info.vertex_count),
                      SWEEPSKIN_OK);
            // A refused call allocates nothing either.
            ASSERT_EQ(
                sweepskin_instance_deform(instance, scratch, out.data(), 4, 0, info.vertex_count),
                SWEEPSKIN_INVALID_ARGUMENT);
        }
        EXPECT_EQ(g_news.load(), news) << "deformer " << deformer;
        EXPECT_EQ(counting_.calls, calls);
    }
}

TEST_F(CApiMemory, AnAllocatorOutOfMemoryIsAStatus) {
    counting_.refuse = true;
    sweepskin_asset* asset = nullptr;
    EXPECT_EQ(sweepskin_asset_load_file(kSweep, &asset), SWEEPSKIN_OUT_OF_MEMORY);
    EXPECT_NE(std::string(sweepskin_last_error()).find("no memory"), std::string::npos);
    EXPECT_EQ(asset, nullptr);
    counting_.refuse = false;
    ASSERT_EQ(sweepskin_asset_load_file(kSweep, &asset), SWEEPSKIN_OK);
    const Owned<sweepskin_asset> owned(asset);
    counting_.refuse = true;
    sweepskin_instance* instance = nullptr;
    EXPECT_EQ(sweepskin_instance_create(asset, nullptr, &instance), SWEEPSKIN_OUT_OF_MEMORY);
    sweepskin_scratch* scratch = nullptr;
    EXPECT_EQ(sweepskin_scratch_create(asset, &scratch), SWEEPSKIN_OUT_OF_MEMORY);
    counting_.refuse = false;
}

}  // namespace
