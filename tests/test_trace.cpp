// Trial traces (docs/trace.md): what a trace holds is checked against the
// trial's own result and against the motion rules, and every flaw of a
// broken trace is an error naming its line. Pictures of layouts and trials.

#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/simulation.hpp"
#include "hrc/io/svg.hpp"
#include "hrc/io/trace.hpp"
#include "test_support.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <map>
#include <random>
#include <regex>
#include <sstream>

using namespace hrc;

namespace {

// A single task and a joint one on a line between the two agents.
Layout two_tasks() {
    Layout layout;
    layout.name = "two";
    layout.human = Vec2(0, 0);
    layout.robot = Vec2(4, 0);
    layout.tasks.push_back({"s1", TaskKind::single, Vec2(1, 0)});
    layout.tasks.push_back({"j1", TaskKind::joint, Vec2(3, 0)});
    return layout;
}

Layout random_layout(std::mt19937_64& rng, int n, double p_joint) {
    const AllocationProblem p = test::random_problem(rng, n, p_joint);
    Layout l;
    l.name = "random";
    l.human = p.agent(Agent::human).pos;
    l.robot = p.agent(Agent::robot).pos;
    for (std::size_t i = 0; i < p.tasks.size(); ++i) {
        std::string id = p.tasks[i].joint ? "j" : "s";
        id += std::to_string(i);
        l.tasks.push_back({id, p.tasks[i].joint ? TaskKind::joint : TaskKind::single, p.tasks[i].pos});
    }
    return l;
}

struct Written {
    std::string text;
    TrialResult result;
    std::string result_json;
};

// A trace as hrc simulate --trace writes it: header, the engine's records, result.
Written write_trace(const Layout& layout, const TrialSettings& s) {
    auto allocator = make_search_allocator();
    auto robot = make_robot(s.robot, layout, s.inference);
    std::ostringstream out;
    out << trace_header_record(layout, s, "test") << '\n';
    TrialOptions options = s.trial;
    TraceWriter writer(out, layout);
    options.observer = &writer;
    Written w;
    w.result = run_trial(layout, *robot, s.human, s.seed, *allocator, options);
    w.result_json = trial_record_json(trial_record(layout, s, w.result));
    out << trace_result_record(trial_record(layout, s, w.result)) << '\n';
    w.text = out.str();
    return w;
}

Trace read(const std::string& text) {
    std::istringstream in(text);
    return read_trace(in, "t.jsonl");
}

std::vector<std::string> lines_of(const std::string& text) {
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string l; std::getline(in, l);) lines.push_back(l);
    return lines;
}

std::string join(const std::vector<std::string>& lines) {
    std::string out;
    for (const auto& l : lines) out += l + "\n";
    return out;
}

}  // namespace

