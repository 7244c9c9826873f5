// `hrc serve`'s own accept path (connection_server.hpp): Linux's epoll and eventfd.

#include "connection_server.hpp"

#include "hrc/error.hpp"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netdb.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <iostream>

namespace hrc::cli {

struct Connection {
    int fd = -1;
    std::string in;  // bytes read and not yet taken by a request
    std::string remote_ip, local_ip;
    int remote_port = -1, local_port = -1;
    std::chrono::steady_clock::time_point deadline{};  // arriving: its 408; idle: closed; lingering: closed
    std::chrono::steady_clock::time_point queued{};    // whole: its wait for a worker began
    bool arriving = false;                             // part of a request is in
    bool last = false;                                 // answer the request in, then close
    bool lingering = false;                            // closed for writing; what comes in is dropped
    bool continued = false;                            // this request's 100 Continue is sent
    int requests = 0;
};

namespace {

using Clock = std::chrono::steady_clock;

bool iequals_prefix(const std::string& s, std::size_t at, const char* name) {
    const std::size_t n = std::strlen(name);
    if (s.size() < at + n) return false;
    for (std::size_t i = 0; i < n; ++i)
        if (std::tolower(static_cast<unsigned char>(s[at + i])) != name[i]) return false;
    return true;
}

std::string address_of(const sockaddr_storage& a, int& port) {
    char text[INET6_ADDRSTRLEN] = {};
    if (a.ss_family == AF_INET) {
        const auto& v4 = reinterpret_cast<const sockaddr_in&>(a);
        inet_ntop(AF_INET, &v4.sin_addr, text, sizeof text);
        port = ntohs(v4.sin_port);
    } else if (a.ss_family == AF_INET6) {
        const auto& v6 = reinterpret_cast<const sockaddr_in6&>(a);
        inet_ntop(AF_INET6, &v6.sin6_addr, text, sizeof text);
        port = ntohs(v6.sin6_port);
    }
    return text;
}

bool wait_for(int fd, short events, Clock::time_point deadline) {
    for (;;) {
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now()).count();
        if (left <= 0) return false;
        pollfd p{fd, events, 0};
        const int n = poll(&p, 1, static_cast<int>(left));
        if (n > 0) return true;
        if (n < 0 && errno != EINTR) return false;
    }
}

/// httplib's view of a connection: the request the event thread read, then
/// (only for a request answered on its head) the socket itself, each read and
/// the whole answer within their timeouts.
class ConnectionStream final : public httplib::Stream {
public:
    ConnectionStream(Connection& c, const ConnectionLimits& limits)
        : c_(c), read_timeout_(limits.request_timeout), write_timeout_(limits.write_timeout) {}

    std::size_t taken() const { return offset_; }

    bool is_readable() const override {
        return offset_ < c_.in.size() || wait_for(c_.fd, POLLIN, Clock::now() + read_timeout_);
    }
    bool is_writable() const override { return wait_for(c_.fd, POLLOUT, write_deadline()); }

    ssize_t read(char* ptr, size_t size) override {
        if (offset_ < c_.in.size()) {
            const std::size_t n = std::min(size, c_.in.size() - offset_);
            std::memcpy(ptr, c_.in.data() + offset_, n);
            offset_ += n;
            return static_cast<ssize_t>(n);
        }
        for (;;) {
            const ssize_t n = recv(c_.fd, ptr, size, 0);
            if (n >= 0) return n;
            if (errno == EINTR) continue;
            if ((errno != EAGAIN && errno != EWOULDBLOCK) || !wait_for(c_.fd, POLLIN, Clock::now() + read_timeout_))
                return -1;
        }
    }
    ssize_t write(const char* ptr, size_t size) override {
        for (;;) {
            const ssize_t n = send(c_.fd, ptr, size, MSG_NOSIGNAL);
            if (n >= 0) return n;
            if (errno == EINTR) continue;
            if ((errno != EAGAIN && errno != EWOULDBLOCK) || !wait_for(c_.fd, POLLOUT, write_deadline())) return -1;
        }
    }
    void get_remote_ip_and_port(std::string& ip, int& port) const override {
        ip = c_.remote_ip;
        port = c_.remote_port;
    }
    void get_local_ip_and_port(std::string& ip, int& port) const override {
        ip = c_.local_ip;
        port = c_.local_port;
    }
    socket_t socket() const override { return c_.fd; }

private:
    // The answer's budget is whole, from its first write: a client reading a
    // byte now and then does not hold the worker past it.
    Clock::time_point write_deadline() const {
        if (write_started_ == Clock::time_point{}) write_started_ = Clock::now();
        return write_started_ + write_timeout_;
    }

