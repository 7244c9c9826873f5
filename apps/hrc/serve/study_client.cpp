// hrc_study_client: drives `hrc serve` over HTTP as many participants at once
// (the load test) or with malformed requests (the fuzz test); docs/study.md,
// docs/performance.md. Usage:
//   hrc_study_client load URL [--participants N]   every participant from consent to completion code;
//                                                  prints the p50/p99 latency of the decide requests
//   hrc_study_client load URL --participants N --log   also prints "participant ID" when one is created and
//                                                  "finished ID SEQ" when the server acknowledged a finished trial
//   hrc_study_client load URL ... [--silent N] [--slow-headers N] [--tricklers N] [--trickle-for S]
//                    [--read-timeout S] [--bound-ms B]   the same beside slow clients (run_slow), paced by the
//                                                  server's read timeout S; every request must be answered or
//                                                  refused within B ms. A 503 is always waited out and sent again
//   hrc_study_client finish URL ID...              goes on with existing participants (after a restart) to the
//                                                  end; prints "resume ID SEQ", SEQ the trial they resume at
//   hrc_study_client steer URL [--participants N] [--trials K] [--rate R] [--speed S] [--complete]
//                                                  against hrc serve --control keys: N participants at once
//                                                  steer through K trials each, sending R batches of samples a
//                                                  second (60 samples a second of trial time; S: the trial's
//                                                  speed, a pilot server's); prints the batches' p50/p99 round
//                                                  trip. --complete: every trial and the questions after them,
//                                                  to the completion code (a whole keys study's data)
//   hrc_study_client steer URL ... --new-connections   each request on a connection of its own, as behind a
//                                                  reverse proxy that keeps no upstream connections (nginx's
//                                                  proxy_pass as docs/study.md sets it up)
//   hrc_study_client fuzz URL [--requests N] [--seed S]   random and mutated requests: every answer must be
//                                                  2xx or 4xx with a JSON body, never 5xx, and the server must live
// Exit 0 when every check holds, 1 otherwise.

#include <httplib.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace {

using nlohmann::json;

struct Url {
    std::string host;
    int port = 0;
};

Url parse_url(const std::string& url) {
    // http://HOST:PORT/
    const auto start = url.find("://");
    std::string rest = url.substr(start == std::string::npos ? 0 : start + 3);
    rest = rest.substr(0, rest.find('/'));
    const auto colon = rest.rfind(':');
    return {rest.substr(0, colon), std::stoi(rest.substr(colon + 1))};
}

std::atomic<int> failures{0};
std::mutex print_mutex;
void fail(const std::string& what) {
    ++failures;
    std::lock_guard lock(print_mutex);
    std::cout << "FAIL: " << what << std::endl;
}

// Every request's answer or refusal: how many, the 503s, the slowest [ms], and
// (when --bound-ms is given) each must come within the bound.
std::atomic<long> requests_sent{0}, full_refusals{0};
std::atomic<double> slowest_ms{0};
double bound_ms = 0;  // 0: no bound

void note_latency(const std::string& what, double ms) {
    ++requests_sent;
    for (double seen = slowest_ms; ms > seen && !slowest_ms.compare_exchange_weak(seen, ms);) {
    }
    if (bound_ms > 0 && ms > bound_ms) fail(what + " took " + std::to_string(ms) + " ms, over the bound");
}

