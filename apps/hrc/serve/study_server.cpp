// `hrc serve`'s HTTP side (cpp-httplib, docs/study.md): the study's service behind it.

#include "study_server.hpp"

#include "monitor_assets.hpp"
#include "refusing_thread_pool.hpp"
#include "serve_assets.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/keyed_hash.hpp"

#include "hrc/study/service.hpp"
#include "hrc/study/stimuli.hpp"
#include "hrc/study/study_store.hpp"

#include <httplib.h>
#include <pthread.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <thread>

namespace hrc::cli {

using study::RequestError;

using nlohmann::json;

namespace {

constexpr std::size_t max_body = 16 * 1024;  // [bytes]: the survey, the largest request, is under 1 KiB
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

void send_json(httplib::Response& res, int status, const json& body) {
    res.status = status;
    res.set_content(body.dump(), "application/json");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
    send_json(res, status, {{"error", message}});
}

/// Runs a handler; what it refuses becomes a 4xx with a JSON error, and
/// nothing it throws takes the server down.
template <class F>
void guarded(httplib::Response& res, F&& f) {
    try {
        send_json(res, 200, f());
    } catch (const RequestError& e) {
        if (e.retry_after > 0) res.set_header("Retry-After", std::to_string(static_cast<int>(std::ceil(e.retry_after))));
        send_error(res, e.status, e.what());
    } catch (const std::exception& e) {
        std::cerr << "hrc serve: error: " << e.what() << "\n";
        send_error(res, 500, "internal error");
    }
}

/// The answer, then the connection's end. httplib 0.11 reads further requests
/// on a connection whatever its answer's `Connection: close` says, but ends a
/// connection whose answer's body failed: this body is written whole, then
/// reported failed.
void send_error_and_close(httplib::Response& res, int status, const std::string& message) {
    res.status = status;
    res.set_header("Connection", "close");
    const std::string body = json{{"error", message}}.dump();
    res.set_content_provider(body.size(), "application/json",
                             [body](std::size_t offset, std::size_t length, httplib::DataSink& sink) {
                                 sink.write(body.data() + offset, length);
                                 return false;
                             });
}

/// `frame_ancestors`: who may show the page in a frame (MTurk shows a HIT's page in one; else nobody).
void security_headers(httplib::Response& res, const std::string& frame_ancestors) {
    // The page loads nothing from elsewhere; the policy makes the browser refuse it too.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
                   "connect-src 'self'; frame-ancestors " +
                       frame_ancestors);
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    res.set_header("Referrer-Policy", "no-referrer");
}

/// Whether the monitor refuses `req`, and if so its answer sent: a 404 (as
/// for any unknown path) unless from this machine (or --monitor-remote); for
/// its figures and switch (`need_token`), a 403 without the token. A request
/// through a reverse proxy (X-Forwarded-For or Forwarded) is not from this
/// machine, even if the proxy is.
bool monitor_refused(const httplib::Request& req, httplib::Response& res, bool remote, const std::string& token,
                     bool need_token) {
    const std::string& from = req.remote_addr;
    const bool local = (from == "127.0.0.1" || from == "::1" || from == "::ffff:127.0.0.1") &&
                       !req.has_header("X-Forwarded-For") && !req.has_header("Forwarded");
    if (!local && !remote) {
        send_error(res, 404, "not found");
        return true;
    }
    if (!need_token) return false;
    // Compared in constant time: the answer's timing tells nothing of the token.
    const std::string given = req.get_header_value("X-Monitor-Token");
    unsigned diff = given.size() == token.size() ? 0u : 1u;
    for (std::size_t i = 0; i < token.size(); ++i)
        diff |= static_cast<unsigned>(token[i] ^ (i < given.size() ? given[i] : 0));
    if (diff == 0) return false;
    send_error(res, 403, "the monitor needs the token hrc serve printed at start");
    return true;
}

}  // namespace

