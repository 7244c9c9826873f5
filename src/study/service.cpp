// The study's logic (docs/study.md): participants, their phases, trials run
// by hrc's own engine and robots, every answer and decision committed as it happens.

#include "hrc/study/service.hpp"

#include "hrc/io/choices.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/experiment.hpp"
#include "hrc/random.hpp"
#include "hrc/simulation.hpp"
#include "hrc/io/trace.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <string_view>
#include <utility>

namespace hrc::study {

using nlohmann::json;

namespace {

double unix_now() { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); }

[[noreturn]] void refuse(int status, const std::string& message) { throw RequestError(status, message); }

const json& field(const json& body, const char* name) {
    const auto it = body.find(name);
    if (it == body.end()) refuse(400, std::string("missing field \"") + name + "\"");
    return *it;
}
std::int64_t int_field(const json& body, const char* name) {
    const json& v = field(body, name);
    if (!v.is_number_integer()) refuse(400, std::string("field \"") + name + "\" must be a whole number");
    return v.get<std::int64_t>();
}
/// An optional number field: nullopt when absent; `wrong` (a 400) unless a number in [lo, hi].
std::optional<double> optional_number_field(const json& body, const char* name, double lo, double hi,
                                            const std::string& wrong) {
    const auto it = body.find(name);
    if (it == body.end()) return std::nullopt;
    if (!it->is_number() || !(it->get<double>() >= lo && it->get<double>() <= hi)) refuse(400, wrong);
    return it->get<double>();
}
std::string string_field(const json& body, const char* name) {
    const json& v = field(body, name);
    if (!v.is_string()) refuse(400, std::string("field \"") + name + "\" must be a string");
    return v.get<std::string>();
}
int colour_index(const std::string& colour) {
    for (std::size_t i = 0; i < colour_names.size(); ++i)
        if (colour == colour_names[i]) return static_cast<int>(i);
    return -1;
}

double rounded(double x) { return std::round(x * 1e4) / 1e4; }  // display only: a tenth of a thousandth of a unit

}  // namespace

/// What the database says about a participant.
struct Record {
    std::string id;
    int number = 0;
    std::uint64_t seed = 0;
    Condition condition = Condition::oracle;
    std::array<std::string, 3> colours;  // by role
    bool consented = false;
    bool attention = false;
    bool final_attention = false;
    std::string completion_code;
    int trials_done = 0;  // rows in trials (practice included): the next trial's seq
    int preferences = 0;
    bool survey = false;
    int bonus_cents = 0;
};

namespace {

std::optional<Record> load_record(Store& store, const std::string& id) {
    std::optional<Record> r;
    store.query(
        "SELECT number, seed, condition, colour_fixed, colour_reactive, colour_predictive, consented IS NOT NULL, "
        "attention_ok IS NOT NULL, final_attention IS NOT NULL, coalesce(completion_code, ''), "
        "(SELECT count(*) FROM trials WHERE participant = p.id), "
        "(SELECT count(*) FROM preferences WHERE participant = p.id), "
        "(SELECT count(*) FROM survey WHERE participant = p.id), "
        "(SELECT coalesce(sum(bonus_cents), 0) FROM trials WHERE participant = p.id) "
        "FROM participants p WHERE id = ?",
        {id}, [&](Statement& s) {
            Record x;
            x.id = id;
            x.number = static_cast<int>(s.integer(0));
            x.seed = static_cast<std::uint64_t>(s.integer(1));
            x.condition = parse_condition(s.text(2));
            x.colours = {s.text(3), s.text(4), s.text(5)};
            x.consented = s.integer(6) != 0;
            x.attention = s.integer(7) != 0;
            x.final_attention = s.integer(8) != 0;
            x.completion_code = s.text(9);
            x.trials_done = static_cast<int>(s.integer(10));
            x.preferences = static_cast<int>(s.integer(11));
            x.survey = s.integer(12) > 0;
            x.bonus_cents = static_cast<int>(s.integer(13));
            r = x;
        });
    return r;
}

}  // namespace

// The motion between two decisions, as the engine reports it: both avatars'
// positions at every step boundary and event, and the completions.
struct SegmentRecorder final : TrialObserver {
    const Layout* layout = nullptr;
    json frames = json::array(), completed = json::array();
    void frame(double t, const Vec2& h, const Vec2& r) {
        frames.push_back({rounded(t), rounded(h.x()), rounded(h.y()), rounded(r.x()), rounded(r.y())});
    }
    void on_step(const TrialStep& s) override { frame(s.t, s.human, s.robot); }
    void on_event(const TrialEvent& e) override {
        frame(e.t, e.human, e.robot);
        if (e.kind == TrialEventKind::complete)
            completed.push_back(
                {e.t, layout->tasks[static_cast<std::size_t>(e.task)].id, std::string(to_string(e.by))});
    }
};