TEST_CASE("trace: a trace reads back and agrees with its trial's result and the motion rules", "[trace]") {
    std::mt19937_64 rng(test::property_seed);
    const int cases = std::max(4, test::property_cases / 25);
    for (int c = 0; c < cases; ++c) {
        const Layout layout = random_layout(rng, 5 + c % 3, 0.4);
        for (RobotKind kind : all_robot_kinds) {
            TrialSettings s;
            s.robot = kind;
            s.seed = 1000 + static_cast<std::uint64_t>(c);
            const Written w = write_trace(layout, s);
            const Trace t = read(w.text);
            INFO("case " << c << " robot " << to_string(kind));
            CHECK(t.version == trace_format_version);
            CHECK(t.hrc_version == "test");
            CHECK(layout_to_json(t.layout) == layout_to_json(layout));
            CHECK(t.settings.robot == kind);
            CHECK(t.settings.seed == s.seed);
            CHECK(t.settings.trial.dt == s.trial.dt);
            CHECK(trial_settings_json(t.settings, t.trajectory_samples) == trial_settings_json(s));
            CHECK(trial_record_json(t.result) == w.result_json);
            CHECK(t.result.completion_time == w.result.completion_time);

            // Steps on the grid t_k = k dt from 0; re-plans counted as the result does.
            REQUIRE(!t.steps.empty());
            for (std::size_t k = 0; k < t.steps.size(); ++k)
                CHECK(t.steps[k].t == (k == 0 ? 0.0 : static_cast<double>(k) * s.trial.dt));
            CHECK(std::count_if(t.replans.begin(), t.replans.end(), [](const TraceReplan& p) { return p.counted; }) ==
                  w.result.replans);
            CHECK(t.replans.front().reason == ReplanReason::initial);

            // Positions: between consecutive records neither agent moves faster
            // than the layout's speed (so an event's positions are those at its
            // time), and an agent completing or waiting on a task is on it.
            std::vector<std::pair<int, std::pair<double, std::pair<Vec2, Vec2>>>> keys;
            for (const auto& x : t.steps) keys.push_back({x.line, {x.t, {x.human, x.robot}}});
            for (const auto& x : t.events) keys.push_back({x.line, {x.t, {x.human, x.robot}}});
            std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
            for (std::size_t i = 1; i < keys.size(); ++i) {
                const double dt = keys[i].second.first - keys[i - 1].second.first;
                CHECK((keys[i].second.second.first - keys[i - 1].second.second.first).norm() <=
                      layout.speed * dt + 1e-9);
                CHECK((keys[i].second.second.second - keys[i - 1].second.second.second).norm() <=
                      layout.speed * dt + 1e-9);
            }
            std::vector<int> completed(layout.tasks.size(), 0);
            // docs/trace.md: contested = a single task completed by one agent
            // while the other's last target was it and it was not waiting, or by both.
            int contested = 0;
            TaskIndex human_target = -1, robot_target = -1;
            bool robot_waiting = false, human_waiting = false;
            std::size_t replan = 0;
            for (const TraceEvent& e : t.events) {
                // Re-plans before this event that left the robot nothing stop it.
                for (; replan < t.replans.size() && t.replans[replan].line < e.line; ++replan)
                    if (t.replans[replan].status != SolveStatus::infeasible && t.replans[replan].robot.empty() &&
                        !robot_waiting)
                        robot_target = -1;
                const Vec2 at = layout.tasks[static_cast<std::size_t>(e.task)].pos;
                const bool single = !is_joint(layout.tasks[static_cast<std::size_t>(e.task)]);
                switch (e.kind) {
                    case TraceEventKind::human_target: human_target = e.task, human_waiting = false; break;
                    case TraceEventKind::robot_target: robot_target = e.task, robot_waiting = false; break;
                    case TraceEventKind::wait:
                        CHECK(!single);
                        CHECK(((e.by == Actor::human ? e.human : e.robot) - at).norm() == 0);
                        (e.by == Actor::human ? human_waiting : robot_waiting) = true;
                        break;
                    case TraceEventKind::complete:
                        ++completed[static_cast<std::size_t>(e.task)];
                        if (e.by != Actor::robot) CHECK((e.human - at).norm() == 0);
                        if (e.by != Actor::human) CHECK((e.robot - at).norm() == 0);
                        if (single && (e.by == Actor::both ||
                                       (e.by == Actor::human && robot_target == e.task && !robot_waiting) ||
                                       (e.by == Actor::robot && human_target == e.task && !human_waiting)))
                            ++contested;
                        if (human_target == e.task) human_target = -1, human_waiting = false;
                        if (robot_target == e.task) robot_target = -1, robot_waiting = false;
                        break;
                    case TraceEventKind::deadlock: robot_target = -1, robot_waiting = false; break;
                    case TraceEventKind::vanished: break;
                }
            }
            if (w.result.status == TrialStatus::ok)
                CHECK(std::all_of(completed.begin(), completed.end(), [](int n) { return n == 1; }));
            CHECK(contested == w.result.contested);

            // The bayesian robot's belief: a distribution every step, whose MAP
            // goal gives the result's error rate.
            if (kind == RobotKind::bayesian) {
                int counted = 0, errors = 0, belief_errors = 0;
                for (std::size_t k = 0; k < t.steps.size(); ++k) {
                    const TraceStep& x = t.steps[k];
                    REQUIRE(x.belief.size() == layout.tasks.size());
                    double sum = 0;
                    for (double p : x.belief) sum += p;
                    CHECK(sum == Approx(1).margin(1e-9));
                    if (k == 0 || x.human_target < 0 || x.human_waiting) continue;
                    const auto map = std::max_element(x.belief.begin(), x.belief.end()) - x.belief.begin();
                    ++counted;
                    errors += map != x.human_target ? 1 : 0;
                    const double p_target = x.belief[static_cast<std::size_t>(x.human_target)];
                    belief_errors += p_target < 0.5 ? 1 : 0;
                    if (map != x.human_target) CHECK(p_target <= 0.5);  // another task is at least as probable
                }
                REQUIRE(w.result.error_rate.has_value());
                REQUIRE(w.result.error_rate_belief.has_value());
                CHECK(counted == w.result.inference_steps);
                CHECK(static_cast<double>(errors) / counted == Approx(*w.result.error_rate).margin(1e-12));
                CHECK(static_cast<double>(belief_errors) / counted ==
                      Approx(*w.result.error_rate_belief).margin(1e-12));
            } else {
                for (const TraceStep& x : t.steps) CHECK(x.belief.empty());
            }
        }
    }
}

