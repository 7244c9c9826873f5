// `hrc serve`'s connection queue: workers, and refusers for what waits too long.

#include "refusing_thread_pool.hpp"

#include <arpa/inet.h>
#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <cstdlib>
#include <utility>

namespace hrc::cli {

namespace {
thread_local bool refusing = false;
}

bool refusing_for_capacity() { return refusing; }

RefusingThreadPool::RefusingThreadPool(std::size_t workers, std::size_t refusers, std::chrono::milliseconds grace,
                                       std::chrono::milliseconds drain, std::function<void()> end_connections)
    : grace_(grace), drain_(drain), end_connections_(std::move(end_connections)) {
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
    bool stuck = false;
    {
        std::unique_lock<std::mutex> lock(mutex_);
        stuck = !all_idle_.wait_for(lock, drain_, [&] { return serving_ == 0 && queue_.empty(); });
    }
    // httplib's read timeout is per read: a client sending a byte now and then
    // would hold its thread, and this join, for as long as it goes on.
    if (stuck && end_connections_) end_connections_();
    for (auto& t : threads_) t.join();
    threads_.clear();
}

void RefusingThreadPool::serve(std::function<void()>& connection) {
    connection();
    const std::lock_guard<std::mutex> lock(mutex_);
    if (--serving_ == 0) all_idle_.notify_all();
}

void RefusingThreadPool::work() {
    for (;;) {
        std::function<void()> connection;
        {
            std::unique_lock<std::mutex> lock(mutex_);
            worker_wake_.wait(lock, [&] { return !queue_.empty() || shutdown_; });
            if (queue_.empty()) return;  // shut down, and nothing left to close
            connection = std::move(queue_.front().run);
            queue_.pop_front();
            ++serving_;
        }
        serve(connection);
    }
}

void RefusingThreadPool::refuse() {
    refusing = true;
    for (;;) {
        std::function<void()> connection;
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
            connection = std::move(queue_.front().run);
            queue_.pop_front();
            ++serving_;
        }
        serve(connection);
    }
}

void shut_down_connections_on_port(int port) {
    // httplib 0.11 hands the queue no socket: they are found among the
    // process's descriptors (Linux), by their local port. The listener is
    // closed by now, so no new one can appear; a descriptor closed and reused
    // meanwhile is no TCP socket on this port, and is left alone.
    DIR* fds = opendir("/proc/self/fd");
    if (!fds) return;
    while (const dirent* entry = readdir(fds)) {
        const int fd = std::atoi(entry->d_name);
        if (fd <= 2 || fd == dirfd(fds)) continue;
        sockaddr_storage local{};
        socklen_t size = sizeof local;
        int listening = 0;
        socklen_t flag_size = sizeof listening;
        if (getsockname(fd, reinterpret_cast<sockaddr*>(&local), &size) != 0) continue;  // not a socket
        if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &flag_size) != 0 || listening) continue;
        int local_port = -1;
        if (local.ss_family == AF_INET) local_port = ntohs(reinterpret_cast<const sockaddr_in&>(local).sin_port);
        if (local.ss_family == AF_INET6) local_port = ntohs(reinterpret_cast<const sockaddr_in6&>(local).sin6_port);
        if (local_port == port) ::shutdown(fd, SHUT_RDWR);
    }
    closedir(fds);
}

}  // namespace hrc::cli