// A participant's running trial: hrc's engine with external decisions.
struct ActiveTrial {
    int seq = 0;
    int attempt = 0;
    int step = 0;  // decisions made
    bool practice = false;
    int block = -1;
    RobotKind robot = RobotKind::reactive;
    std::string colour;
    const NamedLayout* layout = nullptr;
    int layout_index = -1;  // into Stimuli::main (-1: practice)
    std::uint64_t seed = 0;
    SplitMix64 sides{0};
    HumanModel human = avatar_model();
    std::unique_ptr<Allocator> allocator;
    std::unique_ptr<ReplanPolicy> policy;
    SegmentRecorder segment;  // what the browser animates between two decisions
    std::vector<std::string> chosen;
    std::optional<Trial> trial;
};

// A participant the server has met since it started: the database's record,
// read once and then kept in step with every commit (this server is the
// database's only writer), and the running trial. Requests of one participant
// take `mutex`, one at a time.
struct StudyService::Slot {
    std::mutex mutex;
    Record record;
    std::unique_ptr<ActiveTrial> active;
};

StudyService::StudyService(Store& store, const Stimuli& stimuli, std::optional<Condition> condition, bool pilot,
                           CreationLimit creation)
    : store_(store), stimuli_(stimuli), condition_(condition), pilot_(pilot),
      creation_(creation.per_second, creation.burst) {
    if (!(creation.per_second > 0) || !(creation.burst >= 1))
        throw ParameterError("new participants: a rate > 0 per second and a burst >= 1");
    upgrade_study_schema(store);
    // The stimuli are part of the data: a database started with one set
    // refuses another (the schedules and the trial seeds depend on it).
    std::string names;
    for (const auto& l : stimuli.main) names += (names.empty() ? "" : ",") + l.name;
    std::optional<std::string> have;
    store.query("SELECT value FROM meta WHERE key = 'stimuli'", {}, [&](Statement& s) { have = s.text(0); });
    if (!have)
        store.run("INSERT INTO meta (key, value) VALUES ('stimuli', ?)", {names});
    else if (*have != names)
        throw InputError(store.path().string() + ": was started with the stimuli " + *have + "; --stimuli has " +
                         names + " (use the same folder, or a new --db)");
}

StudyService::~StudyService() = default;

StudyService::Slot* StudyService::slot(const std::string& id) {
    std::lock_guard lock(slots_mutex_);
    if (const auto it = slots_.find(id); it != slots_.end()) return it->second.get();
    // An unknown id gets no slot: made-up ids cannot grow the server's memory.
    auto record = load_record(store_, id);
    if (!record) return nullptr;
    auto made = std::make_unique<Slot>();
    made->record = std::move(*record);
    return slots_.emplace(id, std::move(made)).first->second.get();
}

json StudyService::create_participant() {
    {
        // Bots and reloading scripts cannot use up the conditions' slots at once.
        const double now = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        const std::lock_guard lock(creation_mutex_);
        if (!creation_.take(now))
            throw RequestError(429, "too many new participants at once: try again in a moment", creation_.wait(now));
    }
    Store::Transaction tx(store_);
    const int number =
        static_cast<int>(tx.integer("SELECT coalesce(max(number) + 1, 0) FROM participants").value_or(0));
    const Condition condition = condition_ ? *condition_ : condition_for(number);
    const auto colours = colours_for(number);
    const std::string id = random_hex(16);
    tx.run(
        "INSERT INTO participants (id, number, seed, condition, colour_fixed, colour_reactive, colour_predictive, "
        "created) VALUES (?, ?, ?, ?, ?, ?, ?, ?)",
        {id, std::int64_t{number}, static_cast<std::int64_t>(random_seed()), std::string(to_string(condition)),
         std::string(colour_names[static_cast<std::size_t>(colours[0])]),
         std::string(colour_names[static_cast<std::size_t>(colours[1])]),
         std::string(colour_names[static_cast<std::size_t>(colours[2])]), unix_now()});
    tx.commit();
    return {{"participant", id}};
}