/// One request; a 503 (the server is full: refused before it was looked at)
/// is waited out for its Retry-After and sent again, as the page does.
json call(httplib::Client& c, const std::string& method, const std::string& path, const json& body, int* status,
          double* ms = nullptr) {
    for (;;) {
        const auto t0 = std::chrono::steady_clock::now();
        httplib::Result r =
            method == "GET" ? c.Get(path.c_str()) : c.Post(path.c_str(), body.dump(), "application/json");
        const double took = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
        if (ms) *ms = took;
        note_latency(method + " " + path, took);
        if (!r) {
            *status = 0;
            return {};
        }
        *status = r->status;
        json answer = json::parse(r->body, nullptr, false);
        if (r->status != 503) return answer;
        ++full_refusals;
        if (!answer.is_object() || !answer.contains("error") || r->get_header_value("Connection") != "close") {
            fail(path + " -> 503 without a JSON error and Connection: close");
            return answer;
        }
        const int after = std::atoi(r->get_header_value("Retry-After").c_str());
        if (after < 1 || after > 60) {
            fail(path + " -> 503 with Retry-After \"" + r->get_header_value("Retry-After") + "\"");
            return answer;
        }
        std::this_thread::sleep_for(std::chrono::seconds(after));
    }
}

/// The participants' request times [ms] together: how many, p50, p99, the largest.
struct Latencies {
    std::size_t count = 0;
    double p50 = 0, p99 = 0, max = 0;
};
Latencies latencies(const std::vector<std::vector<double>>& per_participant) {
    std::vector<double> all;
    for (const auto& v : per_participant) all.insert(all.end(), v.begin(), v.end());
    std::sort(all.begin(), all.end());
    if (all.empty()) return {};
    const auto q = [&](double p) { return all[std::min(all.size() - 1, static_cast<std::size_t>(p * all.size()))]; };
    return {all.size(), q(0.50), q(0.99), all.back()};
}

bool log_events = false;
bool new_connections = false;  // steer: a connection per request (--new-connections)
void log_line(const std::string& line) {
    if (!log_events) return;
    std::lock_guard lock(print_mutex);
    std::cout << line << std::endl;
}

/// The questions between and after the trials (the preference, the survey,
/// the final question), answered at random from `rng`: the state after the
/// answer, or nullopt when `state` is not at one of them.
template <class Post>
std::optional<json> answer_question(Post& post, const std::string& base, const json& state, std::mt19937& rng) {
    const std::string phase = state.value("phase", "");
    if (phase == "preference")
        return post(base + "/preference", {{"block", state["block"]}, {"colour", state["colours"][rng() % 3]}});
    if (phase == "survey") {
        json likert;
        for (const auto& colour : state["colours"]) {
            json a = json::array();
            for (int i = 0; i < 11; ++i) a.push_back(1 + static_cast<int>(rng() % 7));
            likert[colour.get<std::string>()] = a;
        }
        return post(base + "/survey", {{"likert", likert}, {"most", "red"}, {"least", "blue"}});
    }
    if (phase == "final") return post(base + "/final", {{"answer", "yes"}});
    return std::nullopt;
}

