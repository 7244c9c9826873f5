#pragma once
// `hrc serve`'s answers (docs/study.md "Security and robustness"): JSON bodies,
// JSON errors, and the security headers every answer carries.

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

namespace hrc::cli {

inline void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
    res.status = status;
    res.set_content(body.dump(), "application/json");
}

inline void send_error(httplib::Response& res, int status, const std::string& message) {
    send_json(res, status, {{"error", message}});
}

/// The answer, then the connection's end. httplib 0.11 reads further requests
/// on a connection whatever its answer's `Connection: close` says, but ends a
/// connection whose answer's body failed: this body is written whole, then
/// reported failed.
inline void send_error_and_close(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_header("Connection", "close");
    const std::string body = nlohmann::json{{"error", message}}.dump();
    res.set_content_provider(body.size(), "application/json",
                             [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                                 sink.write(body.data() + offset, length);
                                 return false;
                             });
}

/// `frame_ancestors`: who may show the page in a frame (MTurk shows a HIT's page in one; else nobody).
inline void security_headers(httplib::Response& res, const std::string& frame_ancestors) {
    // The page loads nothing from elsewhere; the policy makes the browser refuse it too.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
                   "connect-src 'self'; frame-ancestors " +
                       frame_ancestors);
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    res.set_header("Referrer-Policy", "no-referrer");
}

}  // namespace hrc::cli