    Connection& c_;
    std::chrono::milliseconds read_timeout_, write_timeout_;
    std::size_t offset_ = 0;
    mutable Clock::time_point write_started_{};
};

// Set by end_connection, on the worker thread that answers the request.
thread_local bool ending_connection = false;

}  // namespace

bool RequestHandler::answer(httplib::Stream& stream, bool last, bool& closed) {
    ending_connection = false;
    const bool ok = process_request(stream, last, closed, nullptr);
    return ok && !ending_connection;
}

void RequestHandler::end_connection() { ending_connection = true; }

RequestScan scan_request(const std::string& in, std::size_t head_limit, std::size_t body_limit) {
    const std::size_t end = in.find("\r\n\r\n");
    if (end == std::string::npos || end > head_limit)
        return {in.size() > head_limit ? Arrival::head_too_large : Arrival::partial, true};
    std::size_t length = 0;
    int lengths = 0;
    bool coded = false, bad = false, expects = false;
    for (std::size_t at = in.find("\r\n") + 2; at < end + 2;) {
        const std::size_t eol = in.find("\r\n", at);
        if (iequals_prefix(in, at, "content-length:")) {
            ++lengths;
            std::size_t v = at + std::strlen("content-length:");
            while (v < eol && (in[v] == ' ' || in[v] == '\t')) ++v;
            std::size_t e = eol;
            while (e > v && (in[e - 1] == ' ' || in[e - 1] == '\t')) --e;
            const std::string value = in.substr(v, e - v);
            if (value.empty() || value.size() > 12 ||
                !std::all_of(value.begin(), value.end(), [](char ch) { return ch >= '0' && ch <= '9'; }))
                bad = true;
            else
                length = std::stoull(value);
        } else if (iequals_prefix(in, at, "transfer-encoding:")) {
            coded = true;
        } else if (iequals_prefix(in, at, "expect:")) {
            std::string value = in.substr(at, eol - at);
            for (char& ch : value) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
            expects = value.find("100-continue") != std::string::npos;
        }
        at = eol + 2;
    }
    if (coded || bad || lengths > 1 || length > body_limit) return {Arrival::whole, true};
    return {in.size() >= end + 4 + length ? Arrival::whole : Arrival::partial, false, expects};
}

ConnectionServer::ConnectionServer(RequestHandler& handler, const ConnectionLimits& limits, OwnAnswers answers)
    : handler_(handler), limits_(limits), answers_(std::move(answers)) {
    epoll_ = epoll_create1(EPOLL_CLOEXEC);
    wake_ = eventfd(0, EFD_CLOEXEC | EFD_NONBLOCK);
    if (epoll_ < 0 || wake_ < 0)
        throw InputError(std::string("hrc serve: cannot wait for connections: ") + std::strerror(errno));
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.fd = wake_;
    epoll_ctl(epoll_, EPOLL_CTL_ADD, wake_, &e);
}

ConnectionServer::~ConnectionServer() {
    for (auto& [fd, c] : watched_) close(fd);
    if (listener_ >= 0) close(listener_);
    close(wake_);
    close(epoll_);
}