/// One participant from consent to completion code, answering at random from
/// `seed`; or, with `existing`, that participant from where it is.
bool run_participant(const Url& url, unsigned seed, std::vector<double>& decide_ms, const std::string& existing = "") {
    httplib::Client c(url.host, url.port);
    c.set_keep_alive(true);
    c.set_tcp_nodelay(true);
    c.set_read_timeout(60, 0);  // a loaded machine: slow is measured, not a failure
    std::mt19937 rng(seed);
    int status = 0;
    const auto post = [&](const std::string& path, const json& body, double* ms = nullptr) {
        json j = call(c, "POST", path, body, &status, ms);
        if (status != 200) fail(path + " -> " + std::to_string(status) + " " + j.dump());
        return j;
    };
    std::string id = existing;
    json state;
    if (id.empty()) {
        // A 429 (too many new participants at once) is waited out, as the page does.
        json made = call(c, "POST", "/api/participants", json::object(), &status);
        for (int tries = 0; status == 429 && tries < 600; ++tries) {
            std::this_thread::sleep_for(std::chrono::milliseconds(200));
            made = call(c, "POST", "/api/participants", json::object(), &status);
        }
        if (status != 200) fail("/api/participants -> " + std::to_string(status) + " " + made.dump());
        if (status != 200) return false;
        id = made["participant"].get<std::string>();
        log_line("participant " + id);
    }
    const std::string base = "/api/participants/" + id;
    if (existing.empty()) {
        state = post(base + "/consent", {{"consent", true}});
        state = post(base + "/attention", {{"single", "orange"}, {"joint", "cyan"}});
    } else {
        state = call(c, "GET", base, {}, &status);
        if (status != 200) fail("resume " + id + " -> " + std::to_string(status));
        std::lock_guard lock(print_mutex);
        std::cout << "resume " << id << " " << state.value("seq", -1) << " " << state.value("phase", "") << std::endl;
    }
    for (int guard = 0; guard < 1000 && status == 200; ++guard) {
        const std::string phase = state.value("phase", "");
        if (phase == "practice" || phase == "trial") {
            const int seq = state["seq"];
            json t = post(base + "/trial", {{"seq", seq}});
            if (status != 200) return false;
            json seg = t["segment"];
            while (seg["pending"].get<bool>()) {
                const auto& rem = seg["remaining"];
                const std::string task = rem[rng() % rem.size()];
                double ms = 0;
                seg = post(base + "/decide", {{"seq", seq}, {"step", seg["step"]}, {"task", task}}, &ms);
                if (status != 200) return false;
                decide_ms.push_back(ms);
            }
            log_line("finished " + id + " " + std::to_string(seq));
            state = call(c, "GET", base, {}, &status);
        } else if (auto answered = answer_question(post, base, state, rng)) {
            state = std::move(*answered);
        } else if (phase == "done") {
            if (state.value("completion_code", "").empty()) fail("done without a completion code");
            return true;
        } else {
            fail("unexpected phase " + phase);
            return false;
        }
    }
    return false;
}

