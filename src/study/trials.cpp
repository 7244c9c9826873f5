// A participant's trials (docs/study.md "The procedure", "The keys study"):
// each attempt started, run by hrc's own engine and robots to each decision
// (or, --control keys, as far as the participant's samples reach), every
// decision and sample batch committed before the answer, and the finished
// trial's row with its bonus.

#include "hrc/study/service.hpp"

#include "participant_slot.hpp"
#include "request_fields.hpp"

#include "hrc/experiment.hpp"
#include "hrc/io/layout_json.hpp"
#include "hrc/simulation.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <utility>

namespace hrc::study {

using nlohmann::json;

namespace {

/// The motion since the last decision, from the trial's trace (docs/trace.md):
/// every step and event record's positions, and the completions.
json take_segment(ActiveTrial& a, bool more) {
    json frames = std::exchange(a.segment.frames, json::array());
    json completed = std::exchange(a.segment.completed, json::array());
    json remaining = json::array();
    for (TaskIndex t : a.trial().remaining())
        remaining.push_back(a.layout->layout.tasks[static_cast<std::size_t>(t)].id);
    if (a.keys) more = !a.trial().finished();
    return {{"seq", a.seq},          {"step", a.step},
            {"pending", more},       {"time", more ? a.trial().time() : a.trial().result().completion_time},
            {"frames", frames},      {"completed", completed},
            {"remaining", remaining}};
}

// The trial as the experiment CSV's and the choices CSV's rows name it.
TrialSpec spec_of(const Record& r, const ActiveTrial& a) {
    TrialSpec spec;
    spec.participant = r.number;
    spec.condition = a.practice ? "practice" : to_string(r.condition);
    spec.robot = a.robot;
    spec.layout = a.layout_index;
    spec.seed = a.seed;
    spec.human = {a.human().beta_choice, a.human().motion.b, a.human().avoid_penalty};
    return spec;
}

// The page's layout object, the replay page's without its name (hrc::io).
json layout_json(const Layout& l) { return json::parse(layout_page_json(l, false)); }

/// What the page says of a trial's start (docs/study.md "Data").
struct TrialStart {
    /// Whether it recovers a trial it was running itself ("connection") or
    /// starts one it came to (after a screen, or freshly loaded: "page"); "": not said.
    std::string said;
    double speed = 1;  // the page's animation speed
};

TrialStart read_start(const json& body, const Record& r, bool pilot) {
    const std::int64_t seq = int_field(body, "seq");
    if (seq != r.trials_done)
        refuse(409,
               "trial: trial " + std::to_string(seq) + " is not the next one (" + std::to_string(r.trials_done) + ")");
    TrialStart start;
    if (body.contains("cause")) {
        start.said = string_field(body, "cause");
        if (start.said != "page" && start.said != "connection")
            refuse(400, "trial: field \"cause\" must be page or connection");
    }
    start.speed =
        optional_number_field(body, "speed", 0.1, 1000, "trial: field \"speed\" must be a number from 0.1 to 1000")
            .value_or(1);
    if (start.speed != 1 && !pilot)
        refuse(400, "trial: speed " + number(start.speed) +
                        ": only a pilot study (hrc serve --pilot) runs trials at another speed than real time");
    return start;
}

/// The participant's next trial: a practice one, or the next of their schedule; and its seed.
void place_trial(ActiveTrial& a, const Record& r, const Stimuli& stimuli) {
    a.seq = r.trials_done;
    a.practice = a.seq < practice_trials;
    if (a.practice) {
        a.layout = &stimuli.practice[static_cast<std::size_t>(a.seq)];
        a.robot = RobotKind::reactive;  // the gray robot (docs/study.md)
        a.colour = "gray";
    } else {
        const auto schedule = make_schedule(static_cast<int>(stimuli.main.size()), r.slot, r.seed);
        const ScheduledTrial& st = schedule[static_cast<std::size_t>(a.seq - practice_trials)];
        a.block = st.block;
        a.layout_index = st.layout;
        a.layout = &stimuli.main[static_cast<std::size_t>(st.layout)];
        a.robot = robot_of(st.role, r.condition);
        a.colour = r.colours[static_cast<std::size_t>(st.role)];
    }
    // docs/model.md §3.7: the trial's stream from the participant's seed and the trial.
    a.seed = trial_seed(r.seed, a.seq, a.layout->name, a.robot);
    a.sides = SplitMix64(a.seed);
}

/// The trial's engine, its robot and (--control keys) the participant's
/// samples as the human: the one place a study trial is set up. The trial
/// borrows the stimulus's layout (the service's for its lifetime) and this
/// attempt's allocator.
void set_up_trial(ActiveTrial& a) {
    TrialSettings settings;
    settings.robot = a.robot;
    settings.seed = a.seed;
    settings.human = avatar_model();
    a.segment.layout = &a.layout->layout;
    settings.trial.observer = &a.segment;
    settings.trial.record_decisions = true;
    TrialParts parts;
    if (a.keys) {
        // docs/model.md §3.10: the participant's samples are the human, from the start at t = 0.
        settings.human = HumanModel{};
        settings.human.kind = HumanKind::trajectory;
        settings.human.trajectory = {{0.0, a.layout->layout.human}};
        settings.human.trajectory_open = true;
    } else {
        parts.external_decisions = true;  // the participant picks
    }
    a.setup.emplace(a.layout->layout, std::move(settings), parts);
}

}  // namespace

// Starts the next trial (again, after a reload: a new attempt) and runs it to the first decision.
json StudyService::start_trial(Slot& s, const json& body) {
    const Record& r = s.record;
    const TrialStart start = read_start(body, r, options_.pilot);
    auto a = std::make_unique<ActiveTrial>();
    place_trial(*a, r, stimuli_);
    a->keys = options_.control == Control::keys;
    // A trial started again (a reload, a lost connection, a restarted
    // server) starts from its beginning; the earlier attempt stays, marked.
    // (Read outside the commit: only this request writes this participant's attempts.)
    a->attempt = store_.next_attempt(r.id, a->seq);
    // A first attempt starts; a later one restarts the trial, whose earlier
    // attempt never finished: after a reload (or the page opened again), or
    // after a lost connection; NULL when the client did not say.
    std::optional<std::string> cause;
    if (a->attempt == 1)
        cause = "start";
    else if (!start.said.empty())
        cause = start.said == "connection" ? "connection" : "reload";
    StudyWrites writes;
    writes.interrupt_attempts(r.id, a->seq);
    writes.start_attempt({r.id, a->seq, a->attempt, now(), cause, start.speed});
    if (a->keys) {
        // The trajectory's first sample, the start at t = 0 (the page's batches follow as batch 0, 1, ...).
        const Vec2 at = a->layout->layout.human;
        writes.add_samples(r.id, a->seq, a->attempt, -1, json::array({json::array({0.0, at.x(), at.y()})}).dump(),
                           now());
    }
    store_.commit(std::move(writes));
    // The keys study: the page shows "Ready…" for `ready` seconds, then starts
    // its timer; this attempt's clock starts then too, so that the cue is in no
    // trial time and the page's clock keeps up with the server's from its start.
    const double ready = a->keys ? keys_ready_seconds / start.speed : 0.0;  // [s] wall
    a->started_at = now() + ready;
    a->speed = start.speed;
    set_up_trial(*a);
    const bool more = a->trial().advance();
    json out{{"seq", a->seq},
             {"attempt", a->attempt},
             {"practice", a->practice},
             {"number", a->practice ? a->seq + 1 : a->seq - practice_trials + 1},
             {"of", a->practice ? practice_trials : main_trials()},
             {"colour", a->colour},
             {"layout", layout_json(a->layout->layout)},
             {"segment", take_segment(*a, more)}};
    if (a->keys) {
        out["reach_radius"] = a->human().reach_radius;
        out["ready"] = ready;
    }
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
    const std::optional<double> response_ms = optional_number_field(  // nullopt: not said
        body, "response_ms", 0, 1e8, "decide: field \"response_ms\" must be a number of milliseconds from 0 to 1e8");
    ActiveTrial* a = s.active.get();
    if (!a || a->seq != seq || seq != r->trials_done)
        refuse(409, "decide: trial " + std::to_string(seq) + " is not running (start it with POST trial)");
    if (a->keys) refuse(409, "decide: in this study the participant steers (POST samples)");
    if (step != a->step)
        refuse(409, "decide: step " + std::to_string(step) + " is not the next one (" + std::to_string(a->step) + ")");
    const TaskIndex t = find_task(a->layout->layout, task);
    if (t < 0) refuse(400, "decide: the layout has no task \"" + task.substr(0, 40) + "\"");
    const auto remaining = a->trial().remaining();
    if (std::find(remaining.begin(), remaining.end(), t) == remaining.end())
        refuse(409, "decide: task \"" + task + "\" is done");
    if (!a->trial().pending()) refuse(409, "decide: no decision is pending");
    // docs/model.md §2.4, §3.6: the side of the movement, drawn after the target, one
    // uniform per pick, as the engine draws it for a simulated human.
    const Side side = uniform01(a->sides) < 0.5 ? Side::left : Side::right;
    a->trial().decide(t, side);
    const TrialSpec spec = spec_of(*r, *a);
    const auto records = choice_records(a->layout->layout, spec, a->layout->name, a->trial().result().decisions);
    StudyWrites writes;
    writes.add_decision({id, a->seq, a->attempt, static_cast<int>(side), records.back(), now(), response_ms});
    store_.commit(std::move(writes));
    a->chosen.push_back(task);
    ++a->step;
    const bool more = a->trial().advance();
    json out = take_segment(*a, more);
    if (more) return out;
    finish_trial(s, {}, out);
    return out;
}

// --control keys: a batch of the participant's samples (docs/study.md "The keys
// study"). Checked, committed, then the trial runs on as far as they reach;
// the answer is the motion since the last batch (the robot's, to animate).
json StudyService::samples(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::int64_t seq = int_field(body, "seq"), batch = int_field(body, "batch");
    ActiveTrial* a = s.active.get();
    if (!a || a->seq != seq || seq != r->trials_done)
        refuse(409, "samples: trial " + std::to_string(seq) + " is not running (start it with POST trial)");
    if (!a->keys) refuse(409, "samples: in this study the participant chooses tasks (POST decide)");
    if (batch != a->batches)
        refuse(409,
               "samples: batch " + std::to_string(batch) + " is not the next one (" + std::to_string(a->batches) + ")");
    const json& list = field(body, "samples");
    if (!list.is_array() || list.empty() || list.size() > 500)
        refuse(400, "samples: field \"samples\" must be an array of 1 to 500 [t, x, y] samples");
    Trajectory batch_samples;
    batch_samples.reserve(list.size());
    for (std::size_t i = 0; i < list.size(); ++i) {
        const json& p = list[i];
        if (!p.is_array() || p.size() != 3 || !p[0].is_number() || !p[1].is_number() || !p[2].is_number())
            refuse(400, "samples: sample " + std::to_string(i) + " of batch " + std::to_string(batch) +
                            " must be [t, x, y], three numbers");
        batch_samples.push_back({p[0].get<double>(), Vec2(p[1].get<double>(), p[2].get<double>())});
    }
    // The server's clock is the trial's (docs/study.md "The keys study"): a
    // batch's last sample may run neither ahead of the time since the attempt
    // started (at the page's speed), with 1 s for the network and the page's
    // own start, nor behind it by more than keys_clock_lag [s of wall time],
    // which bounds what a page that stops its clock gains.
    const double elapsed = (now() - a->started_at) * a->speed;
    const double last_t = batch_samples.back().t;
    if (last_t > elapsed + 1.0)
        refuse(400, "samples: batch " + std::to_string(batch) + " reaches t = " + number(last_t) +
                        " s, ahead of the trial's clock (" + number(elapsed) + " s since it started)");
    if (last_t < elapsed - keys_clock_lag * a->speed)
        refuse(400, "samples: batch " + std::to_string(batch) + " reaches only t = " + number(last_t) + " s, " +
                        number(elapsed) + " s after the trial started: more than " + number(keys_clock_lag) +
                        " s behind the trial's clock (the trial starts again)");
    try {
        a->trial().add_human_samples(batch_samples);  // all or none; the engine's checks (docs/model.md §3.10)
    } catch (const ParameterError& e) {
        refuse(400, std::string("samples: batch ") + std::to_string(batch) + ": " + e.what());
    }
    // Stored as the page sent them (the numbers read back bit for bit), before the answer.
    StudyWrites writes;
    writes.add_samples(id, a->seq, a->attempt, static_cast<int>(batch), list.dump(), now());
    ++a->batches;
    a->trial().advance();
    json out = take_segment(*a, false);
    if (!a->trial().finished()) {
        store_.commit(std::move(writes));
        return out;
    }
    finish_trial(s, std::move(writes), out);
    return out;
}

void StudyService::finish_trial(Slot& s, StudyWrites writes, json& out) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    ActiveTrial* a = s.active.get();
    // The trial is over: its row, its bonus, committed together.
    const TrialResult& result = a->trial().result();
    const TrialSpec spec = spec_of(*r, *a);
    if (a->keys) {
        // docs/model.md §3.10: the choices of a participant who steers, known now:
        // each next task reached, from the state when the one before was done.
        const auto records = choice_records(a->layout->layout, spec, a->layout->name, result.decisions);
        for (const ChoiceRecord& record : records) {
            a->chosen.push_back(record.chosen);
            writes.add_decision({id, a->seq, a->attempt, 0, record, now(), std::nullopt});
        }
    }
    int bonus = 0;
    if (!a->practice && result.status == TrialStatus::ok)
        bonus = bonus_cents(stimuli_.achievable.at({a->layout_index, a->robot}), result.completion_time);
    std::string order;
    for (const auto& c : a->chosen) order += (order.empty() ? "" : ",") + c;
    for (const Task& task_ : a->layout->layout.tasks)
        if (std::find(a->chosen.begin(), a->chosen.end(), task_.id) == a->chosen.end()) order += "," + task_.id;
    StoredTrial row;
    row.participant = id;
    row.seq = a->seq;
    row.practice = a->practice;
    row.block = a->block + 1;
    row.robot = to_string(a->robot);
    row.colour = a->colour;
    row.layout = a->layout->name;
    row.seed = a->seed;
    row.attempt = a->attempt;
    row.bonus_cents = bonus;
    row.task_order = order;
    row.finished = now();
    row.human = spec.human;
    row.result = result;
    row.result.decisions.clear();  // kept as the decisions' rows
    writes.add_trial(row);
    store_.commit(std::move(writes));
    ++r->trials_done;
    r->bonus_cents += bonus;
    out["finished"] = {{"completion_time", result.completion_time},
                       {"status", std::string(to_string(result.status))},
                       {"bonus_cents", bonus},
                       {"bonus_total_cents", r->bonus_cents}};  // for the page's title at once
    s.active.reset();
}

}  // namespace hrc::study
