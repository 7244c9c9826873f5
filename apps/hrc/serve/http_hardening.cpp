// `hrc serve`'s HTTP hardening (http_hardening.hpp).

#include "http_hardening.hpp"

#include "http_answers.hpp"

#include <algorithm>
#include <chrono>
#include <thread>

namespace hrc::cli {
namespace {

constexpr int full_retry_after = 2;  // [s] the 503's Retry-After

/// The error handler's answer: a handler's own JSON error is left as it is.
void answer_error(httplib::Response& res, const std::string& frame_ancestors) {
    if (!res.body.empty()) return;
    // Once only: the pre-routing handler has set them when the request got that far.
    if (!res.has_header("Content-Security-Policy")) security_headers(res, frame_ancestors);
    const std::string message = res.status == 413   ? "request body too large (at most 16 KiB)"
                                : res.status == 404 ? "not found"
                                                    : "bad request";
    // A request httplib itself could not read (a 400, 413, 414...) leaves
    // the connection where the next request cannot be found: it ends here.
    if (res.status == 404)
        send_error(res, res.status, message);
    else
        send_error_and_close(res, res.status, message);
}

/// Before a request reaches a route: the headers, and the refusals that need no body.
httplib::Server::HandlerResponse before_routing(const httplib::Request& req, httplib::Response& res,
                                                const Hardening& h) {
    security_headers(res, h.frame_ancestors);
    if (h.test_hold && req.has_header("X-Test-Hold-Ms")) {
        const std::string ms = req.get_header_value("X-Test-Hold-Ms");
        if (!ms.empty() && ms.size() < 6 &&
            std::all_of(ms.begin(), ms.end(), [](char c) { return c >= '0' && c <= '9'; }))
            std::this_thread::sleep_for(std::chrono::milliseconds(std::min(std::stoi(ms), 10000)));
    }
    // Before the body is read (httplib reads it after this handler): a body
    // announced too large, or chunked (the page never sends one; its size is
    // not known in advance), is refused at once rather than read to its end
    // or to the read timeout; the accept path handed it over on its head and
    // closes the connection after the answer (connection_server.cpp's scan).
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
    server.set_payload_max_length(max_body);
    server.set_keep_alive_max_count(ConnectionLimits{}.max_requests);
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

OwnAnswers own_answers(const Hardening& h, const ConnectionLimits& limits) {
    const auto seconds = [](std::chrono::milliseconds ms) { return std::to_string(ms.count() / 1000); };
    return {
        closing_answer(503, "Service Unavailable",
                       "the study is full at the moment: every one of the server's " + std::to_string(h.threads) +
                           " threads is busy; try again in a few seconds",
                       h.frame_ancestors, {{"Retry-After", std::to_string(full_retry_after)}}),
        closing_answer(
            408, "Request Timeout",
            "the request did not arrive whole within the read timeout (" + seconds(limits.request_timeout) + " s)",
            h.frame_ancestors),
        closing_answer(431, "Request Header Fields Too Large",
                       "the request's line and headers are over " + std::to_string(limits.max_head / 1024) + " KiB",
                       h.frame_ancestors),
    };
}

}  // namespace hrc::cli
