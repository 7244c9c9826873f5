#pragma once
// `hrc serve`'s answers (docs/study.md "Security and robustness"): JSON bodies,
// JSON errors, and the security headers every answer carries.

#include "connection_server.hpp"

#include <httplib.h>
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <utility>
#include <vector>

namespace hrc::cli {

inline void send_json(httplib::Response& res, int status, const nlohmann::json& body) {
    res.status = status;
    res.set_content(body.dump(), "application/json");
}

inline void send_error(httplib::Response& res, int status, const std::string& message) {
    send_json(res, status, {{"error", message}});
}

/// The answer, then the connection's end (the accept path closes it: a
/// request httplib could not read leaves no way to find the next one).
inline void send_error_and_close(httplib::Response& res, int status, const std::string& message) {
    res.set_header("Connection", "close");
    send_error(res, status, message);
    RequestHandler::end_connection();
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

/// A whole HTTP answer with a JSON error, the security headers and `extra`,
/// ending its connection: those the accept path sends itself, with no worker
/// (connection_server.hpp's OwnAnswers).
inline std::string closing_answer(int status, const char* reason, const std::string& message,
                                  const std::string& frame_ancestors,
                                  const std::vector<std::pair<std::string, std::string>>& extra = {}) {
    httplib::Response res;
    security_headers(res, frame_ancestors);
    for (const auto& [name, value] : extra) res.set_header(name.c_str(), value);
    const std::string body = nlohmann::json{{"error", message}}.dump();
    std::string text = "HTTP/1.1 " + std::to_string(status) + " " + reason + "\r\n";
    for (const auto& [name, value] : res.headers) text += name + ": " + value + "\r\n";
    text += "Content-Type: application/json\r\nContent-Length: " + std::to_string(body.size()) +
            "\r\nConnection: close\r\n\r\n";
    return text + body;
}

}  // namespace hrc::cli