namespace {

const char* phase_of(const Record& r, int main_trials) {
    if (!r.consented) return "consent";
    if (!r.attention) return "attention";
    if (r.trials_done < practice_trials) return "practice";
    const int main_done = r.trials_done - practice_trials;
    if (main_done > 0 && main_done % trials_per_block == 0 && r.preferences < main_done / trials_per_block)
        return "preference";
    if (main_done < main_trials) return "trial";
    if (!r.survey) return "survey";
    if (!r.final_attention) return "final";
    return "done";
}

}  // namespace

json StudyService::state(const std::string& id) {
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);
    return state_of(s->record);
}

json StudyService::state_of(const Record& record) const {
    const Record* r = &record;
    const std::string& id = r->id;
    const int main_trials = this->main_trials();
    const std::string phase = phase_of(*r, main_trials);
    json out{{"participant", id},
             {"phase", phase},
             {"colours", json::array({colour_names[0], colour_names[1], colour_names[2]})},
             {"trials", main_trials},
             {"blocks", main_trials / trials_per_block},
             {"practice_trials", practice_trials},
             {"pilot", pilot_}};
    if (phase == "practice" || phase == "trial") out["seq"] = r->trials_done;
    if (phase == "trial" || phase == "preference" || phase == "survey") {
        out["trials_done"] = std::max(0, r->trials_done - practice_trials);
        out["bonus_cents"] = r->bonus_cents;  // earned so far: the page shows it
    }
    if (phase == "preference") out["block"] = r->preferences + 1;
    if (phase == "done") {
        out["completion_code"] = r->completion_code;
        out["bonus_cents"] = r->bonus_cents;
    }
    return out;
}

namespace {

/// The motion since the last decision, from the trial's trace (docs/trace.md):
/// every step and event record's positions, and the completions.
json take_segment(ActiveTrial& a, bool more) {
    json frames = std::exchange(a.segment.frames, json::array());
    json completed = std::exchange(a.segment.completed, json::array());
    json remaining = json::array();
    for (TaskIndex t : a.trial->remaining())
        remaining.push_back(a.layout->layout.tasks[static_cast<std::size_t>(t)].id);
    return {{"seq", a.seq},          {"step", a.step},
            {"pending", more},       {"time", more ? a.trial->time() : a.trial->result().completion_time},
            {"frames", frames},      {"completed", completed},
            {"remaining", remaining}};
}

// The page's layout object, the replay page's without its name (hrc::io).
json layout_json(const Layout& l) { return json::parse(layout_page_json(l, false)); }

}  // namespace

int StudyService::main_trials() const { return static_cast<int>(stimuli_.main.size()) * roles; }

json StudyService::act(const std::string& id, const std::string& action, const json& body) {
    // Each action: the phases it is allowed in and its handler.
    struct Action {
        std::string_view name;
        std::array<std::string_view, 2> phases;
        json (StudyService::*handler)(Slot&, const json&);
    };
    static constexpr std::array<Action, 7> actions = {{
        {"consent", {"consent"}, &StudyService::consent},
        {"attention", {"attention"}, &StudyService::attention},
        {"trial", {"practice", "trial"}, &StudyService::start_trial},
        {"decide", {"practice", "trial"}, &StudyService::decide},
        {"preference", {"preference"}, &StudyService::preference},
        {"survey", {"survey"}, &StudyService::survey},
        {"final", {"final"}, &StudyService::final_answer},
    }};
    if (!body.is_object()) refuse(400, "the request body must be a JSON object");
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);  // one request of a participant at a time
    const auto it = std::find_if(actions.begin(), actions.end(), [&](const Action& a) { return a.name == action; });
    if (it == actions.end()) refuse(404, "no action " + action.substr(0, 40));
    const std::string phase = phase_of(s->record, main_trials());
    if (std::find(it->phases.begin(), it->phases.end(), phase) == it->phases.end())
        refuse(409, action + ": not now (the participant is at \"" + phase + "\")");
    return (this->*it->handler)(*s, body);
}

// The participant agrees to take part.
json StudyService::consent(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    if (field(body, "consent") != true) refuse(400, "consent: field \"consent\" must be true");
    store_.commit_unit({{"UPDATE participants SET consented = ? WHERE id = ?", {unix_now(), id}}});
    r->consented = true;
    return state_of(*r);
}

