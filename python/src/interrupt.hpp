#pragma once
// Ctrl-C in the long calls (docs/python.md "Errors"): Python runs its signal
// handlers (SIGINT's raises KeyboardInterrupt) only on the main thread and
// only between bytecodes, so a call that runs C++ for seconds without the GIL
// asks for them now and then, and stops its work when one raised.

#include <pybind11/pybind11.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>
#include <utility>

namespace hrc::python {

namespace py = pybind11;

/// How often a long call runs Python's signal handlers: well within the
/// 0.5 s a Ctrl-C may take to stop it, and rare beside its work.
inline constexpr std::chrono::milliseconds signal_poll{50};

/// Called without the GIL on the thread that called the binding (a run's
/// progress callback): at most every signal_poll, takes the GIL and runs
/// Python's signal handlers; the exception one raises (KeyboardInterrupt) is
/// thrown as error_already_set.
class SignalCheck {
public:
    void operator()() {
        const auto now = std::chrono::steady_clock::now();
        if (now - last_ < signal_poll) return;
        last_ = now;
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }

private:
    std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

/// work(stop) on a thread of its own while this one, which holds the GIL,
/// runs Python's signal handlers every signal_poll. A handler's exception
/// sets `stop`, which the work heeds by ending (the library's Stopped), and
/// is raised once the work has ended; otherwise the work's result or its
/// exception. The work must not touch Python.
template <class Work>
auto run_interruptible(Work&& work) {
    using Result = decltype(work(std::declval<const std::atomic<bool>&>()));
    std::atomic<bool> stop{false};
    std::optional<Result> result;
    std::exception_ptr error;
    std::mutex mutex;
    std::condition_variable ended;
    bool finished = false;
    std::optional<py::error_already_set> signal;
    std::thread worker([&] {
        try {
            result.emplace(work(std::as_const(stop)));
        } catch (...) {
            error = std::current_exception();
        }
        {
            std::lock_guard lock(mutex);
            finished = true;
        }
        ended.notify_all();
    });
    for (;;) {
        bool done = false;
        {
            py::gil_scoped_release release;
            std::unique_lock lock(mutex);
            done = ended.wait_for(lock, signal_poll, [&] { return finished; });
        }
        if (done) break;
        if (!signal && PyErr_CheckSignals() != 0) {
            signal.emplace();  // fetches the handler's exception
            stop = true;
        }
    }
    worker.join();
    if (signal) throw *signal;
    if (error) std::rethrow_exception(error);
    return std::move(*result);
}

}  // namespace hrc::python
