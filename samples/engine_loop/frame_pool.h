// The engine loop's worker pool, which the benchmarks use too: per-frame work split across threads
// that start once.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace sweepskin::engine_loop {

// A persistent fork-join pool, as a game's job system would keep: the workers start once, outside
// the timed loop, and each frame wakes them, runs task(0) on the caller and waits for the rest.
class FramePool {
  public:
    explicit FramePool(unsigned threads) : threads_(threads) {
        for (unsigned i = 1; i < threads; ++i) workers_.emplace_back([this, i] { work(i); });
    }
    ~FramePool() {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            stop_ = true;
            ++frame_;
        }
        wake_.notify_all();
        for (std::thread& t : workers_) t.join();
    }

    // Runs task(i) for every i < threads and returns when all have finished.
    void run(const std::function<void(unsigned)>& task) {
        {
            std::lock_guard<std::mutex> lock(mutex_);
            task_ = &task;
            pending_ = threads_ - 1;
            ++frame_;
        }
        wake_.notify_all();
        task(0);
        std::unique_lock<std::mutex> lock(mutex_);
        done_.wait(lock, [this] { return pending_ == 0; });
    }

  private:
    void work(unsigned index) {
        uint64_t seen = 0;
        for (;;) {
            const std::function<void(unsigned)>* task;
            {
                std::unique_lock<std::mutex> lock(mutex_);
                wake_.wait(lock, [&] { return frame_ != seen; });
                seen = frame_;
                if (stop_) return;
                task = task_;
            }
            (*task)(index);
            std::lock_guard<std::mutex> lock(mutex_);
            if (--pending_ == 0) done_.notify_one();
        }
    }

    const unsigned threads_;
    std::vector<std::thread> workers_;
    std::mutex mutex_;
    std::condition_variable wake_, done_;
    const std::function<void(unsigned)>* task_ = nullptr;
    unsigned pending_ = 0;
    uint64_t frame_ = 0;
    bool stop_ = false;
};

}  // namespace sweepskin::engine_loop
