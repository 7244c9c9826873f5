#pragma once
// `hrc serve`'s HTTP side (docs/study.md): the study's StudyService
// (include/hrc/study/service.hpp) behind cpp-httplib.

#include "hrc/study/design.hpp"
#include "hrc/study/service.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace hrc::cli {

struct ServeOptions {
    std::filesystem::path db;
    std::string host = "127.0.0.1";
    int port = 8080;  // 0: any free port
    std::filesystem::path stimuli;
    int threads = 64;  // requests answered at once (a whole request that finds none free within a grace: a 503)
    /// Connections the kernel holds until the server accepts them: a burst
    /// beyond it waits for a SYN retry (1 s, then 3 s). 512: the 64
    /// participants --threads is sized for, each a page load's 6 connections
    /// at once (a browser's most per host), and the 64 threads' own (docs/study.md).
    int backlog = 512;
    bool sync_full = true;  // SQLite synchronous=FULL (else NORMAL)
    /// [s] a request's line, headers and body must arrive whole within this of
    /// its first byte (else a 408); a connection idle between requests this
    /// long is closed (docs/study.md).
    int read_timeout = 5;
    int keep_alive_timeout = 5;
    /// The study: condition, pilot, creation limit, platform and exits,
    /// quota, abandonment, consent minutes (its platform_key is read here
    /// from `key_file`).
    study::StudyOptions study;
    std::filesystem::path key_file;  // the platform ids' hash key; "": beside the database (DB.key)
    bool monitor_remote = false;     // the monitor answers other hosts than loopback too
    /// Behind a reverse proxy on this machine: every request is taken as
    /// remote (the proxy's come from loopback, and a proxy may not say
    /// X-Forwarded-For), so the monitor answers only with monitor_remote.
    bool behind_proxy = false;
};

/// Serves until SIGINT or SIGTERM; prints the URL on stdout. Returns 0.
int run_server(const ServeOptions& options);

}  // namespace hrc::cli