TEST_CASE("trace: the header holds every setting", "[trace]") {
    TrialSettings s;
    s.robot = RobotKind::oracle;
    s.seed = 42;
    s.allocator = AllocatorKind::milp;
    s.allocator_options.time_limit = 3;
    s.human.kind = HumanKind::epsilon;
    s.human.alpha = 0.7;
    s.human.beta_choice = 2;
    s.human.motion = {0.4, 0.1};
    s.inference.beta = 2.5;
    s.inference.headings = 16;
    s.trial.dt = 0.1;
    s.trial.time_limit = 50;
    Layout l;
    l.name = "one";
    l.tasks.push_back({"s1", TaskKind::single, Vec2(1, 1)});
    const std::string h = trace_header_record(l, s, "9.9");
    CHECK_THAT(h, Catch::StartsWith(
                      R"({"type":"header","format":"hrc-trace","version":1,"hrc":"9.9","layout":{"name":"one")"));
    CHECK_THAT(
        h,
        Catch::Contains(
            R"("settings":{"robot":"oracle","seed":42,"allocator":"milp","allocator_time_limit":3.0,"dt":0.1,"time_limit":50.0,)"
            R"("human":{"model":"epsilon","beta_choice":2.0,"avoid_penalty":"inf","alpha":0.7,"script":[],"a":0.4,"b":0.1},)"
            R"("inference":{"beta":2.5,"gamma":0.9,"utility":10.0,"cost":1.0,"headings":16}})"));
}

