#pragma once
// `hrc serve`'s routes (docs/study.md): the page's three embedded files, the
// study's API (the StudyService's requests), and the live monitor, which
// answers only this machine (or --monitor-remote) and, for its figures and
// switch, only with the token printed at start.

#include "hrc/study/service.hpp"

#include <httplib.h>

#include <string>

namespace hrc::cli {

struct MonitorAccess {
    bool remote = false;        // answers other hosts than loopback too
    bool behind_proxy = false;  // every request is from another host (--behind-proxy)
    std::string token;          // X-Monitor-Token's value
};

/// The routes on `server`, each request answered by `service` (which must outlive the server).
void add_study_routes(httplib::Server& server, study::StudyService& service, const MonitorAccess& monitor);

}  // namespace hrc::cli