// The attention check's two answers (the colours named in the instructions).
json StudyService::attention(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string single = string_field(body, "single"), joint = string_field(body, "joint");
    if (single.size() > 20 || joint.size() > 20) refuse(400, "attention: an answer is a colour name");
    const bool ok = single == "orange" && joint == "cyan";
    store_.commit_unit(
        {{"UPDATE participants SET attention_single = ?, attention_joint = ?, attention_ok = ? WHERE id = ?",
          {single, joint, std::int64_t{ok}, id}}});
    r->attention = true;
    return state_of(*r);
}

// Starts the next trial (again, after a reload: a new attempt) and runs it to the first decision.
json StudyService::start_trial(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::int64_t seq = int_field(body, "seq");
    if (seq != r->trials_done)
        refuse(409,
               "trial: trial " + std::to_string(seq) + " is not the next one (" + std::to_string(r->trials_done) + ")");
    // What the page says of this start (docs/study.md "Data"): whether it
    // recovers a trial it was running itself ("connection") or starts one it
    // came to (after a screen, or freshly loaded: "page"); and its speed.
    std::string said;
    if (body.contains("cause")) {
        said = string_field(body, "cause");
        if (said != "page" && said != "connection") refuse(400, "trial: field \"cause\" must be page or connection");
    }
    const double speed =
        optional_number_field(body, "speed", 0.1, 1000, "trial: field \"speed\" must be a number from 0.1 to 1000")
            .value_or(1);
    if (speed != 1 && !pilot_)
        refuse(400, "trial: speed " + number(speed) +
                        ": only a pilot study (hrc serve --pilot) runs trials at another speed than real time");
    auto a = std::make_unique<ActiveTrial>();
    a->seq = r->trials_done;
    a->practice = a->seq < practice_trials;
    if (a->practice) {
        a->layout = &stimuli_.practice[static_cast<std::size_t>(a->seq)];
        a->robot = RobotKind::reactive;  // the gray robot (docs/study.md)
        a->colour = "gray";
    } else {
        const auto schedule = make_schedule(static_cast<int>(stimuli_.main.size()), r->number, r->seed);
        const ScheduledTrial& st = schedule[static_cast<std::size_t>(a->seq - practice_trials)];
        a->block = st.block;
        a->layout_index = st.layout;
        a->layout = &stimuli_.main[static_cast<std::size_t>(st.layout)];
        a->robot = robot_of(st.role, r->condition);
        a->colour = r->colours[static_cast<std::size_t>(st.role)];
    }
    // docs/model.md §3.7: the trial's stream from the participant's seed and the trial.
    a->seed = trial_seed(r->seed, a->seq, a->layout->name, a->robot);
    a->sides = SplitMix64(a->seed);
    a->allocator = make_search_allocator();
    a->policy = make_robot(a->robot, a->layout->layout);
    TrialOptions options;
    a->segment.layout = &a->layout->layout;
    options.observer = &a->segment;
    options.record_decisions = true;
    // A trial started again (a reload, a lost connection, a restarted
    // server) starts from its beginning; the earlier attempt stays, marked.
    // (Read outside the commit: only this request writes this participant's attempts.)
    a->attempt = static_cast<int>(
        store_
            .integer("SELECT coalesce(max(attempt) + 1, 1) FROM attempts WHERE participant = ? AND seq = ?",
                     {id, std::int64_t{a->seq}})
            .value_or(1));
    // A first attempt starts; a later one restarts the trial, whose earlier
    // attempt never finished: after a reload (or the page opened again), or
    // after a lost connection; NULL when the client did not say.
    Value cause;
    if (a->attempt == 1)
        cause = std::string("start");
    else if (!said.empty())
        cause = std::string(said == "connection" ? "connection" : "reload");
    store_.commit_unit(
        {{"UPDATE attempts SET status = 'interrupted' WHERE participant = ? AND seq = ? AND status = 'running'",
          {id, std::int64_t{a->seq}}},
         {"INSERT INTO attempts (participant, seq, attempt, status, started, cause, speed) "
          "VALUES (?, ?, ?, 'running', ?, ?, ?)",
          {id, std::int64_t{a->seq}, std::int64_t{a->attempt}, unix_now(), cause, speed}}});
    // The trial borrows the stimulus's layout (the service's for its lifetime) and this attempt's allocator.
    a->trial.emplace(a->layout->layout, *a->policy, a->human, a->seed, a->allocator.get(), options, true);
    const bool more = a->trial->advance();
    json out{{"seq", a->seq},
             {"attempt", a->attempt},
             {"practice", a->practice},
             {"number", a->practice ? a->seq + 1 : a->seq - practice_trials + 1},
             {"of", a->practice ? practice_trials : main_trials()},
             {"colour", a->colour},
             {"layout", layout_json(a->layout->layout)},
             {"segment", take_segment(*a, more)}};
    s.active = std::move(a);
    return out;
}