TEST_CASE("trace: the settings and the result read back as they were written, for every human", "[trace]") {
    const Layout layout = two_tasks();
    const std::string step =
        R"({"type":"step","t":0,"human":[0,0],"robot":[4,0],"human_target":"","robot_target":"",)"
        R"("human_waiting":false,"robot_waiting":false})";
    for (HumanKind kind : all_human_kinds) {
        TrialSettings s;
        s.robot = RobotKind::bayesian;
        s.seed = 18446744073709551615ULL;  // the largest seed
        s.allocator_options.time_limit = 2.5;
        s.trial.dt = 0.02;
        s.trial.time_limit = 77;
        s.trial.replan_latency = 0.125;
        s.human.kind = kind;
        s.human.beta_choice = 0.3;
        s.human.avoid_penalty = kind == HumanKind::sees_robot ? 1.5 : s.human.avoid_penalty;
        s.human.alpha = 0.25;
        if (kind == HumanKind::scripted) s.human.script = {1, 0};
        s.human.motion = {0.5, 0.2};
        s.human.reach_radius = 0.2;
        s.human.steering = {60, 0.5, 12};
        if (kind == HumanKind::trajectory) s.human.trajectory = {{0, Vec2(0, 0)}, {1, Vec2(1, 0)}, {2, Vec2(3, 0)}};
        s.inference = {2, 0.8, 5, 0.5, 24};
        TrialRecord r;
        r.layout = "stem";
        r.robot = "a Python policy";
        r.human = kind;
        r.seed = s.seed;
        r.status = TrialStatus::failed;
        r.completion_time = 77;
        r.robot_single = 1;
        r.human_single = 2;
        r.both_single = 3;
        r.robot_uncontested = 4;
        r.human_uncontested = 5;
        r.contested = 6;
        r.single_tasks = 7;
        r.replans = 8;
        r.error_rate_belief = 0.1 + 0.2;  // not exact in binary: read back to the bit
        r.allocator_ms = 1.0 / 3;
        const std::string text = trace_header_record(layout, s, "v") + "\n" + step + "\n" + trace_result_record(r) + "\n";
        INFO(text);
        const Trace t = read(text);
        CHECK(trial_settings_json(t.settings, t.trajectory_samples) == trial_settings_json(s));
        CHECK(t.settings.human.kind == kind);
        CHECK(t.settings.human.script == s.human.script);
        CHECK(t.settings.seed == s.seed);
        CHECK(t.settings.trial.replan_latency == 0.125);
        CHECK(t.trajectory_samples == s.human.trajectory.size());
        CHECK(t.settings.human.trajectory.empty());  // a trace keeps the count, not the samples
        CHECK(trial_record_json(t.result) == trial_record_json(r));
        CHECK(t.result.robot == "a Python policy");
        CHECK(!t.result.error_rate);
        CHECK(t.result.error_rate_belief == r.error_rate_belief);
        CHECK(t.result.allocator_ms == r.allocator_ms);
    }
    // A result written before error_rate_belief existed (format 1 too) reads it as absent.
    TrialSettings s;
    TrialRecord r = trial_record(layout, s, TrialResult{});
    std::string result = trace_result_record(r);
    const auto at = result.find(",\"error_rate_belief\":null");
    REQUIRE(at != std::string::npos);
    result.erase(at, std::string(",\"error_rate_belief\":null").size());
    const Trace t = read(trace_header_record(layout, s, "v") + "\n" + step + "\n" + result + "\n");
    CHECK(!t.result.error_rate_belief);
    CHECK(trial_record_json(t.result) == trial_record_json(r));
}

