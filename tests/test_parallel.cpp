// The one thread pool (hrc/parallel.hpp): every item once, state per worker,
// the first error rethrown after every thread stopped, the stop flag, and the
// monitor on the calling thread.

#include "hrc/error.hpp"
#include "hrc/parallel.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <vector>

using namespace hrc;

TEST_CASE("parallel_for: every item once, one state per worker", "[parallel]") {
    for (int jobs : {1, 2, 3, 8}) {
        for (std::size_t count : {0u, 1u, 2u, 7u, 50u}) {
            std::vector<int> seen(count, 0);
            std::atomic<int> states{0};
            std::mutex mutex;
            std::set<std::thread::id> threads;
            parallel_for(
                count, jobs, [&] { return ++states; },
                [&](int&, std::size_t i) {
                    ++seen[i];
                    std::lock_guard lock(mutex);
                    threads.insert(std::this_thread::get_id());
                });
            CHECK(seen == std::vector<int>(count, 1));
            // min(jobs, count) workers, at least one; each made its state even with nothing left to do.
            CHECK(states == static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs),
                                                                   std::max<std::size_t>(count, 1))));
            if (jobs == 1 && count > 0) CHECK(threads == std::set{std::this_thread::get_id()});
        }
    }
    CHECK_THROWS_AS(parallel_for(
                        3, 0, [] { return 0; }, [](int&, std::size_t) {}),
                    ParameterError);
}

TEST_CASE("parallel_for: the first error, after every thread has stopped", "[parallel]") {
    std::atomic<int> running{0}, after{0};
    const auto run = [&] {
        parallel_for(
            100, 4, [] { return 0; },
            [&](int&, std::size_t i) {
                ++running;
                if (i == 3) throw InputError("item 3");
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
                --running;
                ++after;
            });
    };
    CHECK_THROWS_WITH(run(), "item 3");
    CHECK(running == 1);  // only the failed item did not finish: no thread was still running
    CHECK(after < 100);   // no new item started after the error (at most those already running)
    CHECK_THROWS_WITH(parallel_for(
                          5, 2, []() -> int { throw InputError("no state"); }, [](int&, std::size_t) {}),
                      "no state");
}

TEST_CASE("parallel_for: the stop flag and the monitor", "[parallel]") {
    std::atomic<bool> stop{false};
    std::atomic<std::size_t> done{0};
    std::size_t monitored = 0, last_seen = 0;
    const auto caller = std::this_thread::get_id();
    bool monitor_on_caller = true, items_off_caller = true;
    ParallelOptions options;
    options.stop = &stop;
    options.monitor = [&] {
        ++monitored;
        monitor_on_caller = monitor_on_caller && std::this_thread::get_id() == caller;
        last_seen = done;
    };
    parallel_for(
        1000, 1, [] { return 0; },
        [&](int&, std::size_t i) {
            if (std::this_thread::get_id() == caller) items_off_caller = false;
            if (i == 9) stop = true;
            ++done;
        },
        options);
    CHECK(done == 10);  // item 9 set the flag: none started after it
    // At once and after every worker stopped: one call when the worker was done
    // before the first (timing), so at least one, and the last saw all ten.
    CHECK(monitored >= 1);
    CHECK(last_seen == 10);  // a last call after every worker stopped
    CHECK(monitor_on_caller);
    CHECK(items_off_caller);  // with a monitor, even one job runs on a worker

    options.stop = nullptr;
    options.monitor = [] { throw InputError("monitor"); };
    CHECK_THROWS_WITH(parallel_for(
                          10, 2, [] { return 0; }, [](int&, std::size_t) {}, options),
                      "monitor");
}