// The participant's next task: the trial runs to the next decision, or to its end (then its row and bonus).
json StudyService::decide(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::int64_t seq = int_field(body, "seq"), step = int_field(body, "step");
    const std::string task = string_field(body, "task");
    // The page's measure of the decision: from the choice offered to the click [ms] (docs/study.md "Data").
    Value response_ms;  // NULL: not said
    if (const auto ms = optional_number_field(body, "response_ms", 0, 1e8,
                                              "decide: field \"response_ms\" must be a number of milliseconds from 0 to 1e8"))
        response_ms = *ms;
    ActiveTrial* a = s.active.get();
    if (!a || a->seq != seq || seq != r->trials_done)
        refuse(409, "decide: trial " + std::to_string(seq) + " is not running (start it with POST trial)");
    if (step != a->step)
        refuse(409, "decide: step " + std::to_string(step) + " is not the next one (" + std::to_string(a->step) + ")");
    const TaskIndex t = find_task(a->layout->layout, task);
    if (t < 0) refuse(400, "decide: the layout has no task \"" + task.substr(0, 40) + "\"");
    const auto remaining = a->trial->remaining();
    if (std::find(remaining.begin(), remaining.end(), t) == remaining.end())
        refuse(409, "decide: task \"" + task + "\" is done");
    if (!a->trial->pending()) refuse(409, "decide: no decision is pending");
    // docs/model.md §2.4, §3.6: the side of the movement, drawn after the target, one
    // uniform per pick, as the engine draws it for a simulated human.
    const Side side = uniform01(a->sides) < 0.5 ? Side::left : Side::right;
    a->trial->decide(t, side);
    TrialSpec spec;
    spec.participant = r->number;
    spec.condition = a->practice ? "practice" : to_string(r->condition);
    spec.robot = a->robot;
    spec.layout = a->layout_index;
    spec.seed = a->seed;
    spec.human = {a->human.beta_choice, a->human.motion.b, a->human.avoid_penalty};
    const auto records = choice_records(a->layout->layout, spec, a->layout->name, a->trial->result().decisions);
    std::ostringstream row;
    write_choice_row(row, records.back());
    std::string row_text = row.str();
    if (!row_text.empty() && row_text.back() == '\n') row_text.pop_back();
    store_.commit_unit(
        {{"INSERT INTO decisions (participant, seq, attempt, step, task, side, t, choice_row, at, response_ms) "
          "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
          {id, std::int64_t{a->seq}, std::int64_t{a->attempt}, std::int64_t{a->step}, task,
           std::int64_t{static_cast<int>(side)}, a->trial->time(), row_text, unix_now(), response_ms}}});
    a->chosen.push_back(task);
    ++a->step;
    const bool more = a->trial->advance();
    json out = take_segment(*a, more);
    if (more) return out;
    // The trial is over: its row, its bonus, committed together.
    const TrialResult& result = a->trial->result();
    int bonus = 0;
    if (!a->practice && result.status == TrialStatus::ok)
        bonus = bonus_cents(stimuli_.achievable.at({a->layout_index, a->robot}), result.completion_time);
    std::string order;
    for (const auto& c : a->chosen) order += (order.empty() ? "" : ",") + c;
    for (const Task& task_ : a->layout->layout.tasks)
        if (std::find(a->chosen.begin(), a->chosen.end(), task_.id) == a->chosen.end()) order += "," + task_.id;
    const std::string csv = csv_row({spec, a->layout->name, result, std::string(to_string(a->robot))}, false);
    store_.commit_unit({{"INSERT INTO trials (participant, seq, practice, block, robot, colour, layout, seed, attempt, "
                         "completion_time, bonus_cents, task_order, csv_row, finished) "
                         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
                         {id, std::int64_t{a->seq}, std::int64_t{a->practice},
                          a->practice ? Value{} : Value{std::int64_t{a->block + 1}}, std::string(to_string(a->robot)),
                          a->colour, a->layout->name, static_cast<std::int64_t>(a->seed), std::int64_t{a->attempt},
                          result.completion_time, std::int64_t{bonus}, order, csv, unix_now()}},
                        {"UPDATE attempts SET status = 'finished' WHERE participant = ? AND seq = ? AND attempt = ?",
                         {id, std::int64_t{a->seq}, std::int64_t{a->attempt}}}});
    ++r->trials_done;
    r->bonus_cents += bonus;
    out["finished"] = {{"completion_time", result.completion_time},
                       {"status", std::string(to_string(result.status))},
                       {"bonus_cents", bonus}};
    s.active.reset();
    return out;
}