/// One participant of the keys study (hrc serve --control keys): consent, then
/// `trials` trials steered to the nearest remaining task (or, a third of the
/// time, another) at the layout's speed (standing on a joint task until it is
/// done), a batch every 1/rate s of wall time; each batch's round trip goes to
/// `batch_ms`.
bool steer_participant(const Url& url, int trials, double rate, double speed, bool complete, unsigned seed,
                       std::vector<double>& batch_ms) {
    using clock = std::chrono::steady_clock;
    httplib::Client c(url.host, url.port);
    c.set_keep_alive(!new_connections);
    c.set_tcp_nodelay(true);
    c.set_read_timeout(60, 0);
    int status = 0;
    const auto post = [&](const std::string& path, const json& body, double* ms = nullptr) {
        json j = call(c, "POST", path, body, &status, ms);
        if (status != 200) fail(path + " -> " + std::to_string(status) + " " + j.dump());
        return j;
    };
    json made = call(c, "POST", "/api/participants", json::object(), &status);
    for (int tries = 0; status == 429 && tries < 600; ++tries) {
        std::this_thread::sleep_for(std::chrono::milliseconds(200));
        made = call(c, "POST", "/api/participants", json::object(), &status);
    }
    if (status != 200) {
        fail("/api/participants -> " + std::to_string(status));
        return false;
    }
    const std::string base = "/api/participants/" + made["participant"].get<std::string>();
    post(base + "/consent", {{"consent", true}});
    json state = post(base + "/attention", {{"single", "orange"}, {"joint", "cyan"}});
    std::mt19937 rng(seed);
    for (int k = 0; (complete || k < trials) && status == 200;) {
        const std::string phase = state.value("phase", "");
        if (complete && phase == "done") return true;
        if (complete) {
            if (auto answered = answer_question(post, base, state, rng)) {
                state = std::move(*answered);
                continue;
            }
        }
        if (phase != "practice" && phase != "trial") {
            fail("steer: phase " + phase + " where a trial was due");
            return false;
        }
        ++k;
        const int seq = state["seq"];
        const json started = post(base + "/trial", {{"seq", seq}, {"speed", speed}});
        if (status != 200) return false;
        const json& layout = started["layout"];
        const double v = layout["speed"];
        std::map<std::string, std::pair<double, double>> where;
        for (const auto& task : layout["tasks"]) where[task["id"]] = {task["pos"][0], task["pos"][1]};
        double x = layout["human"][0], y = layout["human"][1], t = 0;
        json seg = started["segment"];
        std::string goal;
        // The trial's clock starts after the ready cue, as a page's does (docs/study.md "The keys study").
        const auto t0 = clock::now() + std::chrono::duration_cast<clock::duration>(
                                           std::chrono::duration<double>(started.value("ready", 0.0)));
        auto next = t0;
        for (int batch = 0; seg["pending"].get<bool>(); ++batch) {
            next += std::chrono::microseconds(static_cast<long>(1e6 / rate));
            std::this_thread::sleep_until(next);
            const double now_t = std::chrono::duration<double>(clock::now() - t0).count() * speed;
            // The nearest remaining task, or (a third of the time, for participants
            // who differ) another at random; kept until it is done.
            const auto& remaining = seg["remaining"];
            if (std::find(remaining.begin(), remaining.end(), goal) == remaining.end() && !remaining.empty()) {
                double best = 1e300;
                for (const auto& id : remaining) {
                    const auto [tx, ty] = where[id.get<std::string>()];
                    const double d = std::hypot(tx - x, ty - y);
                    if (d < best) best = d, goal = id.get<std::string>();
                }
                if (rng() % 3 == 0) goal = remaining[rng() % remaining.size()].get<std::string>();
            }
            const auto [gx, gy] = where.count(goal) ? where[goal] : std::make_pair(x, y);
            // 60 samples a second of wall time, as a page draws frames (at a pilot's
            // speed each covers more trial time); at most 100 a batch (the server
            // takes 16 KiB a request), the rest in the next.
            const double every = speed / 60;
            json samples = json::array();
            while ((t + every <= now_t || samples.empty()) && samples.size() < 100) {
                t += every;
                const double d = std::hypot(gx - x, gy - y), step = std::min(v * every, d);  // onto it, not past
                if (d > 1e-9) x += (gx - x) / d * step, y += (gy - y) / d * step;
                samples.push_back({t, x, y});
            }
            double ms = 0;
            seg = post(base + "/samples", {{"seq", seq}, {"batch", batch}, {"samples", samples}}, &ms);
            if (status != 200) return false;
            batch_ms.push_back(ms);
        }
        state = call(c, "GET", base, {}, &status);
    }
    return status == 200;
}

int steer(const Url& url, int participants, int trials, double rate, double speed, bool complete) {
    std::vector<std::vector<double>> ms(static_cast<std::size_t>(participants));
    std::atomic<int> finished{0};
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int p = 0; p < participants; ++p)
        threads.emplace_back([&, p] {
            std::this_thread::sleep_for(std::chrono::milliseconds(10 * p));
            if (steer_participant(url, trials, rate, speed, complete, static_cast<unsigned>(p) + 1,
                                  ms[static_cast<std::size_t>(p)]))
                ++finished;
        });
    for (auto& t : threads) t.join();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    const Latencies lat = latencies(ms);
    std::size_t over = 0;  // batches whose round trip was over 0.25 s: the robot stalls on the screen
    for (const auto& each : ms)
        over += static_cast<std::size_t>(std::count_if(each.begin(), each.end(), [](double m) { return m > 250; }));
    std::printf(
        "steer: %d of %d participants steered %s in %.1f s at %.0f batches/s%s; %zu batches: "
        "p50 %.2f ms, p99 %.2f ms, max %.2f ms, %zu over 250 ms\n",
        finished.load(), participants, complete ? "the whole study" : (std::to_string(trials) + " trials each").c_str(),
        secs, rate, new_connections ? ", a new connection per request" : "", lat.count, lat.p50, lat.p99, lat.max,
        over);
    if (finished.load() != participants) fail("not every participant steered through their trials");
    return failures.load() == 0 ? 0 : 1;
}