int ConnectionServer::bind(const std::string& host, int port) {
    std::string where = host;
    if (port != 0) where.append(":").append(std::to_string(port));
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_STREAM;
    hints.ai_flags = AI_PASSIVE | AI_NUMERICSERV;
    addrinfo* found = nullptr;
    if (getaddrinfo(host.c_str(), std::to_string(port).c_str(), &hints, &found) != 0 || !found)
        throw InputError("hrc serve: cannot listen on " + where + " (not an address of this machine)");
    const int fd = socket(found->ai_family, SOCK_STREAM | SOCK_NONBLOCK | SOCK_CLOEXEC, found->ai_protocol);
    const int yes = 1;
    const bool ok = fd >= 0 && setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes) == 0 &&
                    ::bind(fd, found->ai_addr, found->ai_addrlen) == 0 && listen(fd, limits_.backlog) == 0;
    freeaddrinfo(found);
    if (!ok) {
        if (fd >= 0) close(fd);
        throw InputError("hrc serve: cannot listen on " + where + " (in use, or not an address of this machine)");
    }
    sockaddr_storage local{};
    socklen_t size = sizeof local;
    getsockname(fd, reinterpret_cast<sockaddr*>(&local), &size);
    int bound = port;
    address_of(local, bound);
    listener_ = fd;
    epoll_event e{};
    e.events = EPOLLIN;
    e.data.fd = listener_;
    epoll_ctl(epoll_, EPOLL_CTL_ADD, listener_, &e);
    return bound;
}

void ConnectionServer::stop() {
    stopping_ = true;
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_, &one, sizeof one);
}

void ConnectionServer::run() {
    for (int i = 0; i < limits_.workers; ++i) workers_.emplace_back([this] { work(); });
    std::vector<epoll_event> events(256);
    while (!stopping_) {
        const int n = epoll_wait(epoll_, events.data(), static_cast<int>(events.size()), next_timeout_ms());
        if (n < 0 && errno != EINTR) {
            std::cerr << "hrc serve: waiting for connections failed: " << std::strerror(errno) << "\n";
            break;
        }
        for (int i = 0; i < std::max(n, 0); ++i) {
            const int fd = events[static_cast<std::size_t>(i)].data.fd;
            if (fd == wake_) {
                std::uint64_t count = 0;
                [[maybe_unused]] const auto r = ::read(wake_, &count, sizeof count);
            } else if (fd == listener_) {
                accept_all();
            } else if (const auto it = watched_.find(fd); it != watched_.end()) {
                read_from(*it->second);
            }
        }
        take_returned();
        expire();
    }
    shut_down();
}

void ConnectionServer::accept_all() {
    for (;;) {
        sockaddr_storage remote{};
        socklen_t size = sizeof remote;
        const int fd = accept4(listener_, reinterpret_cast<sockaddr*>(&remote), &size, SOCK_NONBLOCK | SOCK_CLOEXEC);
        if (fd < 0) {
            if (errno == EINTR || errno == ECONNABORTED) continue;
            // EMFILE and the like: what waits stays in the backlog until a descriptor is freed.
            if (errno == EMFILE || errno == ENFILE || errno == ENOBUFS || errno == ENOMEM)
                std::this_thread::sleep_for(std::chrono::milliseconds(1));
            return;
        }
        const int yes = 1;
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);  // small JSON answers: no Nagle delay
        auto c = std::make_unique<Connection>();
        c->fd = fd;
        c->remote_ip = address_of(remote, c->remote_port);
        sockaddr_storage local{};
        size = sizeof local;
        getsockname(fd, reinterpret_cast<sockaddr*>(&local), &size);
        c->local_ip = address_of(local, c->local_port);
        c->deadline = Clock::now() + limits_.idle_timeout;
        epoll_event e{};
        e.events = EPOLLIN | EPOLLRDHUP;
        e.data.fd = fd;
        epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &e);
        watched_.emplace(fd, std::move(c));
    }
}