TEST_CASE("trace: a broken trace is an error naming its line", "[trace]") {
    const Layout layout = two_tasks();
    TrialSettings s;
    s.robot = RobotKind::bayesian;
    const std::vector<std::string> good = lines_of(write_trace(layout, s).text);
    REQUIRE(good.size() > 4);
    REQUIRE_NOTHROW(read(join(good)));
    auto error_of = [](const std::string& text) {
        try {
            read(text);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("no error");
    };
    const std::string n = std::to_string(good.size());

    auto cut = good;
    cut.pop_back();
    CHECK_THAT(error_of(join(cut)), Catch::StartsWith("t.jsonl:" + std::to_string(cut.size()) +
                                                      ": the trace ends here without its result record"));
    CHECK_THAT(error_of(join(good).substr(0, join(good).size() / 2)), Catch::Contains("the last line is cut short"));
    CHECK_THAT(error_of(join({good.begin() + 1, good.end()})),
               Catch::StartsWith("t.jsonl:1: the first record is a \"replan\" record, not the trace header"));
    auto bad = good;
    bad[2] = "[1, 2]";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: not a JSON object"));
    bad = good;
    bad[2] = R"({"type":"event","t":0,"event":"landed","task":"s1","human":[0,0],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: unknown event \"landed\""));
    bad[2] = R"({"type":"event","t":0,"event":"complete","task":"s9","by":"human","human":[0,0],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: \"task\": task \"s9\" is not in the layout"));
    bad[2] = R"({"type":"event","t":0,"event":"complete","task":"s1","human":[0,0],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: a complete event has no \"by\""));
    bad[2] = R"({"type":"event","t":0,"event":"wait","task":"s1","by":"","human":[0,0],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: \"by\" is \"\", not human, robot or both"));
    bad[2] = R"({"type":"event","t":0,"event":"wait","task":"s1","by":"dog","human":[0,0],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: \"by\" is \"dog\", not human, robot or both"));
    bad[2] = R"({"type":"replan","t":0,"counted":true,"reason":"whim","human_first":"","status":"infeasible"})";
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:3: \"reason\": re-plan reason \"whim\" is not one of none, initial, start,"));
    bad[2] = R"({"type":"replan","t":0,"counted":true,"reason":"step","human_first":"","status":"lucky"})";
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:3: \"status\": solve status \"lucky\" is not one of optimal, time_limit,"));
    bad[2] = R"({"type":"event","t":0,"event":"wait","task":"s1","by":"human","human":[0,"x"],"robot":[0,0]})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: \"human\" is not a point [x, y]"));
    bad[2] = R"({"type":"step","t":0})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: a \"step\" record has no \"human\""));
    bad[2] = R"({"type":"teleport","t":0})";
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: unknown record type \"teleport\""));
    // A number too large for a double is an InputError too, not the JSON library's exception.
    bad[2] = R"({"type":"step","t":1e999})";
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:3: not valid JSON: the number \"1e999\" is out of range"));
    bad = good;
    bad.insert(bad.end() - 1,
               R"({"type":"replan","t":0.0,"counted":true,"reason":"step","human_first":"","status":"infeasible"})");
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:" + n + ": \"t\" 0.000000 is before the previous record's"));
    bad = good;
    bad.push_back(good.back());
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:" + std::to_string(bad.size()) + ": a record after the result record"));
    bad = good;
    bad.insert(bad.begin() + 2, "");
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:3: empty line"));
    bad = good;
    bad[0].replace(bad[0].find("\"version\":1"), 11, "\"version\":7");
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:1: trace format version 7 is newer than this hrc reads (1)"));
    bad = good;
    bad[0].replace(bad[0].find("\"robot\":\"bayesian\""), 18, "\"robot\":\"android\"");
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:1: settings: \"robot\": robot \"android\" is not one of"));
    bad = good;
    const auto beta = bad[0].find("\"beta_choice\":");
    bad[0].replace(beta, bad[0].find(',', beta) - beta, "\"beta_choice\":\"x\"");
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:1: settings: human: \"beta_choice\" is not a finite number"));
    bad = good;
    bad.back().replace(bad.back().find("\"replans\":"), 10, "\"replanz\":");
    CHECK_THAT(error_of(join(bad)), Catch::StartsWith("t.jsonl:" + n + ": result: no \"replans\""));
    // The header's layout is checked as a layout file is, from the record's own object.
    bad = good;
    bad[0].replace(bad[0].find("\"type\":\"joint\""), 14, "\"type\":\"triple\"");
    CHECK_THAT(error_of(join(bad)),
               Catch::StartsWith("t.jsonl:1: the header's layout: tasks[1].type \"triple\" must be \"single\" or"));
    CHECK_THAT(error_of(""), Catch::StartsWith("t.jsonl: empty: no header record"));
    CHECK_THROWS_AS(load_trace("/nonexistent/t.jsonl"), InputError);
}

// ---------------------------------------------------------------------------
// Pictures