// Slow clients (docs/study.md, "Security and robustness"), each on a raw socket:
// `silent` sends half a request and then nothing; `slow_headers` sends one
// header line every read timeout + 1 s; `trickle` sends a byte every half read
// timeout for `trickle_for`, then the request's end. The first two start over
// until the participants are done; a trickler runs once. Each runs at least once.
enum class Slowness { silent, slow_headers, trickle };

struct SlowLoad {
    int silent = 0, slow_headers = 0, tricklers = 0;
    double read_timeout = 5;  // [s] the server's --read-timeout: the slow clients' pace
    double trickle_for = 10;  // [s]
};

struct SlowReport {
    std::mutex mutex;
    long connections = 0;
    double longest_held = 0;                      // [s] from a slow client's last byte to the server's answer or close
    std::map<std::string, long> trickle_answers;  // status: count
    double longest_trickle = 0;                   // [s] from a trickler's first byte to its answer
};

int connect_to(const Url& url) {
    addrinfo hints{};
    hints.ai_socktype = SOCK_STREAM;
    addrinfo* found = nullptr;
    if (getaddrinfo(url.host.c_str(), std::to_string(url.port).c_str(), &hints, &found) != 0) return -1;
    const int fd = socket(found->ai_family, found->ai_socktype, found->ai_protocol);
    if (fd >= 0 && connect(fd, found->ai_addr, found->ai_addrlen) != 0) {
        close(fd);
        freeaddrinfo(found);
        return -1;
    }
    freeaddrinfo(found);
    return fd;
}

/// Waits up to `seconds` for the server to answer or close; true when it did.
bool server_ended(int fd, double seconds) {
    pollfd p{fd, POLLIN, 0};
    return poll(&p, 1, static_cast<int>(seconds * 1000)) > 0;
}

bool send_all(int fd, const std::string& text) {
    return send(fd, text.data(), text.size(), MSG_NOSIGNAL) == static_cast<ssize_t>(text.size());
}

void run_slow(const Url& url, Slowness kind, const SlowLoad& load, const std::atomic<bool>& done, SlowReport& report) {
    using clock = std::chrono::steady_clock;
    const std::string start = "GET /favicon.ico HTTP/1.1\r\nHost: " + url.host + "\r\n";
    const auto seconds_since = [](clock::time_point t) {
        return std::chrono::duration<double>(clock::now() - t).count();
    };
    do {
        const int fd = connect_to(url);
        if (fd < 0) {
            fail("a slow client cannot connect");
            return;
        }
        const auto first = clock::now();
        auto last = first;
        bool ended = false;
        send_all(fd, start);
        if (kind == Slowness::silent) {
            ended = server_ended(fd, 120);
        } else if (kind == Slowness::slow_headers) {
            while (!ended && send_all(fd, "X-Slow: 1\r\n")) {
                last = clock::now();
                ended = server_ended(fd, load.read_timeout + 1);
            }
        } else {
            send_all(fd, "X-Trickle: ");
            while (!ended && seconds_since(first) < load.trickle_for && send_all(fd, "x")) {
                last = clock::now();
                ended = server_ended(fd, load.read_timeout / 2);
            }
            if (!ended && send_all(fd, "\r\n\r\n")) {
                last = clock::now();
                // Its answer, when the server let it send its whole request (within its read timeout).
                char answer[13] = {};
                if (server_ended(fd, 120) && recv(fd, answer, sizeof answer - 1, 0) > 0) {
                    const std::lock_guard<std::mutex> lock(report.mutex);
                    ++report.trickle_answers[std::string(answer).substr(9, 3)];
                    report.longest_trickle = std::max(report.longest_trickle, seconds_since(first));
                }
                ended = true;
            }
        }
        const double held = seconds_since(last);
        close(fd);
        if (!ended) fail("a slow client was neither answered nor closed");
        {
            const std::lock_guard<std::mutex> lock(report.mutex);
            ++report.connections;
            if (kind != Slowness::trickle) report.longest_held = std::max(report.longest_held, held);
        }
        if (kind == Slowness::trickle) return;
    } while (!done);
}

