#pragma once
// `hrc serve`'s connection queue (docs/study.md, "Security and robustness"):
// no connection waits silently for a worker thread.

#include <httplib.h>

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace hrc::cli {

/// cpp-httplib's task queue (Server::new_task_queue) with two kinds of
/// threads. `workers` serve connections in arrival order, as httplib's
/// ThreadPool does; a keep-alive connection holds its worker while it lasts.
/// A connection that has waited `grace` without a worker is taken by one of
/// `refusers` instead, which runs it with refusing_for_capacity() true: the
/// server answers its request with a 503 and closes it. httplib 0.11 hands the
/// queue only "serve this connection" (its socket is out of reach), so the
/// refusal is the server's own request handling, told apart by the thread.
class RefusingThreadPool : public httplib::TaskQueue {
public:
    /// At shutdown, threads still serving after `drain` are held by clients
    /// slower than httplib can time out (a byte per read timeout);
    /// `end_connections` is called then, to make their reads fail.
    RefusingThreadPool(std::size_t workers, std::size_t refusers, std::chrono::milliseconds grace,
                       std::chrono::milliseconds drain, std::function<void()> end_connections);
    RefusingThreadPool(const RefusingThreadPool&) = delete;
    RefusingThreadPool& operator=(const RefusingThreadPool&) = delete;
    ~RefusingThreadPool() override;

    void enqueue(std::function<void()> fn) override;
    /// Runs what is still queued (httplib has stopped listening: each closes
    /// its connection at once), waits up to the drain for requests in progress,
    /// then ends the connections left, and joins every thread.
    void shutdown() override;

private:
    using Clock = std::chrono::steady_clock;
    struct Connection {
        std::function<void()> run;  // httplib's: serve the connection, then close it
        Clock::time_point queued;
    };
    void work();
    void refuse();
    void serve(std::function<void()>& connection);

    std::chrono::milliseconds grace_, drain_;
    std::function<void()> end_connections_;
    std::mutex mutex_;
    std::condition_variable all_idle_;      // the last connection served has ended
    std::condition_variable worker_wake_;   // a connection arrived, or shutdown
    std::condition_variable refuser_wake_;  // likewise: a refuser times the new front
    std::deque<Connection> queue_;
    std::size_t serving_ = 0;  // connections being served
    bool shutdown_ = false;
    std::vector<std::thread> threads_;
};

/// True on a refuser thread while it serves a connection that waited too long.
bool refusing_for_capacity();

/// Shuts down (both ways) every TCP connection of this process whose local
/// port is `port`: a thread blocked reading one sees its end at once.
void shut_down_connections_on_port(int port);

}  // namespace hrc::cli