int run_server(const ServeOptions& o) {
    // SIGINT and SIGTERM are taken by one thread (sigwait), which stops the
    // server: no handler runs inside an HTTP thread or the database. It waits
    // from the very start, so a signal during start-up is taken too.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);
    std::atomic<bool> stop_requested{false}, listen_returned{false};
    httplib::Server* listening = nullptr;  // set (under `stopping`) once the server exists
    std::mutex stopping;
    std::thread stopper([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        if (listen_returned) return;  // woken by run_server's own end
        std::cerr << "hrc serve: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
        stop_requested = true;
        // httplib's stop() does nothing until listen_after_bind is running
        // (yhirose/cpp-httplib#1645): wait for it to run, then stop it once
        // (a second stop() would close the closed socket again).
        while (!listen_returned) {
            {
                const std::lock_guard<std::mutex> lock(stopping);
                if (listening && listening->is_running()) {
                    listening->stop();
                    return;
                }
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(10));
        }
    });
    // The stopper is joined on every way out, an exception's too.
    struct StopperJoin {
        std::thread& thread;
        std::atomic<bool>& done;
        ~StopperJoin() {
            done = true;
            pthread_kill(thread.native_handle(), SIGTERM);  // wakes its sigwait if it still waits
            thread.join();
        }
    } join_stopper{stopper, listen_returned};

    const auto start = std::chrono::steady_clock::now();
    const study::Stimuli stimuli =
        study::load_stimuli(o.stimuli, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    study::StudyStore store(o.db, o.sync_full, &std::cerr);  // a database of an earlier hrc: migrated, after a backup
    store.claim_single_writer();  // the service keeps participants' records in memory
    study::StudyOptions options = o.study;
    if (options.platform != study::Platform::none)
        options.platform_key =
            study::load_or_make_key(o.key_file.empty() ? std::filesystem::path(o.db.string() + ".key") : o.key_file);
    study::StudyService service(store, stimuli, options);
    const std::string frame_ancestors =
        options.platform == study::Platform::mturk ? "https://www.mturk.com https://workersandbox.mturk.com" : "'none'";
    const std::string monitor_token = study::random_hex(16);

    httplib::Server server;
    int port = o.port;  // the bound one, known before httplib asks for its task queue
    server.new_task_queue = [n = o.threads, &port] {
        return new RefusingThreadPool(static_cast<std::size_t>(n), refuser_threads, capacity_grace, stop_drain,
                                      [&port] { shut_down_connections_on_port(port); });
    };
    server.set_payload_max_length(max_body);
    server.set_tcp_nodelay(true);  // small JSON answers: no Nagle delay waiting for an ACK
    server.set_keep_alive_max_count(1000);
    // Idle and half-sent requests hold a worker thread: both are dropped within seconds.
    server.set_read_timeout(o.read_timeout, 0);
    server.set_keep_alive_timeout(o.keep_alive_timeout);
    server.set_error_handler([&](const httplib::Request&, httplib::Response& res) {
        // A handler's own JSON error, or the 503 (its body is written by a content provider).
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
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        send_error(res, 500, "internal error");
    });
    server.set_pre_routing_handler([&, threads = o.threads](const httplib::Request& req, httplib::Response& res) {
        security_headers(res, frame_ancestors);
        if (refusing_for_capacity()) {
            // Closed after the answer: on a kept connection the retry would be
            // refused again by this thread, never served by a worker.
            res.set_header("Retry-After", std::to_string(full_retry_after));
            send_error_and_close(res, 503,
                                 "the study is full at the moment: every one of the server's " +
                                     std::to_string(threads) + " connections is in use; try again in a few seconds");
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
    });

    // The page: three embedded files, nothing read from disk, so no path can reach one.
    const auto asset = [&](const char* path, const char* content, const char* type) {
        server.Get(
            path, [content, type](const httplib::Request&, httplib::Response& res) { res.set_content(content, type); });
    };
    asset("/", serve_assets::html, "text/html; charset=utf-8");
    asset("/study.js", serve_assets::js, "text/javascript; charset=utf-8");
    asset("/study.css", serve_assets::css, "text/css; charset=utf-8");
    // Browsers ask for an icon on their own: no content rather than a 404 in the console.
    server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });

    server.Post("/api/participants", [&](const httplib::Request& req, httplib::Response& res) {
        guarded(res, [&] {
            // An empty body is an empty object (the page of an earlier hrc sent {}).
            const json body = req.body.empty() ? json::object() : json::parse(req.body, nullptr, false);
            if (body.is_discarded()) throw RequestError(400, "the request body is not valid JSON");
            return service.create_participant(body);
        });
    });
    server.Get(R"(/api/participants/([0-9a-f]{32}))", [&](const httplib::Request& req, httplib::Response& res) {
        guarded(res, [&] { return service.state(req.matches[1]); });
    });
    server.Post(R"(/api/participants/([0-9a-f]{32})/([a-z]{1,20}))",
                [&](const httplib::Request& req, httplib::Response& res) {
                    guarded(res, [&] {
                        const json body = json::parse(req.body, nullptr, false);
                        if (body.is_discarded()) throw RequestError(400, "the request body is not valid JSON");
                        return service.act(req.matches[1], req.matches[2], body);
                    });
                });

    // The live monitor (docs/study.md "The monitor"): read-only but for the
    // enrolment switch; a 404 to whom it does not answer, as for any unknown path.
    const auto monitor_asset = [&](const char* path, const char* content, const char* type) {
        server.Get(path, [&, content, type](const httplib::Request& req, httplib::Response& res) {
            if (monitor_refused(req, res, o.monitor_remote, monitor_token, false)) return;
            res.set_content(content, type);
        });
    };
    monitor_asset("/monitor", monitor_assets::html, "text/html; charset=utf-8");
    monitor_asset("/monitor.js", monitor_assets::js, "text/javascript; charset=utf-8");
    monitor_asset("/monitor.css", monitor_assets::css, "text/css; charset=utf-8");
    server.Get("/api/monitor", [&](const httplib::Request& req, httplib::Response& res) {
        if (monitor_refused(req, res, o.monitor_remote, monitor_token, true)) return;
        guarded(res, [&] { return service.monitor(); });
    });
    server.Post("/api/monitor/enrolment", [&](const httplib::Request& req, httplib::Response& res) {
        if (monitor_refused(req, res, o.monitor_remote, monitor_token, true)) return;
        guarded(res, [&] {
            const json body = json::parse(req.body, nullptr, false);
            if (!body.is_object() || !body.contains("open") || !body["open"].is_boolean())
                throw RequestError(400, "enrolment: send {\"open\": true or false}");
            service.set_enrolment(body["open"].get<bool>());
            return service.monitor();
        });
    });

    if (port == 0) {
        port = server.bind_to_any_port(o.host);
        if (port < 0) throw InputError("hrc serve: cannot listen on " + o.host);
    } else if (!server.bind_to_port(o.host, port)) {
        throw InputError("hrc serve: cannot listen on " + o.host + ":" + std::to_string(port) +
                         " (in use, or not an address of this machine)");
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string shown = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
    // Ready, unless a stop was asked during start-up (then it never listens: below).
    if (!stop_requested) {
        std::cout << "hrc serve: http://" << shown << ":" << port << "/ (" << stimuli.main.size() << " stimuli from "
                  << o.stimuli.string() << ", database " << o.db.string() << "; ready in " << std::fixed
                  << std::setprecision(1) << secs << " s)" << std::endl;
        // Where the experimenter watches, and what the consent says (docs/study.md).
        std::cout << "hrc serve: monitor: http://" << (o.host == "0.0.0.0" || o.host == "::" ? "127.0.0.1" : shown)
                  << ":" << port << "/monitor#" << monitor_token << std::endl;
        std::cout << "hrc serve: the consent says about " << service.consent_minutes() << " minutes ("
                  << service.consent_basis() << ")" << std::endl;
    }

    {
        const std::lock_guard<std::mutex> lock(stopping);
        listening = &server;
    }
    // A signal before this point: never listen (the stopper's loop covers the
    // moment between this check and the listener's start).
    bool ok = true;
    if (!stop_requested) {
        // A test hook (tests/cli/serve_signals.sh): widens that moment, where a
        // stop was once lost, from microseconds to what a loaded machine gives.
        if (const char* delay = std::getenv("HRC_SERVE_TEST_LISTEN_DELAY_MS"))
            std::this_thread::sleep_for(std::chrono::milliseconds(std::atoi(delay)));
        ok = server.listen_after_bind();
    }
    if (!ok) std::cerr << "hrc serve: the listener failed\n";
    {
        const std::lock_guard<std::mutex> lock(stopping);
        listening = nullptr;
        listen_returned = true;
    }
    std::cerr << "hrc serve: stopped; every answer is in " << o.db.string() << std::endl;
    return 0;
}

}  // namespace hrc::cli