int load(const Url& url, int participants, const SlowLoad& slow) {
    std::vector<std::vector<double>> ms(static_cast<std::size_t>(participants));
    std::atomic<int> finished{0};
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<std::thread> threads;
    for (int p = 0; p < participants; ++p)
        threads.emplace_back([&, p] {
            // Arrivals 10 ms apart: people do not arrive in one instant (bursts: tests/cli/serve_bursts.sh).
            std::this_thread::sleep_for(std::chrono::milliseconds(10 * p));
            if (run_participant(url, static_cast<unsigned>(p) + 1, ms[static_cast<std::size_t>(p)])) ++finished;
        });
    std::atomic<bool> participants_done{false};
    SlowReport slow_report;
    std::vector<std::thread> slow_threads;
    const auto add_slow = [&](int n, Slowness kind) {
        for (int i = 0; i < n; ++i)
            slow_threads.emplace_back([&, kind] { run_slow(url, kind, slow, participants_done, slow_report); });
    };
    add_slow(slow.silent, Slowness::silent);
    add_slow(slow.slow_headers, Slowness::slow_headers);
    add_slow(slow.tricklers, Slowness::trickle);
    for (auto& t : threads) t.join();
    const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    participants_done = true;
    for (auto& t : slow_threads) t.join();
    const Latencies lat = latencies(ms);
    std::printf(
        "load: %d of %d participants finished in %.1f s; %zu decide requests: p50 %.2f ms, p99 %.2f ms, "
        "max %.2f ms\n",
        finished.load(), participants, secs, lat.count, lat.p50, lat.p99, lat.max);
    std::printf("load: %ld requests, %ld refused as full (503) and sent again, slowest answer or refusal %.0f ms",
                requests_sent.load(), full_refusals.load(), slowest_ms.load());
    if (bound_ms > 0) std::printf(" (bound %.0f ms)", bound_ms);
    std::printf("\n");
    if (!slow_threads.empty()) {
        std::string trickled;
        for (const auto& [code, n] : slow_report.trickle_answers)
            trickled += (trickled.empty() ? "" : ", ") + std::to_string(n) + " got " + code;
        std::printf(
            "load: slow clients (%d silent, %d one header per %.0f s, %d trickling for %.0f s): %ld connections; "
            "every silent and slow-header one answered or closed within %.1f s of its last byte; the tricklers "
            "that sent their whole request were answered %.1f s after their first byte at most (%s)\n",
            slow.silent, slow.slow_headers, slow.read_timeout + 1, slow.tricklers, slow.trickle_for,
            slow_report.connections, slow_report.longest_held, slow_report.longest_trickle,
            trickled.empty() ? "none answered" : trickled.c_str());
    }
    if (finished.load() != participants) fail("not every participant finished");
    return failures.load() == 0 ? 0 : 1;
}

int finish(const Url& url, const std::vector<std::string>& ids) {
    std::vector<std::thread> threads;
    std::atomic<int> finished{0};
    for (std::size_t i = 0; i < ids.size(); ++i)
        threads.emplace_back([&, i] {
            std::vector<double> ms;
            if (run_participant(url, static_cast<unsigned>(i) + 1000, ms, ids[i])) ++finished;
        });
    for (auto& t : threads) t.join();
    std::printf("finish: %d of %zu participants finished\n", finished.load(), ids.size());
    if (finished.load() != static_cast<int>(ids.size())) fail("not every participant finished");
    return failures.load() == 0 ? 0 : 1;
}

