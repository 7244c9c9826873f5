// `hrc serve`'s connection queue: workers, and refusers for what waits too long.

#include "refusing_thread_pool.hpp"

#include <utility>

namespace hrc::cli {

namespace {
thread_local bool refusing = false;
}

bool refusing_for_capacity() { return refusing; }

RefusingThreadPool::RefusingThreadPool(std::size_t workers, std::size_t refusers, std::chrono::milliseconds grace)
    : grace_(grace) {
    threads_.reserve(workers + refusers);
    for (std::size_t i = 0; i < workers; ++i) threads_.emplace_back([this] { work(); });
    for (std::size_t i = 0; i < refusers; ++i) threads_.emplace_back([this] { refuse(); });
}

RefusingThreadPool::~RefusingThreadPool() { shutdown(); }

void RefusingThreadPool::enqueue(std::function<void()> fn) {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        queue_.push_back({std::move(fn), Clock::now()});
    }
    // Separate wake-ups: a refuser woken in a worker's place would leave the
    // connection waiting out the grace while a worker is idle.
    worker_wake_.notify_one();
    refuser_wake_.notify_one();
}

void RefusingThreadPool::shutdown() {
    {
        const std::lock_guard<std::mutex> lock(mutex_);
        if (shutdown_ && threads_.empty()) return;
        shutdown_ = true;
    }
    worker_wake_.notify_all();
    refuser_wake_.notify_all();
    for (auto& t : threads_) t.join();
    threads_.clear();
}

void RefusingThreadPool::work() {
    for (;;) {
        std::function<void()> serve;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            worker_wake_.wait(lock, [&] { return !queue_.empty() || shutdown_; });
            if (queue_.empty()) return;  // shut down, and nothing left to close
            serve = std::move(queue_.front().serve);
            queue_.pop_front();
        }
        serve();
    }
}

void RefusingThreadPool::refuse() {
    refusing = true;
    for (;;) {
        std::function<void()> serve;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            for (;;) {
                if (shutdown_) return;  // the workers close what is left
                if (queue_.empty()) {
                    refuser_wake_.wait(lock);
                    continue;
                }
                const Clock::time_point due = queue_.front().queued + grace_;
                if (Clock::now() >= due) break;
                refuser_wake_.wait_until(lock, due);  // or earlier: a worker may take it meanwhile
            }
            serve = std::move(queue_.front().serve);
            queue_.pop_front();
        }
        serve();
    }
}

}  // namespace hrc::cli
