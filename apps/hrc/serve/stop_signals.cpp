// `hrc serve`'s stop: the thread that waits for SIGINT and SIGTERM (stop_signals.hpp).

#include "stop_signals.hpp"

#include <pthread.h>

#include <csignal>
#include <iostream>

namespace hrc::cli {

StopSignals::StopSignals() {
    sigemptyset(&signals_);
    sigaddset(&signals_, SIGINT);
    sigaddset(&signals_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
    thread_ = std::thread([this] { wait_and_stop(); });
}

StopSignals::~StopSignals() {
    ended_ = true;
    pthread_kill(thread_.native_handle(), SIGTERM);  // wakes its sigwait if it still waits
    thread_.join();
}

void StopSignals::listening(ConnectionServer& server) {
    const std::lock_guard lock(mutex_);
    server_ = &server;
}

void StopSignals::ended() {
    const std::lock_guard lock(mutex_);
    server_ = nullptr;
    ended_ = true;
}

void StopSignals::wait_and_stop() {
    int sig = 0;
    sigwait(&signals_, &sig);
    if (ended_) return;  // woken by run_server's own end
    std::cerr << "hrc serve: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
    requested_ = true;
    // Before the server is handed over, run_server sees requested() and never
    // runs it; after, stop() holds even before its run() begins.
    const std::lock_guard lock(mutex_);
    if (server_) server_->stop();
}

}  // namespace hrc::cli
