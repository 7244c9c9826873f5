// `hrc serve`'s HTTP hardening (http_hardening.hpp).

#include "http_hardening.hpp"

#include "http_answers.hpp"
#include "refusing_thread_pool.hpp"

#include <algorithm>
#include <chrono>

namespace hrc::cli {
namespace {

// A connection that finds every worker busy waits this long for one, then is
// refused (503): long enough that one freed by a page's ending keep-alive is
// not missed, short enough that nobody waits unanswered.
constexpr std::chrono::milliseconds capacity_grace{300};
// The refusers: each answers a refused request as soon as its headers are in
// (a slow sender holds one for up to the read timeout).
constexpr std::size_t refuser_threads = 4;
constexpr int full_retry_after = 2;  // [s] the 503's Retry-After
// At a stop, requests in progress get this long to finish; connections still
// held then (a client trickling its request) are cut.
constexpr std::chrono::milliseconds stop_drain{2000};

/// The error handler's answer: a handler's own JSON error, or the 503 (its
/// body is written by a content provider), is left as it is.
void answer_error(httplib::Response& res, const std::string& frame_ancestors) {
    if (!res.body.empty() || (refusing_for_capacity() && res.status == 503)) return;
    // Once only: the pre-routing handler has set them when the request got that far.
    if (!res.has_header("Content-Security-Policy")) security_headers(res, frame_ancestors);
    const std::string message = res.status == 413   ? "request body too large (at most 16 KiB)"
                                : res.status == 404 ? "not found"
                                                    : "bad request";
    // A refuser answers once (a half-sent request's 400 too): kept, the
    // connection would hold it for the keep-alive timeout as well.
    if (refusing_for_capacity())
        send_error_and_close(res, res.status, message);
    else
        send_error(res, res.status, message);
}

/// Before a request reaches a route: the headers, and the refusals that need no body.
httplib::Server::HandlerResponse before_routing(const httplib::Request& req, httplib::Response& res,
                                                const Hardening& h) {
    security_headers(res, h.frame_ancestors);
    if (refusing_for_capacity()) {
        // Closed after the answer: on a kept connection the retry would be
        // refused again by this thread, never served by a worker.
        res.set_header("Retry-After", std::to_string(full_retry_after));
        send_error_and_close(res, 503,
                             "the study is full at the moment: every one of the server's " + std::to_string(h.threads) +
                                 " connections is in use; try again in a few seconds");
        return httplib::Server::HandlerResponse::Handled;
    }
    // Before the body is read (httplib reads it after this handler): a body
    // announced too large, or chunked (the page never sends one; its size is
    // not known in advance), is refused at once rather than read to its end
    // or to the read timeout. (httplib 0.11 cannot close the connection from
    // here: what such a client sends on is read as further requests, each
    // refused at once, and an idle one is closed after the keep-alive timeout.)
    const bool chunked = req.get_header_value("Transfer-Encoding").find("chunked") != std::string::npos;
    const std::string length = req.get_header_value("Content-Length");
    const bool digits = std::all_of(length.begin(), length.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) {
        send_error(res, 400, "Content-Length is not a number");
        return httplib::Server::HandlerResponse::Handled;
    }
    const bool too_long = !length.empty() && (length.size() > 12 || std::stoull(length) > max_body);
    if (chunked || too_long) {
        send_error(res, 413,
                   chunked ? "a chunked request body is not accepted (send at most 16 KiB with Content-Length)"
                           : "request body too large (at most 16 KiB)");
        return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
}

}  // namespace

void harden(httplib::Server& server, const Hardening& h) {
    server.new_task_queue = [n = h.threads, port = h.port] {
        return new RefusingThreadPool(static_cast<std::size_t>(n), refuser_threads, capacity_grace, stop_drain,
                                      [port] { shut_down_connections_on_port(*port); });
    };
    server.set_payload_max_length(max_body);
    server.set_tcp_nodelay(true);  // small JSON answers: no Nagle delay waiting for an ACK
    server.set_keep_alive_max_count(1000);
    // Idle and half-sent requests hold a worker thread: both are dropped within seconds.
    server.set_read_timeout(h.read_timeout, 0);
    server.set_keep_alive_timeout(h.keep_alive_timeout);
    server.set_error_handler([frame_ancestors = h.frame_ancestors](const httplib::Request&, httplib::Response& res) {
        answer_error(res, frame_ancestors);
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        send_error(res, 500, "internal error");
    });
    server.set_pre_routing_handler(
        [h](const httplib::Request& req, httplib::Response& res) { return before_routing(req, res, h); });
}

}  // namespace hrc::cli
