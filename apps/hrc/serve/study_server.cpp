// `hrc serve`'s HTTP side (cpp-httplib) and `hrc study export` (docs/study.md).

#include "study_server.hpp"

#include "serve_assets.hpp"

#include "hrc/io/choices.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/trial_csv.hpp"

#include <httplib.h>
#include <pthread.h>

#include <csignal>
#include <fstream>
#include <iostream>
#include <thread>

namespace hrc::cli::study {

using nlohmann::json;

namespace {

constexpr std::size_t max_body = 16 * 1024;  // [bytes]: the survey, the largest request, is under 1 KiB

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
        send_error(res, e.status, e.message);
    } catch (const std::exception& e) {
        std::cerr << "hrc serve: error: " << e.what() << "\n";
        send_error(res, 500, "internal error");
    }
}

void security_headers(httplib::Response& res) {
    // The page loads nothing from elsewhere; the policy makes the browser refuse it too.
    res.set_header("Content-Security-Policy",
                   "default-src 'self'; img-src 'self' data:; style-src 'self'; script-src 'self'; "
                   "connect-src 'self'; frame-ancestors 'none'");
    res.set_header("X-Content-Type-Options", "nosniff");
    res.set_header("Cache-Control", "no-store");
    res.set_header("Referrer-Policy", "no-referrer");
}

}  // namespace