namespace {

struct Rect {
    double x0, y0, x1, y1;
    bool overlaps(const Rect& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
};

// The id labels (13 px text) and the task markers of a layout picture, read
// back from the SVG; text is 0.6 em a character wide, as the placement assumes.
std::pair<std::vector<Rect>, std::vector<Rect>> labels_and_markers(const std::string& svg) {
    std::vector<Rect> labels, markers;
    const std::regex text(
        R"re(<text x="([-0-9.]+)" y="([-0-9.]+)" font-size="13.00" fill="#[0-9a-f]+">([^<]*)</text>)re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), text); it != std::sregex_iterator(); ++it) {
        const double x = std::stod((*it)[1]), y = std::stod((*it)[2]);
        const double w = 0.6 * 13 * static_cast<double>((*it)[3].length());
        labels.push_back({x, y - 13 * 0.95, x + w, y - 13 * 0.95 + 13 * 1.15});
    }
    const std::regex circle(R"re(<circle cx="([-0-9.]+)" cy="([-0-9.]+)" r="([0-9.]+)" fill="#ff9800")re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), circle); it != std::sregex_iterator(); ++it) {
        const double x = std::stod((*it)[1]), y = std::stod((*it)[2]), r = std::stod((*it)[3]);
        markers.push_back({x - r, y - r, x + r, y + r});
    }
    const std::regex diamond(R"re(<polygon points="([-0-9.]+),([-0-9.]+) ([-0-9.]+),([-0-9.]+) )re");
    for (auto it = std::sregex_iterator(svg.begin(), svg.end(), diamond); it != std::sregex_iterator(); ++it) {
        const double x = std::stod((*it)[1]), top = std::stod((*it)[2]), y = std::stod((*it)[4]);
        if (top < 0) continue;  // the legend's icon, drawn around (0, 0) in its own group
        markers.push_back({x - (y - top), top, x + (y - top), y + (y - top)});
    }
    return {labels, markers};
}

}  // namespace

TEST_CASE("svg: a 30-task layout's labels overlap no marker and no other label", "[svg]") {
    const Layout layout = load_layout(test::source_path("tests/fixtures/replay/thirty-tasks.json"));
    REQUIRE(layout.tasks.size() == 30);
    const std::string svg = layout_svg(layout);
    const auto [labels, markers] = labels_and_markers(svg);
    REQUIRE(labels.size() == 30);
    REQUIRE(markers.size() == 30);
    for (std::size_t i = 0; i < labels.size(); ++i) {
        for (std::size_t j = i + 1; j < labels.size(); ++j) CHECK_FALSE(labels[i].overlaps(labels[j]));
        for (const Rect& m : markers) CHECK_FALSE(labels[i].overlaps(m));
    }
    // Ticks 0..10 on both axes, a legend, the title above the plot.
    for (int k = 0; k <= 10; ++k) {
        std::string tick = ">";  // appended, not ">" + ...: GCC 12 warns falsely there (-Wrestrict, bug 105329)
        tick += std::to_string(k);
        tick += "</text>";
        CHECK_THAT(svg, Catch::Contains(tick));
    }
    CHECK_THAT(svg, Catch::Contains(">joint task (both agents)</text>") && Catch::Contains(">human start</text>"));
    CHECK_THAT(svg, Catch::Contains("font-weight=\"bold\" fill=\"#222\">thirty-tasks</text>"));
}

TEST_CASE("svg: a trial picture numbers every pick and labels every completion", "[svg]") {
    const Layout layout = load_layout(test::source_path("data/layouts/paper/candidate-012.json"));
    TrialSettings s;
    s.robot = RobotKind::bayesian;
    s.seed = 7;
    const Trace t = read(write_trace(layout, s).text);
    const std::string svg = trial_svg(t);
    const auto picks = std::count_if(t.events.begin(), t.events.end(),
                                     [](const TraceEvent& e) { return e.kind == TraceEventKind::human_target; });
    REQUIRE(picks > 1);
    for (int k = 1; k <= picks; ++k)
        CHECK_THAT(svg, Catch::Contains("text-anchor=\"middle\">" + std::to_string(k) + "</text>"));
    int order = 0;
    for (const TraceEvent& e : t.events) {
        if (e.kind != TraceEventKind::complete) continue;
        char label[64];
        std::snprintf(label, sizeof label, "#%d %s %.2f s", ++order,
                      e.by == Actor::human   ? "H"
                      : e.by == Actor::robot ? "R"
                                             : "H+R",
                      e.t);
        CHECK_THAT(svg, Catch::Contains(std::string(">") + label + "</text>"));
    }
    CHECK(order == static_cast<int>(layout.tasks.size()));
    CHECK(std::count(svg.begin(), svg.end(), '\n') > 10);
    CHECK_THAT(svg, Catch::Contains("<polyline") && Catch::EndsWith("</svg>\n"));
}
