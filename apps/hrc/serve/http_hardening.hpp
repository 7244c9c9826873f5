#pragma once
// `hrc serve`'s HTTP hardening (docs/study.md "Security and robustness"): a
// bounded pool that refuses connections it has no worker for, small bodies
// only, timeouts for idle and half-sent requests, and every error answered
// as JSON with the security headers.

#include <httplib.h>

#include <cstddef>
#include <string>

namespace hrc::cli {

/// [bytes] a request body at most: the survey, the largest request, is under 1 KiB.
inline constexpr std::size_t max_body = 16 * 1024;

struct Hardening {
    int threads = 64;                        // workers: keep-alive connections served at once
    int read_timeout = 5;                    // [s]
    int keep_alive_timeout = 5;              // [s]
    std::string frame_ancestors = "'none'";  // the CSP's: who may show the page in a frame
    /// The port the server is bound to (read once it asks for its task queue, after the bind).
    const int* port = nullptr;
};

/// Sets `server`'s task queue, limits, timeouts and error, exception and
/// pre-routing handlers (the last refuses a full server's connections and
/// too large or chunked bodies before they are read).
void harden(httplib::Server& server, const Hardening& h);

}  // namespace hrc::cli
