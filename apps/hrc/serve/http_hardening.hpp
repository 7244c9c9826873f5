#pragma once
// `hrc serve`'s HTTP hardening (docs/study.md "Security and robustness"):
// small bodies only, refused on their head; every error answered as JSON with
// the security headers; and the answers the accept path sends itself
// (connection_server.hpp), which also holds the timeouts and the 503.

#include "connection_server.hpp"

#include <httplib.h>

#include <cstddef>
#include <string>

namespace hrc::cli {

/// [bytes] a request body at most: the survey, the largest request, is under 1 KiB.
inline constexpr std::size_t max_body = 16 * 1024;

struct Hardening {
    int threads = 64;                        // workers: requests answered at once
    int keep_alive_timeout = 5;              // [s] what the answers' Keep-Alive header says
    std::string frame_ancestors = "'none'";  // the CSP's: who may show the page in a frame
    /// A test hook (tests/cli/serve_capacity.sh, HRC_SERVE_TEST_HOLD=1): a
    /// request with `X-Test-Hold-Ms: N` holds its worker N ms (at most 10 s),
    /// as a slow disk or a busy CPU would.
    bool test_hold = false;
};

/// Sets `server`'s limits and its error, exception and pre-routing handlers
/// (the last refuses too large or chunked bodies before they are read).
void harden(httplib::Server& server, const Hardening& h);

/// The 503, 408 and 431 the accept path sends itself, with their JSON errors and headers.
OwnAnswers own_answers(const Hardening& h, const ConnectionLimits& limits);

}  // namespace hrc::cli