void ConnectionServer::read_from(Connection& c) {
    // Up to a whole request at most (head and body): a client sending more
    // than that at once leaves the rest in the kernel until it is answered.
    const std::size_t cap = limits_.max_head + limits_.max_body + 4;
    char chunk[16 * 1024];
    bool ended = false;  // the client has sent all it will (closed, or closed for writing)
    for (;;) {
        const std::size_t room = c.lingering ? sizeof chunk : std::min(sizeof chunk, cap - std::min(cap, c.in.size()));
        if (room == 0) break;
        const ssize_t n = recv(c.fd, chunk, room, 0);
        if (n > 0) {
            if (!c.lingering) c.in.append(chunk, static_cast<std::size_t>(n));
            continue;
        }
        if (n < 0 && errno == EINTR) continue;
        if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
        ended = true;
        break;
    }
    if (!c.lingering && !c.in.empty()) {
        if (!c.arriving) {
            c.arriving = true;
            c.deadline = Clock::now() + limits_.request_timeout;
        }
        // A request whole before the client's end is answered (it may still read), then closed.
        if (ended && scan_request(c.in, limits_.max_head, limits_.max_body).arrival == Arrival::whole) {
            c.last = true;
            dispatch_if_whole(c);
            return;
        }
    }
    if (ended) {
        drop(c.fd);  // closed, or reset, before a request was whole; or the end of a linger
        return;
    }
    if (!c.lingering) dispatch_if_whole(c);
}

void ConnectionServer::dispatch_if_whole(Connection& c) {
    if (c.in.empty()) return;
    const RequestScan scan = scan_request(c.in, limits_.max_head, limits_.max_body);
    if (scan.arrival == Arrival::partial) {
        // Its body comes only after a 100 (httplib sends one too, later: a
        // client takes any number of 1xx before the answer).
        if (scan.expects_continue && !c.continued) {
            static constexpr char go_on[] = "HTTP/1.1 100 Continue\r\n\r\n";
            [[maybe_unused]] const ssize_t n = send(c.fd, go_on, sizeof go_on - 1, MSG_NOSIGNAL);
            c.continued = true;
        }
        return;
    }
    if (scan.arrival == Arrival::head_too_large) {
        answer_and_close(c, answers_.head_too_large);
        return;
    }
    c.last = c.last || scan.last;
    c.queued = Clock::now();
    const int fd = c.fd;
    epoll_ctl(epoll_, EPOLL_CTL_DEL, fd, nullptr);
    auto it = watched_.find(fd);
    Owned owned = std::move(it->second);
    watched_.erase(it);
    {
        const std::lock_guard lock(mutex_);
        queue_.push_back(std::move(owned));
    }
    work_.notify_one();
}

void ConnectionServer::take_returned() {
    std::vector<Owned> back;
    {
        const std::lock_guard lock(mutex_);
        back.swap(returned_);
    }
    for (Owned& c : back) {
        const int fd = c->fd;
        Connection& kept = *c;
        watched_.emplace(fd, std::move(c));
        epoll_event e{};
        e.events = EPOLLIN | EPOLLRDHUP;
        e.data.fd = fd;
        epoll_ctl(epoll_, EPOLL_CTL_ADD, fd, &e);
        if (kept.lingering) {
            linger(kept);
            continue;
        }
        // What the client sent after its request (pipelined) is the next one's start.
        kept.arriving = !kept.in.empty();
        kept.continued = false;
        kept.deadline = Clock::now() + (kept.arriving ? limits_.request_timeout : limits_.idle_timeout);
        dispatch_if_whole(kept);
    }
}

void ConnectionServer::expire() {
    const auto now = Clock::now();
    std::vector<int> due;
    for (const auto& [fd, c] : watched_)
        if (c->deadline <= now) due.push_back(fd);
    for (const int fd : due) {
        Connection& c = *watched_.at(fd);
        if (c.arriving && !c.lingering)
            answer_and_close(c, answers_.timed_out);
        else
            drop(fd);
    }
    // A whole request that no worker took within the grace: refused before
    // anything of it was looked at, so that the client may send it again.
    std::vector<Owned> refused;
    {
        const std::lock_guard lock(mutex_);
        while (!queue_.empty() && queue_.front()->queued + limits_.grace <= now) {
            refused.push_back(std::move(queue_.front()));
            queue_.pop_front();
        }
    }
    for (Owned& c : refused) {
        Connection& r = *c;
        watched_.emplace(r.fd, std::move(c));
        epoll_event e{};
        e.events = EPOLLIN | EPOLLRDHUP;
        e.data.fd = r.fd;
        epoll_ctl(epoll_, EPOLL_CTL_ADD, r.fd, &e);
        answer_and_close(r, answers_.full);
    }
}

