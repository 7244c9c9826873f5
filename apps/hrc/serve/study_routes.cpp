// `hrc serve`'s routes (study_routes.hpp).

#include "study_routes.hpp"

#include "http_answers.hpp"
#include "monitor_assets.hpp"
#include "serve_assets.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <exception>
#include <iostream>

namespace hrc::cli {

using nlohmann::json;
using study::RequestError;

namespace {

/// Runs a handler; what it refuses becomes a 4xx with a JSON error, and
/// nothing it throws takes the server down.
template <class F>
void guarded(httplib::Response& res, F&& f) {
    try {
        send_json(res, 200, f());
    } catch (const RequestError& e) {
        if (e.retry_after > 0)
            res.set_header("Retry-After", std::to_string(static_cast<int>(std::ceil(e.retry_after))));
        send_error(res, e.status, e.what());
    } catch (const std::exception& e) {
        std::cerr << "hrc serve: error: " << e.what() << "\n";
        send_error(res, 500, "internal error");
    }
}

/// The request's body as a JSON value; a 400 when it is not JSON.
json body_of(const httplib::Request& req) {
    const json body = json::parse(req.body, nullptr, false);
    if (body.is_discarded()) throw RequestError(400, "the request body is not valid JSON");
    return body;
}

/// Whether the monitor refuses `req`, and if so its answer sent: a 404 (as
/// for any unknown path) unless from this machine (or --monitor-remote); for
/// its figures and switch (`need_token`), a 403 without the token. A request
/// through a reverse proxy (X-Forwarded-For or Forwarded), or any request with
/// --behind-proxy, is not from this machine, even if the proxy is.
bool monitor_refused(const httplib::Request& req, httplib::Response& res, const MonitorAccess& access,
                     bool need_token) {
    const std::string& from = req.remote_addr;
    const bool local = !access.behind_proxy && (from == "127.0.0.1" || from == "::1" || from == "::ffff:127.0.0.1") &&
                       !req.has_header("X-Forwarded-For") && !req.has_header("Forwarded");
    if (!local && !access.remote) {
        send_error(res, 404, "not found");
        return true;
    }
    if (!need_token) return false;
    // Compared in constant time: the answer's timing tells nothing of the token.
    const std::string given = req.get_header_value("X-Monitor-Token");
    const std::string& token = access.token;
    unsigned diff = given.size() == token.size() ? 0u : 1u;
    for (std::size_t i = 0; i < token.size(); ++i)
        diff |= static_cast<unsigned>(token[i] ^ (i < given.size() ? given[i] : 0));
    if (diff == 0) return false;
    send_error(res, 403, "the monitor needs the token hrc serve printed at start");
    return true;
}

/// The page: three embedded files, nothing read from disk, so no path can reach one.
void add_page(httplib::Server& server) {
    const auto asset = [&](const char* path, const char* content, const char* type) {
        server.Get(
            path, [content, type](const httplib::Request&, httplib::Response& res) { res.set_content(content, type); });
    };
    asset("/", serve_assets::html, "text/html; charset=utf-8");
    asset("/study.js", serve_assets::js, "text/javascript; charset=utf-8");
    asset("/study.css", serve_assets::css, "text/css; charset=utf-8");
    // Browsers ask for an icon on their own: no content rather than a 404 in the console.
    server.Get("/favicon.ico", [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
}

void add_api(httplib::Server& server, study::StudyService& service) {
    server.Post("/api/participants", [&](const httplib::Request& req, httplib::Response& res) {
        guarded(res, [&] {
            // An empty body is an empty object (the page of an earlier hrc sent {}).
            return service.create_participant(req.body.empty() ? json::object() : body_of(req));
        });
    });
    server.Get(R"(/api/participants/([0-9a-f]{32}))", [&](const httplib::Request& req, httplib::Response& res) {
        guarded(res, [&] { return service.state(req.matches[1]); });
    });
    server.Post(R"(/api/participants/([0-9a-f]{32})/([a-z]{1,20}))",
                [&](const httplib::Request& req, httplib::Response& res) {
                    guarded(res, [&] { return service.act(req.matches[1], req.matches[2], body_of(req)); });
                });
}

/// The live monitor (docs/study.md "The monitor"): read-only but for the
/// enrolment switch; a 404 to whom it does not answer, as for any unknown path.
void add_monitor(httplib::Server& server, study::StudyService& service, const MonitorAccess& access) {
    const auto monitor_asset = [&](const char* path, const char* content, const char* type) {
        server.Get(path, [access, content, type](const httplib::Request& req, httplib::Response& res) {
            if (monitor_refused(req, res, access, false)) return;
            res.set_content(content, type);
        });
    };
    monitor_asset("/monitor", monitor_assets::html, "text/html; charset=utf-8");
    monitor_asset("/monitor.js", monitor_assets::js, "text/javascript; charset=utf-8");
    monitor_asset("/monitor.css", monitor_assets::css, "text/css; charset=utf-8");
    server.Get("/api/monitor", [&service, access](const httplib::Request& req, httplib::Response& res) {
        if (monitor_refused(req, res, access, true)) return;
        guarded(res, [&] { return service.monitor(); });
    });
    server.Post("/api/monitor/enrolment", [&service, access](const httplib::Request& req, httplib::Response& res) {
        if (monitor_refused(req, res, access, true)) return;
        guarded(res, [&] {
            const json body = json::parse(req.body, nullptr, false);
            if (!body.is_object() || !body.contains("open") || !body["open"].is_boolean())
                throw RequestError(400, "enrolment: send {\"open\": true or false}");
            service.set_enrolment(body["open"].get<bool>());
            return service.monitor();
        });
    });
}

}  // namespace

void add_study_routes(httplib::Server& server, study::StudyService& service, const MonitorAccess& monitor) {
    add_page(server);
    add_api(server, service);
    add_monitor(server, service, monitor);
}

}  // namespace hrc::cli