// After a block: the robot the participant would rather work with.
json StudyService::preference(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::int64_t block = int_field(body, "block");
    if (block != r->preferences + 1)
        refuse(409, "preference: block " + std::to_string(block) + " is not the one asked (" +
                        std::to_string(r->preferences + 1) + ")");
    const int c = colour_index(string_field(body, "colour"));
    if (c < 0) refuse(400, "preference: \"colour\" must be one of red, blue, yellow");
    int role = 0;
    while (r->colours[static_cast<std::size_t>(role)] != colour_names[static_cast<std::size_t>(c)]) ++role;
    store_.commit_unit({{"INSERT INTO preferences (participant, block, trials, role, at) VALUES (?, ?, ?, ?, ?)",
                         {id, block, std::int64_t{r->trials_done - practice_trials},
                          std::string(role_names[static_cast<std::size_t>(role)]), unix_now()}}});
    ++r->preferences;
    return state_of(*r);
}

// The Likert items for each robot and the forced choices (most and least preferred).
json StudyService::survey(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const json& likert = field(body, "likert");
    if (!likert.is_object()) refuse(400, "survey: \"likert\" must be an object of colour: [11 answers]");
    Store::Unit unit;  // validated first, then committed at once
    for (int role = 0; role < roles; ++role) {
        const std::string& colour = r->colours[static_cast<std::size_t>(role)];
        const auto it = likert.find(colour);
        if (it == likert.end() || !it->is_array() || it->size() != likert_items.size())
            refuse(400, "survey: \"likert\"." + colour + " must be an array of " + std::to_string(likert_items.size()) +
                            " answers");
        for (std::size_t i = 0; i < likert_items.size(); ++i) {
            const json& v = (*it)[i];
            if (!v.is_number_integer() || v.get<std::int64_t>() < 1 || v.get<std::int64_t>() > 7)
                refuse(400, "survey: \"likert\"." + colour + "[" + std::to_string(i) + "] must be 1 to 7");
            unit.push_back(
                {"INSERT INTO survey (participant, role, scale, item, reversed, response) "
                 "VALUES (?, ?, ?, ?, ?, ?)",
                 {id, std::string(role_names[static_cast<std::size_t>(role)]), std::string(likert_items[i].scale),
                  std::to_string(likert_items[i].item), std::int64_t{likert_items[i].reversed},
                  v.get<std::int64_t>()}});
        }
    }
    const int most = colour_index(string_field(body, "most")), least = colour_index(string_field(body, "least"));
    if (most < 0 || least < 0) refuse(400, "survey: \"most\" and \"least\" must be red, blue or yellow");
    if (most == least) refuse(400, "survey: the most and the least preferred robot must differ");
    for (int role = 0; role < roles; ++role)
        for (const auto& [item, c] : {std::pair<const char*, int>{"most", most}, {"least", least}})
            unit.push_back(
                {"INSERT INTO survey (participant, role, scale, item, reversed, response) VALUES (?, ?, ?, ?, 0, "
                 "?)",
                 {id, std::string(role_names[static_cast<std::size_t>(role)]), std::string("forced_choice"),
                  std::string(item),
                  std::int64_t{r->colours[static_cast<std::size_t>(role)] ==
                               colour_names[static_cast<std::size_t>(c)]}}});
    store_.commit_unit(std::move(unit));
    r->survey = true;
    return state_of(*r);
}

// The final attention question; gives the completion code.
json StudyService::final_answer(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string answer = string_field(body, "answer");
    if (answer != "yes" && answer != "no") refuse(400, "final: \"answer\" must be yes or no");
    std::string code = random_hex(5);
    std::transform(code.begin(), code.end(), code.begin(), [](char c) { return static_cast<char>(std::toupper(c)); });
    store_.commit_unit({{"UPDATE participants SET final_attention = ?, completion_code = ?, finished = ? WHERE id = ?",
                         {answer, "HRC-" + code, unix_now(), id}}});
    r->final_attention = true;
    r->completion_code = "HRC-" + code;
    return state_of(*r);
}

}  // namespace hrc::study