int ConnectionServer::next_timeout_ms() const {
    auto next = Clock::now() + std::chrono::seconds(1);
    for (const auto& [fd, c] : watched_) next = std::min(next, c->deadline);
    {
        const std::lock_guard lock(mutex_);
        if (!queue_.empty()) next = std::min(next, queue_.front()->queued + limits_.grace);
    }
    const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count() + 1;
    return static_cast<int>(std::max<long long>(ms, 0));
}

void ConnectionServer::answer_and_close(Connection& c, const std::string& answer) {
    // A fresh connection's send buffer takes an answer this small at once; one that does not is dropped.
    [[maybe_unused]] const ssize_t n = send(c.fd, answer.data(), answer.size(), MSG_NOSIGNAL);
    linger(c);
}

void ConnectionServer::linger(Connection& c) {
    // Closed at once, a socket with unread input is reset, and the client may
    // lose the answer before it reads it: the end is sent, and what comes in
    // meanwhile dropped, until the client closes or the linger ends.
    shutdown(c.fd, SHUT_WR);
    c.lingering = true;
    c.in.clear();
    c.deadline = Clock::now() + limits_.linger;
}

void ConnectionServer::drop(int fd) {
    epoll_ctl(epoll_, EPOLL_CTL_DEL, fd, nullptr);
    close(fd);
    watched_.erase(fd);
}

void ConnectionServer::work() {
    for (;;) {
        Owned c;
        {
            std::unique_lock lock(mutex_);
            work_.wait(lock, [&] { return !queue_.empty() || quitting_; });
            if (queue_.empty()) return;
            c = std::move(queue_.front());
            queue_.pop_front();
            busy_.insert(c->fd);
        }
        answer(std::move(c));
    }
}

void ConnectionServer::answer(Owned c) {
    ConnectionStream stream(*c, limits_);
    bool closed = false;
    const bool last = c->last || ++c->requests >= limits_.max_requests || stopping_;
    const bool ok = handler_.answer(stream, last, closed);
    c->in.erase(0, stream.taken());
    c->lingering = !ok || closed || last;
    {
        const std::lock_guard lock(mutex_);
        busy_.erase(c->fd);
        returned_.push_back(std::move(c));
        if (busy_.empty()) all_idle_.notify_all();
    }
    const std::uint64_t one = 1;
    [[maybe_unused]] const auto n = ::write(wake_, &one, sizeof one);
}

void ConnectionServer::shut_down() {
    if (listener_ >= 0) {
        epoll_ctl(epoll_, EPOLL_CTL_DEL, listener_, nullptr);
        close(listener_);
        listener_ = -1;
    }
    // The requests already whole are answered (each with Connection: close);
    // those still arriving, and the idle connections, are closed now.
    std::unique_lock lock(mutex_);
    quitting_ = true;
    work_.notify_all();
    const bool drained = all_idle_.wait_for(lock, limits_.stop_drain, [&] { return busy_.empty() && queue_.empty(); });
    // Answers still held (a client reading its answer slower than the write
    // timeout allows, or sending a body a head was refused for): their reads
    // and writes fail now.
    if (!drained)
        for (const int fd : busy_) shutdown(fd, SHUT_RDWR);
    lock.unlock();
    for (auto& t : workers_) t.join();
    workers_.clear();
    for (Owned& c : returned_) close(c->fd);
    returned_.clear();
    for (auto& [fd, c] : watched_) close(fd);
    watched_.clear();
}

}  // namespace hrc::cli