int run_server(const ServeOptions& o) {
    // SIGINT and SIGTERM are taken by one thread (sigwait), which stops the
    // server: no handler runs inside an HTTP thread or the database.
    sigset_t signals;
    sigemptyset(&signals);
    sigaddset(&signals, SIGINT);
    sigaddset(&signals, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &signals, nullptr);

    const auto start = std::chrono::steady_clock::now();
    const Stimuli stimuli =
        load_stimuli(o.stimuli, static_cast<int>(std::max(1u, std::thread::hardware_concurrency())));
    Store store(o.db, study_schema, o.sync_full);
    store.claim_single_writer();  // the service keeps participants' records in memory
    StudyService service(store, stimuli, o.condition);

    httplib::Server server;
    server.new_task_queue = [n = o.threads] { return new httplib::ThreadPool(static_cast<std::size_t>(n)); };
    server.set_payload_max_length(max_body);
    server.set_tcp_nodelay(true);  // small JSON answers: no Nagle delay waiting for an ACK
    server.set_keep_alive_max_count(1000);
    server.set_read_timeout(30, 0);
    server.set_error_handler([](const httplib::Request&, httplib::Response& res) {
        if (!res.body.empty()) return;  // a handler's own JSON error
        security_headers(res);
        send_error(res, res.status,
                   res.status == 413   ? "request body too large (at most 16 KiB)"
                   : res.status == 404 ? "not found"
                                       : "bad request");
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr) {
        send_error(res, 500, "internal error");
    });
    server.set_pre_routing_handler([](const httplib::Request&, httplib::Response& res) {
        security_headers(res);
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

    server.Post("/api/participants", [&](const httplib::Request&, httplib::Response& res) {
        guarded(res, [&] { return service.create_participant(); });
    });
    server.Get(R"(/api/participants/([0-9a-f]{32}))", [&](const httplib::Request& req, httplib::Response& res) {
        guarded(res, [&] { return service.state(req.matches[1]); });
    });
    server.Post(R"(/api/participants/([0-9a-f]{32})/([a-z]{1,20}))",
                [&](const httplib::Request& req, httplib::Response& res) {
                    guarded(res, [&] {
                        const json body = json::parse(req.body, nullptr, false);
                        if (body.is_discarded()) throw RequestError{400, "the request body is not valid JSON"};
                        return service.act(req.matches[1], req.matches[2], body);
                    });
                });

    int port = o.port;
    if (port == 0) {
        port = server.bind_to_any_port(o.host);
        if (port < 0) throw InputError("hrc serve: cannot listen on " + o.host);
    } else if (!server.bind_to_port(o.host, port)) {
        throw InputError("hrc serve: cannot listen on " + o.host + ":" + std::to_string(port) +
                         " (in use, or not an address of this machine)");
    }
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const std::string shown = o.host.find(':') != std::string::npos ? "[" + o.host + "]" : o.host;
    std::cout << "hrc serve: http://" << shown << ":" << port << "/ (" << stimuli.main.size() << " stimuli from "
              << o.stimuli.string() << ", database " << o.db.string() << "; ready in " << std::fixed
              << std::setprecision(1) << secs << " s)" << std::endl;

    std::thread stopper([&] {
        int sig = 0;
        sigwait(&signals, &sig);
        std::cerr << "hrc serve: " << (sig == SIGINT ? "SIGINT" : "SIGTERM") << ", stopping" << std::endl;
        server.stop();
    });
    const bool ok = server.listen_after_bind();
    if (!ok && server.is_running()) std::cerr << "hrc serve: the listener failed\n";
    // listen_after_bind returned: stopped by the signal (or failed). Wake the
    // stopper if it is still waiting, so that it can be joined.
    pthread_kill(stopper.native_handle(), SIGTERM);
    stopper.join();
    std::cerr << "hrc serve: stopped; every answer is in " << o.db.string() << std::endl;
    return 0;
}

// ---------------------------------------------------------------------------
// hrc study export

namespace {

std::ofstream open_out(const std::filesystem::path& path, bool force) {
    std::error_code ec;
    if (!force && std::filesystem::exists(path, ec))
        throw InputError(path.string() + ": exists; add --force to replace it");
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    if (!out) throw InputError(path.string() + ": cannot open for writing");
    return out;
}

void close_out(std::ofstream& out, const std::filesystem::path& path) {
    out.flush();
    if (!out) throw InputError(path.string() + ": write error");
}

}  // namespace

void export_study(const std::filesystem::path& db, const std::filesystem::path& out, bool force) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(db, ec)) throw InputError(db.string() + ": no such database");
    Store store(db, study_schema);
    std::filesystem::create_directories(out, ec);
    if (ec) throw InputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
    // One read transaction: the five files are one snapshot even while the study runs.
    Store::Transaction snapshot(store, false);

    const auto trials_path = out / "trials.csv";
    std::ofstream trials = open_out(trials_path, force);
    trials << csv_header(false) << '\n';
    store.query(
        "SELECT t.csv_row FROM trials t JOIN participants p ON p.id = t.participant "
        "WHERE t.practice = 0 ORDER BY p.number, t.seq",
        {}, [&](Statement& s) { trials << s.text(0) << '\n'; });
    close_out(trials, trials_path);

    // The decisions of each finished trial's own attempt (an interrupted one is not the trial).
    const auto choices_path = out / "choices.csv";
    std::ofstream choices = open_out(choices_path, force);
    write_choices_header(choices);
    store.query(
        "SELECT d.choice_row FROM decisions d JOIN trials t ON t.participant = d.participant AND "
        "t.seq = d.seq AND t.attempt = d.attempt JOIN participants p ON p.id = d.participant "
        "WHERE t.practice = 0 ORDER BY p.number, d.seq, d.step",
        {}, [&](Statement& s) { choices << s.text(0) << '\n'; });
    close_out(choices, choices_path);

    const auto robot_column = [](const std::string& role, const std::string& condition) {
        return role == "predictive" ? condition : role;
    };
    const auto prefs_path = out / "preferences.csv";
    std::ofstream prefs = open_out(prefs_path, force);
    prefs << "participant,condition,block,trial,robot,colour,chosen\n";
    store.query(
        "SELECT p.number, p.condition, q.block, q.trials, q.role, p.colour_fixed, p.colour_reactive, "
        "p.colour_predictive FROM preferences q JOIN participants p ON p.id = q.participant "
        "ORDER BY p.number, q.block",
        {}, [&](Statement& s) {
            for (int k = 0; k < roles; ++k)
                prefs << s.integer(0) << ',' << s.text(1) << ',' << s.integer(2) << ',' << s.integer(3) << ','
                      << robot_column(role_names[static_cast<std::size_t>(k)], s.text(1)) << ',' << s.text(5 + k) << ','
                      << (s.text(4) == role_names[static_cast<std::size_t>(k)] ? 1 : 0) << '\n';
        });
    close_out(prefs, prefs_path);

    const auto survey_path = out / "survey.csv";
    std::ofstream survey = open_out(survey_path, force);
    survey << "participant,condition,robot,colour,scale,item,reversed,response\n";
    // Robots in role order, then the items in the table's order, the forced choices last.
    store.query(
        "SELECT p.number, p.condition, v.role, CASE v.role WHEN 'fixed' THEN p.colour_fixed WHEN 'reactive' THEN "
        "p.colour_reactive ELSE p.colour_predictive END, v.scale, v.item, v.reversed, v.response "
        "FROM survey v JOIN participants p ON p.id = v.participant ORDER BY p.number, "
        "v.scale = 'forced_choice', CASE v.role WHEN 'fixed' THEN 0 WHEN 'reactive' THEN 1 ELSE 2 END, "
        "CASE v.scale WHEN 'fluency' THEN 0 WHEN 'contribution' THEN 1 WHEN 'trust' THEN 2 WHEN 'capability' THEN 3 "
        "WHEN 'perceptiveness' THEN 4 ELSE 5 END, v.item = 'least', v.item",
        {}, [&](Statement& s) {
            survey << s.integer(0) << ',' << s.text(1) << ',' << robot_column(s.text(2), s.text(1)) << ',' << s.text(3)
                   << ',' << s.text(4) << ',' << s.text(5) << ',' << s.integer(6) << ',' << s.integer(7) << '\n';
        });
    close_out(survey, survey_path);

    const auto people_path = out / "participants.csv";
    std::ofstream people = open_out(people_path, force);
    people << "participant,condition,colours,attention_colours_ok,attention_final,completed,bonus_cents,"
              "completion_code\n";
    store.query(
        "SELECT p.number, p.condition, p.colour_fixed, p.colour_reactive, p.colour_predictive, "
        "p.attention_ok, coalesce(p.final_attention, ''), p.completion_code IS NOT NULL, "
        "(SELECT coalesce(sum(bonus_cents), 0) FROM trials WHERE participant = p.id), "
        "coalesce(p.completion_code, '') FROM participants p ORDER BY p.number",
        {}, [&](Statement& s) {
            const std::string cond = s.text(1);
            people << s.integer(0) << ',' << cond << ",fixed=" << s.text(2) << ";reactive=" << s.text(3) << ';' << cond
                   << '=' << s.text(4) << ',' << (s.is_null(5) ? "" : std::to_string(s.integer(5))) << ',' << s.text(6)
                   << ',' << s.integer(7) << ',' << s.integer(8) << ',' << s.text(9) << '\n';
        });
    close_out(people, people_path);
    snapshot.commit();
}

}  // namespace hrc::cli::study
