// `hrc serve`'s HTTP side (cpp-httplib, docs/study.md): the study's service
// behind it, with the stop on a signal (stop_signals.cpp), the HTTP hardening
// (http_hardening.cpp) and the routes (study_routes.cpp).

#include "study_server.hpp"

#include "connection_server.hpp"
#include "http_hardening.hpp"
#include "stop_signals.hpp"
#include "study_routes.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/keyed_hash.hpp"
#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/study_store.hpp"

#include <httplib.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <thread>

namespace hrc::cli {
namespace {

/// Ready: where the page and the monitor are, and what the consent says (docs/study.md).
void print_ready(const ServeOptions& o, int port, const study::Stimuli& stimuli, const study::StudyService& service,
                 const std::string& monitor_token, double secs) {
    const std::string shown = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
    std::cout << "hrc serve: http://" << shown << ":" << port << "/ (" << stimuli.main.size() << " stimuli from "
              << o.stimuli.string() << ", database " << o.db.string() << "; ready in " << std::fixed
              << std::setprecision(1) << secs << " s)" << std::endl;
    std::cout << "hrc serve: monitor: http://" << (o.host == "0.0.0.0" || o.host == "::" ? "127.0.0.1" : shown) << ":"
              << port << "/monitor#" << monitor_token << std::endl;
    std::cout << "hrc serve: the consent says about " << service.consent_minutes() << " minutes ("
              << service.consent_basis() << ")" << std::endl;
}

}  // namespace

int run_server(const ServeOptions& o) {
    StopSignals stop;  // from the very start; joined on every way out, an exception's too
    const auto start = std::chrono::steady_clock::now();
    const study::Stimuli stimuli =
        study::load_stimuli(o.stimuli, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    study::StudyStore store(o.db, o.sync_full, &std::cerr);  // a database of an earlier hrc: migrated, after a backup
    store.claim_single_writer();                             // the service keeps participants' records in memory
    study::StudyOptions options = o.study;
    if (options.platform != study::Platform::none)
        options.platform_key =
            study::load_or_make_key(o.key_file.empty() ? std::filesystem::path(o.db.string() + ".key") : o.key_file);
    study::StudyService service(store, stimuli, options);
    const std::string monitor_token = study::random_hex(16);

    Hardening hardening{o.threads, o.keep_alive_timeout, "'none'", std::getenv("HRC_SERVE_TEST_HOLD") != nullptr};
    if (options.platform == study::Platform::mturk)
        hardening.frame_ancestors = "https://www.mturk.com https://workersandbox.mturk.com";
    RequestHandler handler;
    harden(handler, hardening);
    add_study_routes(handler, service, {o.monitor_remote, o.behind_proxy, monitor_token});
    ConnectionLimits limits;
    limits.workers = o.threads;
    limits.backlog = o.backlog;
    limits.request_timeout = std::chrono::seconds(o.read_timeout);
    limits.idle_timeout = std::chrono::seconds(o.keep_alive_timeout);
    limits.max_body = max_body;
    ConnectionServer server(handler, limits, own_answers(hardening, limits));
    const int port = server.bind(o.host, o.port);
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    // Ready, unless a stop was asked during start-up (then it never serves: below).
    if (!stop.requested()) print_ready(o, port, stimuli, service, monitor_token, secs);

    stop.listening(server);
    // A signal before this point: never serve (one after it stops the server,
    // even before its run begins).
    if (!stop.requested()) {
        // A test hook (tests/cli/serve_signals.sh): widens that moment, where a
        // stop was once lost, from microseconds to what a loaded machine gives.
        if (const char* delay = std::getenv("HRC_SERVE_TEST_LISTEN_DELAY_MS"))
            std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(delay)));
        server.run();
    }
    stop.ended();
    std::cerr << "hrc serve: stopped; every answer is in " << o.db.string() << std::endl;
    return 0;
}

}  // namespace hrc::cli
