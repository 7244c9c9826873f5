#pragma once
// The one thread pool of hrc's parallel loops (run_trials, evaluate_candidates):
// items [0, count) on a few threads, each with state of its own (an allocator
// holds caches and is not thread-safe), the first error rethrown once every
// thread has stopped. Header-only, the standard library only.

#include "hrc/error.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

namespace hrc {

struct ParallelOptions {
    /// Checked before each item starts: true starts no more (running items finish).
    const std::atomic<bool>* stop = nullptr;
    /// Runs on the calling thread while the workers run: at once, after items
    /// finish (at the latest every `poll`), and a last time after every worker
    /// has stopped. With a monitor the items always run on worker threads. An
    /// exception from it stops the loop as one from an item does.
    std::function<void()> monitor;
    std::chrono::milliseconds poll{200};
};

/// Calls `body(state, i)` for every i in [0, count), in index order of start,
/// on min(jobs, count) threads (one when count is 0); each thread first makes
/// its own `state` with `make_state()`, even when no item is left for it.
/// Without a monitor a single thread is the calling one. An exception from
/// `make_state` or `body` starts no more items; once every thread has
/// stopped, the first one is rethrown. Throws ParameterError for jobs < 1.
template <class MakeState, class Body>
void parallel_for(std::size_t count, int jobs, MakeState&& make_state, Body&& body,
                  const ParallelOptions& options = {}) {
    if (jobs < 1) throw ParameterError("jobs " + std::to_string(jobs) + " must be >= 1");
    const std::size_t threads = std::min<std::size_t>(static_cast<std::size_t>(jobs), std::max<std::size_t>(count, 1));
    std::mutex mutex;
    std::condition_variable changed;
    std::size_t next = 0;      // next item to start
    std::size_t finished = 0;  // items finished (the monitor waits for a change)
    std::size_t stopped = 0;   // workers returned
    std::exception_ptr error;
    const auto record = [&](std::exception_ptr e) {
        std::lock_guard lock(mutex);
        if (!error) error = e;
    };
    const auto worker = [&] {
        try {
            auto state = make_state();
            for (;;) {
                std::size_t i;
                {
                    std::lock_guard lock(mutex);
                    if (next >= count || error || (options.stop && options.stop->load())) break;
                    i = next++;
                }
                body(state, i);
                {
                    std::lock_guard lock(mutex);
                    ++finished;
                }
                changed.notify_all();
            }
        } catch (...) {
            record(std::current_exception());
        }
        {
            std::lock_guard lock(mutex);
            ++stopped;
        }
        changed.notify_all();
    };

    if (threads == 1 && !options.monitor) {
        worker();
    } else {
        std::vector<std::thread> pool;
        pool.reserve(threads);
        try {
            for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
        } catch (...) {  // no thread: those started see the error and stop
            record(std::current_exception());
        }
        if (options.monitor) {
            bool monitoring = true;
            std::unique_lock lock(mutex);
            for (;;) {
                const bool all_stopped = stopped == pool.size();
                const std::size_t seen = finished;
                if (monitoring) {
                    lock.unlock();
                    try {
                        options.monitor();
                    } catch (...) {
                        record(std::current_exception());
                        monitoring = false;
                    }
                    lock.lock();
                }
                if (all_stopped) break;
                changed.wait_for(lock, options.poll, [&] { return finished != seen || stopped == pool.size(); });
            }
        }
        for (auto& t : pool) t.join();
    }
    if (error) std::rethrow_exception(error);
}

}  // namespace hrc