int fuzz(const Url& url, int requests, unsigned seed) {
    httplib::Client c(url.host, url.port);
    c.set_tcp_nodelay(true);
    std::mt19937 rng(seed);
    int status = 0;
    json made = call(c, "POST", "/api/participants", json::object(), &status);
    if (status != 200) {
        fail("cannot create a participant");
        return 1;
    }
    const std::string id = made["participant"];
    // Past consent and attention and into the first trial, so that the trial's
    // endpoints meet their real state (steps, tasks) and not only "not now".
    const std::string base = "/api/participants/" + id;
    call(c, "POST", base + "/consent", {{"consent", true}}, &status);
    call(c, "POST", base + "/attention", {{"single", "orange"}, {"joint", "cyan"}}, &status);
    call(c, "POST", base + "/trial", {{"seq", 0}}, &status);
    if (status != 200) fail("cannot start the fuzzed participant's first trial");
    const std::vector<std::string> actions = {"consent", "attention", "trial", "decide", "preference",
                                              "survey",  "final",     "nope",  "x",      "samples"};
    const std::vector<json> values = {nullptr,
                                      true,
                                      false,
                                      0,
                                      -1,
                                      1,
                                      2,
                                      3,
                                      7,
                                      8,
                                      2147483648LL,
                                      1e308,
                                      -0.5,
                                      "",
                                      "red",
                                      "orange",
                                      "cyan",
                                      "s1",
                                      "s2",
                                      "s3",
                                      "j1",
                                      "j2",
                                      "yes",
                                      std::string(300, 'a'),
                                      json::array(),
                                      json::object(),
                                      json::array({1, 2, 3}),
                                      "\xff\xfe"};
    const std::vector<std::string> keys = {"consent", "single", "joint", "seq",    "step", "task",  "block",  "colour",
                                           "likert",  "most",   "least", "answer", "zzz",  "batch", "samples"};
    const std::vector<std::string> raw = {"",
                                          "{",
                                          "}",
                                          "[]",
                                          "null",
                                          "{\"a\":",
                                          "{\"seq\":1e999}",
                                          "\"str\"",
                                          "{\"seq\": 0, \"seq\": 1}",
                                          std::string(20000, '{'),
                                          "{\"task\":\"\\u0000\"}"};
    int counts[6] = {0, 0, 0, 0, 0, 0};
    for (int i = 0; i < requests; ++i) {
        std::string path, body;
        const int kind = static_cast<int>(rng() % 10);
        const std::string who = rng() % 8 == 0 ? std::string(32, 'f') : id;
        path = "/api/participants/" + who + "/" + actions[rng() % actions.size()];
        if (kind < 6) {
            json b = json::object();
            const int n = static_cast<int>(rng() % 4);
            for (int k = 0; k < n; ++k) b[keys[rng() % keys.size()]] = values[rng() % values.size()];
            if (rng() % 4 == 0) {
                json likert;
                for (const char* colour : {"red", "blue", "yellow"}) {
                    json a = json::array();
                    const int len = rng() % 3 == 0 ? 10 + static_cast<int>(rng() % 3) : 11;
                    for (int j = 0; j < len; ++j) a.push_back(values[rng() % values.size()]);
                    likert[colour] = a;
                }
                b["likert"] = likert;
            }
            body = b.dump(-1, ' ', false, json::error_handler_t::replace);
        } else if (kind < 8) {
            body = raw[rng() % raw.size()];
        } else if (kind == 8) {
            const std::vector<std::string> paths = {"/../../etc/passwd",
                                                    "/%2e%2e/%2e%2e/etc/passwd",
                                                    "/study.js/..",
                                                    "/api/participants/../x",
                                                    "/api/participants/" + id + "/../../",
                                                    "/index.html",
                                                    "/api/participants/ZZZ",
                                                    "//etc/passwd"};
            path = paths[rng() % paths.size()];
        } else {
            body = std::string(20000 + rng() % 50000, 'x');  // above the 16 KiB limit
        }
        httplib::Result r =
            (kind == 8 && rng() % 2) ? c.Get(path.c_str()) : c.Post(path.c_str(), body, "application/json");
        if (!r) {
            fail("no answer to " + path + " (the server died?)");
            return 1;
        }
        const int s = r->status;
        counts[std::min(5, s / 100)]++;
        if (s >= 500) fail(path + " -> " + std::to_string(s) + " for body " + body.substr(0, 80));
        if (s >= 400 && !r->body.empty()) {
            const json e = json::parse(r->body, nullptr, false);
            if (e.is_discarded() || !e.contains("error"))
                fail(path + " -> " + std::to_string(s) + " without a JSON error");
        }
        if (s == 200 && r->get_header_value("Content-Type").find("passwd") != std::string::npos) fail("traversal");
        if (s == 200 && r->body.find("root:") != std::string::npos) fail(path + " served a system file");
    }
    // The participant can still go on after all that.
    json st = call(c, "GET", "/api/participants/" + id, {}, &status);
    if (status != 200) fail("the fuzzed participant's state -> " + std::to_string(status));
    std::printf("fuzz: %d requests: %d 2xx, %d 4xx, %d 5xx; server alive\n", requests, counts[2], counts[4], counts[5]);
    return failures.load() == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
    if (argc < 3) {
        std::fprintf(stderr, "usage: hrc_study_client load|steer|fuzz|finish URL [options] (see the file's head)\n");
        return 2;
    }
    const std::string mode = argv[1];
    const Url url = parse_url(argv[2]);
    int participants = 50, requests = 2000, trials = 4;
    double rate = 15, speed = 1;
    bool complete = false;
    unsigned seed = 1;
    SlowLoad slow;
    if (mode == "finish") return finish(url, std::vector<std::string>(argv + 3, argv + argc));
    for (int i = 3; i < argc; i += 2) {
        const std::string opt = argv[i];
        if (opt == "--log" || opt == "--complete" || opt == "--new-connections") {
            (opt == "--log" ? log_events : opt == "--complete" ? complete : new_connections) = true;
            --i;
            continue;
        }
        if (i + 1 >= argc) {
            std::fprintf(stderr, "%s needs a value\n", opt.c_str());
            return 2;
        }
        if (opt == "--participants")
            participants = std::stoi(argv[i + 1]);
        else if (opt == "--trials")
            trials = std::stoi(argv[i + 1]);
        else if (opt == "--rate")
            rate = std::stod(argv[i + 1]);
        else if (opt == "--speed")
            speed = std::stod(argv[i + 1]);
        else if (opt == "--requests")
            requests = std::stoi(argv[i + 1]);
        else if (opt == "--seed")
            seed = static_cast<unsigned>(std::stoul(argv[i + 1]));
        else if (opt == "--silent")
            slow.silent = std::stoi(argv[i + 1]);
        else if (opt == "--slow-headers")
            slow.slow_headers = std::stoi(argv[i + 1]);
        else if (opt == "--tricklers")
            slow.tricklers = std::stoi(argv[i + 1]);
        else if (opt == "--trickle-for")
            slow.trickle_for = std::stod(argv[i + 1]);
        else if (opt == "--read-timeout")
            slow.read_timeout = std::stod(argv[i + 1]);
        else if (opt == "--bound-ms")
            bound_ms = std::stod(argv[i + 1]);
        else {
            std::fprintf(stderr, "unknown option %s\n", opt.c_str());
            return 2;
        }
    }
    if (mode == "load") return load(url, participants, slow);
    if (mode == "fuzz") return fuzz(url, requests, seed);
    if (mode == "steer") return steer(url, participants, trials, rate, speed, complete);
    std::fprintf(stderr, "unknown mode %s\n", mode.c_str());
    return 2;
}
