// `hrc serve`'s stop: the thread that waits for SIGINT and SIGTERM (stop_signals.hpp).

#include "stop_signals.hpp"

#include <pthread.h>

#include <chrono>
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

void StopSignals::listening(httplib::Server& server) {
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
    // httplib's stop() does nothing until listen_after_bind is running
    // (yhirose/cpp-httplib#1645): wait for it to run, then stop it once
    // (a second stop() would close the closed socket again).
    while (!ended_) {
        {
            const std::lock_guard lock(mutex_);
            if (server_ && server_->is_running()) {
                server_->stop();
                return;
            }
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
}

}  // namespace hrc::cli
