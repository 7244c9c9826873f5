#pragma once
// `hrc serve`'s own accept path (docs/study.md "Security and robustness").
// cpp-httplib 0.11 (Debian 12) listens with a backlog of 5 compiled into its
// library (a burst beyond it waits for the kernel's SYN retry, 1 s and more)
// and gives a connection a thread from its accept to its close (a client that
// is idle, or sends its request slowly, holds one). Here one event thread
// accepts every connection and holds it while its request arrives and while
// it is idle between requests; a worker takes a connection only once a whole
// request is in, answers it through httplib's request handling, and hands it
// back. The event thread itself answers what needs no worker: a request not
// in within the read timeout (408), a head too large (431), and a request that
// found no worker free within the grace (503).

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace hrc::cli {

/// httplib's Server with its one-request entry point public: routes, handlers
/// and limits are set on it as usual; it never listens itself.
class RequestHandler : public httplib::Server {
public:
    /// Reads one request from `stream` and answers it (`Connection: close`
    /// when `last`); false when the connection must end (a failed read or
    /// write, or an answer that called end_connection); `closed`: the request
    /// asked to end it.
    bool answer(httplib::Stream& stream, bool last, bool& closed);
    /// From a handler: the connection ends after this answer (httplib 0.11
    /// would read on after a request it could not parse, and its content
    /// providers are not written on its own error answers).
    static void end_connection();
};

struct ConnectionLimits {
    int workers = 64;                                 // requests answered at once
    int backlog = 512;                                // connections the kernel holds for the event thread's next accept
    std::chrono::milliseconds request_timeout{5000};  // a request's head and body, whole, from its first byte
    std::chrono::milliseconds idle_timeout{5000};     // between two requests of a connection
    std::chrono::milliseconds write_timeout{5000};    // an answer, whole
    std::chrono::milliseconds grace{300};             // a whole request's wait for a worker before its 503
    std::chrono::milliseconds linger{1000};           // reading (and dropping) what a closed connection still sends
    std::chrono::milliseconds stop_drain{2000};       // at a stop, for the answers in progress
    std::size_t max_head = 16 * 1024;                 // [bytes] request line and headers
    std::size_t max_body = 16 * 1024;                 // [bytes] announced larger: answered on its head, then closed
    int max_requests = 1000;                          // per connection
};

/// The whole HTTP answers the event thread sends itself, each closing its connection.
struct OwnAnswers {
    std::string full;            // 503: no worker free within the grace
    std::string timed_out;       // 408: the request did not arrive within the read timeout
    std::string head_too_large;  // 431
};

/// Where a connection's request stands, from the bytes in so far.
enum class Arrival { partial, whole, head_too_large };
struct RequestScan {
    Arrival arrival = Arrival::partial;
    /// Answer it and close: its framing cannot be trusted to find the next
    /// request (a body announced too large, chunked, or a Content-Length that
    /// is no number or given twice); httplib refuses it on its head.
    bool last = false;
    /// Its head is in with `Expect: 100-continue`: the client waits for a
    /// 100 before it sends the body (curl does, for bodies over 1 KiB).
    bool expects_continue = false;
};
RequestScan scan_request(const std::string& in, std::size_t head_limit, std::size_t body_limit);

struct Connection;  // connection_server.cpp

class ConnectionServer {
public:
    ConnectionServer(RequestHandler& handler, const ConnectionLimits& limits, OwnAnswers answers);
    ~ConnectionServer();
    ConnectionServer(const ConnectionServer&) = delete;
    ConnectionServer& operator=(const ConnectionServer&) = delete;

    /// Binds `host`:`port` (0: any free port) and listens with the backlog;
    /// returns the port. Throws InputError when it cannot.
    int bind(const std::string& host, int port);
    /// Serves until stop(): then stops accepting, closes the idle and the
    /// arriving connections, gives the answers in progress the stop drain,
    /// shuts down the connections still held after it, and joins every worker.
    void run();
    /// From any thread, at any time: run() returns (at once, if not yet begun).
    void stop();

private:
    using Clock = std::chrono::steady_clock;
    using Owned = std::unique_ptr<Connection>;
    void accept_all();
    void read_from(Connection& c);
    void dispatch_if_whole(Connection& c);
    void take_returned();
    void expire();
    int next_timeout_ms() const;
    void answer_and_close(Connection& c, const std::string& answer);
    void linger(Connection& c);
    void drop(int fd);
    void work();
    void answer(Owned c);
    void shut_down();

    RequestHandler& handler_;
    ConnectionLimits limits_;
    OwnAnswers answers_;
    int listener_ = -1, epoll_ = -1, wake_ = -1;  // wake_: an eventfd, for stop() and returned connections
    std::unordered_map<int, Owned> watched_;      // held by the event thread: arriving, idle or lingering
    std::atomic<bool> stopping_{false};

    mutable std::mutex mutex_;  // guards what follows
    std::condition_variable work_;
    std::condition_variable all_idle_;
    std::deque<Owned> queue_;       // whole requests waiting for a worker
    std::vector<Owned> returned_;   // answered: back to the event thread
    std::unordered_set<int> busy_;  // sockets a worker is answering on
    bool quitting_ = false;         // workers end once the queue is empty
    std::vector<std::thread> workers_;
};

}  // namespace hrc::cli
