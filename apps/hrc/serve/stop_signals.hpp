#pragma once
// `hrc serve`'s stop (docs/study.md "Security and robustness"): SIGINT and
// SIGTERM taken by one thread (sigwait), which stops the server, so that no
// handler runs inside an HTTP thread or the database.

#include "connection_server.hpp"

#include <atomic>
#include <csignal>
#include <mutex>
#include <thread>

namespace hrc::cli {

class StopSignals {
public:
    /// Blocks SIGINT and SIGTERM in this thread (and those it starts after)
    /// and waits for them from now on, so a signal during start-up is taken too.
    StopSignals();
    /// Ends the waiting thread and joins it (on every way out of run_server).
    ~StopSignals();
    StopSignals(const StopSignals&) = delete;
    StopSignals& operator=(const StopSignals&) = delete;

    /// A signal came: the server is not to start listening, or is being stopped.
    bool requested() const { return requested_; }
    /// `server` is about to run: a signal from now on stops it.
    void listening(ConnectionServer& server);
    /// Its run returned: nothing left to stop.
    void ended();

private:
    void wait_and_stop();

    sigset_t signals_{};
    std::atomic<bool> requested_{false}, ended_{false};
    std::mutex mutex_;  // guards server_
    ConnectionServer* server_ = nullptr;
    std::thread thread_;
};

}  // namespace hrc::cli
