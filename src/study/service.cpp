// The study's logic (docs/study.md): participants, their phases, trials run
// by hrc's own engine and robots, every answer and decision committed as it happens.

#include "hrc/study/service.hpp"

#include "hrc/study/keyed_hash.hpp"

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

using Record = ParticipantRecord;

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

// A participant's running trial: hrc's engine with external decisions, or
// (--control keys) with the participant's samples as the human.
struct ActiveTrial {
    bool keys = false;
    double started_at = 0;  // [unix s] the server's clock at the start
    double speed = 1;       // the page's animation speed
    int batches = 0;        // sample batches taken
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
    HumanModel human = avatar_model();  // (keys: the open trajectory)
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
    /// [unix s] the participant's last request (before the first since the
    /// server started: the start), read without the mutex by enrol().
    std::atomic<double> last_request{0};
};

std::string_view to_string(Control control) { return control == Control::keys ? "keys" : "choices"; }

Control parse_control(std::string_view text) {
    if (text == "choices") return Control::choices;
    if (text == "keys") return Control::keys;
    throw ParameterError("control \"" + std::string(text) + "\" is not one of choices, keys");
}

double StudyService::system_now() {
    return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

StudyService::StudyService(StudyStore& store, const Stimuli& stimuli, StudyOptions options)
    : store_(store),
      stimuli_(stimuli),
      options_(std::move(options)),
      creation_(options_.creation.per_second, options_.creation.burst) {
    if (!(options_.creation.per_second > 0) || !(options_.creation.burst >= 1))
        throw ParameterError("new participants: a rate > 0 per second and a burst >= 1");
    if (options_.participants < 0) throw ParameterError("participants: at least 0 (0: no quota)");
    if (options_.control == Control::keys) {
        // The paper's future design: fixed, reactive and bayesian; the oracle
        // needs to know the goal, which a person steering does not announce.
        if (options_.condition == Condition::oracle)
            throw ParameterError(
                "condition oracle: the keys study has the fixed, reactive and bayesian robots "
                "(the oracle cannot know a steering person's goal)");
        options_.condition = Condition::bayesian;
    }
    if (options_.participants % 2 != 0 && !options_.condition)
        throw ParameterError("participants " + std::to_string(options_.participants) +
                             ": the two conditions get half each, so an even number (or --condition)");
    if (!(options_.abandon_after > 0)) throw ParameterError("abandon after: a time > 0");
    validate(options_.platform, options_.exits);
    if (options_.platform != Platform::none && options_.platform_key.empty())
        throw ParameterError("platform " + std::string(to_string(options_.platform)) + ": no key for its ids' hash");
    started_ = now();
    // The stimuli are part of the data: a database started with one set
    // refuses another (the schedules and the trial seeds depend on it).
    std::string names;
    for (const auto& l : stimuli.main) names += (names.empty() ? "" : ",") + l.name;
    const std::optional<std::string> have = store.setting("stimuli");
    if (!have)
        store.set_setting("stimuli", names);
    else if (*have != names)
        throw InputError(store.path().string() + ": was started with the stimuli " + *have + "; --stimuli has " +
                         names + " (use the same folder, or a new --db)");
    // So is the control: a database holds one study (one from before the keys study is a choices study).
    const std::string control(to_string(options_.control));
    std::optional<std::string> had = store.setting("control");
    if (!had && have) had = "choices";
    if (had && *had != control)
        throw InputError(store.path().string() + ": holds a study with --control " + *had + ", not " + control +
                         " (use a new --db)");
    if (!had) store.set_setting("control", control);
    // The consent's duration: as given, else from the design at the pace of
    // the decisions recorded so far (a pilot's), else at an assumed pace.
    const std::vector<double> response = store.response_times();
    constexpr std::size_t measured_from = 200;  // about one participant's decisions
    // [s] a choice: none with the keys (no pause to choose); else assumed, twice the 1.5 s of a quick, practised click.
    double choice = options_.control == Control::keys ? 0.0 : 3.0;
    if (options_.control == Control::keys) {
        consent_basis_ = "estimated from the design's motion (with the keys there is no pause to choose)";
    } else if (response.size() >= measured_from) {
        choice = response[response.size() / 2] / 1000;
        consent_basis_ = "estimated from the design at " + number(std::round(choice * 10) / 10) +
                         " s a choice, the median of the " + std::to_string(response.size()) + " decisions recorded";
    } else {
        consent_basis_ = "estimated from the design at an assumed " + number(choice) +
                         " s a choice (a pilot's decisions replace it once " + std::to_string(measured_from) +
                         " are recorded)";
    }
    if (options_.consent_minutes > 0) {
        consent_minutes_ = options_.consent_minutes;
        consent_basis_ = "as given (--minutes)";
    } else {
        // Rounded up to 5 minutes: "about 30 minutes" rather than a false precision.
        consent_minutes_ = 5 * static_cast<int>(std::ceil(estimate_session(stimuli, choice).total() / 300));
    }
}

StudyService::~StudyService() = default;

StudyService::Slot* StudyService::slot(const std::string& id) {
    std::lock_guard lock(slots_mutex_);
    if (const auto it = slots_.find(id); it != slots_.end()) return it->second.get();
    // An unknown id gets no slot: made-up ids cannot grow the server's memory.
    auto record = store_.participant(id);
    if (!record) return nullptr;
    auto made = std::make_unique<Slot>();
    made->record = std::move(*record);
    made->last_request = started_;
    return slots_.emplace(id, std::move(made)).first->second.get();
}

json StudyService::create_participant(const json& body) {
    if (!body.is_object()) refuse(400, "the request body must be a JSON object");
    PlatformIds ids;
    try {
        ids = read_platform_ids(options_.platform, body.contains("platform") ? body.at("platform") : json::object());
    } catch (const InputError& e) {
        refuse(400, e.what());
    }
    // An MTurk HIT's preview: no participant until the worker accepts it.
    if (ids.preview) return {{"preview", true}};
    std::string hashed;
    if (options_.platform != Platform::none) {
        hashed = hmac_sha256_hex(options_.platform_key, ids.participant);
        if (const auto seen = store_.visitor_of_platform(hashed)) {  // their visitor id and session
            // The same session again (the link opened again, another browser): where they were.
            if (seen->second == ids.session) return {{"participant", seen->first}};
            refuse(409, options_.platform == Platform::prolific
                            ? "You have already taken part in this study (or started it) with this Prolific account, "
                              "and each person takes part once: please return the study on Prolific. Thank you!"
                            : "You have already taken part in this study (or started it) as this MTurk worker, and "
                              "each person takes part once: please return the HIT. Thank you!");
        }
    }
    {
        // Bots and reloading scripts cannot use up the server at once.
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
        const std::lock_guard lock(creation_mutex_);
        if (!creation_.take(t))
            throw RequestError(429, "too many new participants at once: try again in a moment", creation_.wait(t));
    }
    const std::string id = random_hex(16);
    StudyWrites writes;
    writes.add_visitor({id, now(), options_.platform, hashed, ids});
    store_.commit(std::move(writes));
    return {{"participant", id}};
}

namespace {

const char* phase_of(const Record& r, int main_trials) {
    if (!r.consented) return r.declined ? "declined" : "consent";
    if (r.ended) return r.end_reason == "attention" ? "screened_out" : "timed_out";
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

bool holds_place(const Record& r) { return r.enrolled && r.consented && !r.final_attention && !r.ended; }

}  // namespace

void StudyService::note_request(Slot& s) {
    time_out_if_idle(s);  // their silence until now, if it was too long
    s.last_request = now();
}

void StudyService::time_out_if_idle(Slot& s) {
    Record& r = s.record;
    if (!holds_place(r) || now() - s.last_request <= options_.abandon_after) return;
    // Their running attempt, if any, is over too (the monitor counts running trials).
    StudyWrites writes;
    writes.end_session(r.id, now(), "timed_out");
    writes.interrupt_attempts(r.id);
    store_.commit(std::move(writes));
    r.ended = true;
    r.end_reason = "timed_out";
    s.active.reset();
}

json StudyService::state(const std::string& id) {
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);
    note_request(*s);
    return state_of(s->record);
}

std::vector<int> StudyService::places_in_use(const std::string& except, bool time_out) {
    // Only what a place needs of each participant (not load_records' counts of their trials and answers).
    std::vector<int> used;
    for (const PlaceHolder& p : store_.places()) {
        Record r;
        r.id = p.id;
        r.enrolled = true;
        r.slot = p.slot;
        r.consented = p.consented;
        r.final_attention = p.finished;
        r.ended = p.ended;
        if (r.id == except || !r.consented) continue;
        if (holds_place(r)) {
            double last = started_;  // not seen since the server started
            Slot* other = nullptr;
            {
                std::lock_guard lock(slots_mutex_);
                if (const auto it = slots_.find(r.id); it != slots_.end()) other = it->second.get();
            }
            if (other) last = other->last_request;
            if (now() - last > options_.abandon_after) {
                if (!time_out) continue;  // free for the asking
                if (!other) other = slot(r.id);
                // Locked only when it may be idle (so no request of theirs waits); never an enrolling one's: no cycle.
                const std::lock_guard other_lock(other->mutex);
                time_out_if_idle(*other);
                if (other->record.ended) continue;
            }
        } else if (!r.final_attention) {
            continue;  // ended without finishing: the place is free
        }
        used.push_back(r.slot);
    }
    std::sort(used.begin(), used.end());
    return used;
}

namespace {

/// The lowest place not in `used` (sorted).
int lowest_free(const std::vector<int>& used) {
    int place = 0;
    for (int u : used)
        if (u == place)
            ++place;
        else if (u > place)
            break;
    return place;
}

}  // namespace

std::string StudyService::enrolment_status() {
    if (store_.setting("enrolment") == std::string("closed")) return "closed";
    if (options_.participants > 0) {
        if (store_.finished_count() >= options_.participants) return "closed";
        // Full while every place is finished or held by someone still playing.
        if (lowest_free(places_in_use("", false)) >= options_.participants) return "full";
    }
    return "open";
}

void StudyService::set_enrolment(bool open) {
    store_.set_setting("enrolment", open ? "open" : "closed");
}

void StudyService::enrol(Slot& s) {
    const std::lock_guard lock(enrolment_mutex_);
    if (enrolment_status() == "closed") refuse(409, "consent: the study is not taking new participants");
    // The lowest place neither finished nor held by those still playing: a
    // holder idle for longer than --abandon-after is timed out here, and their place is free.
    const int place = lowest_free(places_in_use(s.record.id, true));
    if (options_.participants > 0 && place >= options_.participants)
        refuse(409, "consent: every place in the study is taken at the moment");
    Record& r = s.record;
    // A page load of an earlier hrc has a participants row and number already
    // (places were given at page load then): it keeps its number and seed and
    // gets its place, condition and colours now, like everyone else.
    const int number = r.enrolled ? r.number : store_.next_number();
    const Condition condition = options_.condition ? *options_.condition : condition_for(place);
    const auto colours = colours_for(place);
    const std::uint64_t seed = r.enrolled ? r.seed : random_seed();
    std::array<std::string, 3> names;
    for (int role = 0; role < roles; ++role)
        names[static_cast<std::size_t>(role)] =
            colour_names[static_cast<std::size_t>(colours[static_cast<std::size_t>(role)])];
    StudyWrites writes;
    writes.enrol({r.id, r.enrolled, number, seed, condition, names, now(), place});
    store_.commit(std::move(writes));
    r.enrolled = true;
    r.consented = true;
    r.number = number;
    r.slot = place;
    r.seed = seed;
    r.condition = condition;
    r.colours = names;
}

json StudyService::state_of(const Record& record) {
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
             {"pilot", options_.pilot},
             {"control", std::string(to_string(options_.control))},
             {"platform", std::string(to_string(options_.platform))}};
    if (phase == "consent") {
        out["enrolment"] = enrolment_status();
        out["minutes"] = consent_minutes_;
    }
    if (phase == "practice" || phase == "trial") out["seq"] = r->trials_done;
    if (phase == "trial" || phase == "preference" || phase == "survey") {
        out["trials_done"] = std::max(0, r->trials_done - practice_trials);
        out["bonus_cents"] = r->bonus_cents;  // earned so far: the page shows it
    }
    if (phase == "preference") out["block"] = r->preferences + 1;
    // The ways out: a code to show, or where the page sends the participant.
    std::string code;
    if (phase == "done") {
        code = r->completion_code;
        out["bonus_cents"] = r->bonus_cents;
    } else if (phase == "declined" || phase == "screened_out") {
        code = options_.exits.screen_out_code;
    } else if (phase == "timed_out") {
        code = options_.exits.time_out_code;
    }
    if (!code.empty()) {
        out["completion_code"] = code;
        out["redirect"] = exit_redirect(options_.platform, options_.exits, code, r->platform);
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
    if (a.keys) more = !a.trial->finished();
    return {{"seq", a.seq},          {"step", a.step},
            {"pending", more},       {"time", more ? a.trial->time() : a.trial->result().completion_time},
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
    spec.human = {a.human.beta_choice, a.human.motion.b, a.human.avoid_penalty};
    return spec;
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
    static constexpr std::array<Action, 8> actions = {{
        {"consent", {"consent"}, &StudyService::consent},
        {"attention", {"attention"}, &StudyService::attention},
        {"trial", {"practice", "trial"}, &StudyService::start_trial},
        {"decide", {"practice", "trial"}, &StudyService::decide},
        {"samples", {"practice", "trial"}, &StudyService::samples},
        {"preference", {"preference"}, &StudyService::preference},
        {"survey", {"survey"}, &StudyService::survey},
        {"final", {"final"}, &StudyService::final_answer},
    }};
    if (!body.is_object()) refuse(400, "the request body must be a JSON object");
    Slot* s = slot(id);
    if (!s) refuse(404, "no participant " + id);
    std::lock_guard lock(s->mutex);  // one request of a participant at a time
    note_request(*s);
    const auto it = std::find_if(actions.begin(), actions.end(), [&](const Action& a) { return a.name == action; });
    if (it == actions.end()) refuse(404, "no action " + action.substr(0, 40));
    const std::string phase = phase_of(s->record, main_trials());
    if (std::find(it->phases.begin(), it->phases.end(), phase) == it->phases.end())
        refuse(409, action + ": not now (the participant is at \"" + phase + "\")");
    return (this->*it->handler)(*s, body);
}

// The participant agrees to take part, and gets a place in the design; or declines.
json StudyService::consent(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const json& agreed = field(body, "consent");
    if (!agreed.is_boolean()) refuse(400, "consent: field \"consent\" must be true or false");
    if (agreed == false) {
        // Kept, so that the platform's screen-out code is given once and a repeat is recognised.
        StudyWrites writes;
        writes.decline(id, options_.platform, now());
        store_.commit(std::move(writes));
        r->declined = true;
        return state_of(*r);
    }
    enrol(s);
    return state_of(*r);
}

// The attention check's two answers (the colours named in the instructions).
json StudyService::attention(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string single = string_field(body, "single"), joint = string_field(body, "joint");
    if (single.size() > 20 || joint.size() > 20) refuse(400, "attention: an answer is a colour name");
    const bool ok = single == "orange" && joint == "cyan";
    // A failed check ends the session when the study screens out (hrc serve --attention-screen-out).
    const bool screened_out = !ok && options_.attention_screen_out;
    StudyWrites writes;
    writes.attention(id, single, joint, ok);
    if (screened_out) writes.end_session(id, now(), "attention");
    store_.commit(std::move(writes));
    r->attention = true;
    if (screened_out) {
        r->ended = true;
        r->end_reason = "attention";
    }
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
    if (speed != 1 && !options_.pilot)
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
        const auto schedule = make_schedule(static_cast<int>(stimuli_.main.size()), r->slot, r->seed);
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
    a->attempt = store_.next_attempt(id, a->seq);
    // A first attempt starts; a later one restarts the trial, whose earlier
    // attempt never finished: after a reload (or the page opened again), or
    // after a lost connection; NULL when the client did not say.
    std::optional<std::string> cause;
    if (a->attempt == 1)
        cause = "start";
    else if (!said.empty())
        cause = said == "connection" ? "connection" : "reload";
    StudyWrites writes;
    writes.interrupt_attempts(id, a->seq);
    writes.start_attempt({id, a->seq, a->attempt, now(), cause, speed});
    if (options_.control == Control::keys) {
        // The trajectory's first sample, the start at t = 0 (the page's batches follow as batch 0, 1, ...).
        const Vec2 start = a->layout->layout.human;
        writes.add_samples(id, a->seq, a->attempt, -1, json::array({json::array({0.0, start.x(), start.y()})}).dump(),
                           now());
    }
    store_.commit(std::move(writes));
    // The trial borrows the stimulus's layout (the service's for its lifetime) and this attempt's allocator.
    a->keys = options_.control == Control::keys;
    a->started_at = now();
    a->speed = speed;
    if (a->keys) {
        // docs/model.md §3.10: the participant's samples are the human, from the start at t = 0.
        a->human = HumanModel{};
        a->human.kind = HumanKind::trajectory;
        a->human.trajectory = {{0.0, a->layout->layout.human}};
        a->human.trajectory_open = true;
        a->trial.emplace(a->layout->layout, *a->policy, a->human, a->seed, a->allocator.get(), options);
    } else {
        a->trial.emplace(a->layout->layout, *a->policy, a->human, a->seed, a->allocator.get(), options, true);
    }
    const bool more = a->trial->advance();
    json out{{"seq", a->seq},
             {"attempt", a->attempt},
             {"practice", a->practice},
             {"number", a->practice ? a->seq + 1 : a->seq - practice_trials + 1},
             {"of", a->practice ? practice_trials : main_trials()},
             {"colour", a->colour},
             {"layout", layout_json(a->layout->layout)},
             {"segment", take_segment(*a, more)}};
    if (a->keys) out["reach_radius"] = a->human.reach_radius;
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
    const auto remaining = a->trial->remaining();
    if (std::find(remaining.begin(), remaining.end(), t) == remaining.end())
        refuse(409, "decide: task \"" + task + "\" is done");
    if (!a->trial->pending()) refuse(409, "decide: no decision is pending");
    // docs/model.md §2.4, §3.6: the side of the movement, drawn after the target, one
    // uniform per pick, as the engine draws it for a simulated human.
    const Side side = uniform01(a->sides) < 0.5 ? Side::left : Side::right;
    a->trial->decide(t, side);
    const TrialSpec spec = spec_of(*r, *a);
    const auto records = choice_records(a->layout->layout, spec, a->layout->name, a->trial->result().decisions);
    StudyWrites writes;
    writes.add_decision({id, a->seq, a->attempt, static_cast<int>(side), records.back(), now(), response_ms});
    store_.commit(std::move(writes));
    a->chosen.push_back(task);
    ++a->step;
    const bool more = a->trial->advance();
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
    // The page's clock may not run ahead of the server's: a trial's time is at
    // most the time since it started (at the page's speed), with 1 s for the
    // network and the page's own start.
    const double latest = (now() - a->started_at) * a->speed + 1.0;
    if (batch_samples.back().t > latest)
        refuse(400, "samples: batch " + std::to_string(batch) + " reaches t = " + number(batch_samples.back().t) +
                        " s, ahead of the trial's clock (" + number(latest - 1.0) + " s since it started)");
    try {
        a->trial->add_human_samples(batch_samples);  // all or none; the engine's checks (docs/model.md §3.10)
    } catch (const ParameterError& e) {
        refuse(400, std::string("samples: batch ") + std::to_string(batch) + ": " + e.what());
    }
    // Stored as the page sent them (the numbers read back bit for bit), before the answer.
    StudyWrites writes;
    writes.add_samples(id, a->seq, a->attempt, static_cast<int>(batch), list.dump(), now());
    ++a->batches;
    a->trial->advance();
    json out = take_segment(*a, false);
    if (!a->trial->finished()) {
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
    const TrialResult& result = a->trial->result();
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
                       {"bonus_cents", bonus}};
    s.active.reset();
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
    StudyWrites writes;
    writes.add_preference(id, static_cast<int>(block), r->trials_done - practice_trials,
                          role_names[static_cast<std::size_t>(role)], now());
    store_.commit(std::move(writes));
    ++r->preferences;
    return state_of(*r);
}

// The Likert items for each robot and the forced choices (most and least preferred).
json StudyService::survey(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const json& likert = field(body, "likert");
    if (!likert.is_object()) refuse(400, "survey: \"likert\" must be an object of colour: [11 answers]");
    StudyWrites writes;  // validated first, then committed at once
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
            writes.add_survey_answer(id, role_names[static_cast<std::size_t>(role)],
                                     std::string(likert_items[i].scale), std::to_string(likert_items[i].item),
                                     likert_items[i].reversed, static_cast<int>(v.get<std::int64_t>()));
        }
    }
    const int most = colour_index(string_field(body, "most")), least = colour_index(string_field(body, "least"));
    if (most < 0 || least < 0) refuse(400, "survey: \"most\" and \"least\" must be red, blue or yellow");
    if (most == least) refuse(400, "survey: the most and the least preferred robot must differ");
    for (int role = 0; role < roles; ++role)
        for (const auto& [item, c] : {std::pair<const char*, int>{"most", most}, {"least", least}})
            writes.add_survey_answer(id, role_names[static_cast<std::size_t>(role)], "forced_choice", item, false,
                                     r->colours[static_cast<std::size_t>(role)] ==
                                         colour_names[static_cast<std::size_t>(c)]);
    store_.commit(std::move(writes));
    r->survey = true;
    return state_of(*r);
}

// The final attention question; gives the completion code.
json StudyService::final_answer(Slot& s, const json& body) {
    Record* const r = &s.record;
    const std::string& id = r->id;
    const std::string answer = string_field(body, "answer");
    if (answer != "yes" && answer != "no") refuse(400, "final: \"answer\" must be yes or no");
    // The platform's code (Prolific's is the study's), else one of their own to paste back.
    std::string code = options_.exits.completion_code;
    if (code.empty()) {
        code = random_hex(5);
        std::transform(code.begin(), code.end(), code.begin(),
                       [](char c) { return static_cast<char>(std::toupper(c)); });
        code = "HRC-" + code;
    }
    StudyWrites writes;
    writes.finish_session(id, answer, code, now());
    store_.commit(std::move(writes));
    r->final_attention = true;
    r->completion_code = code;
    return state_of(*r);
}

json StudyService::monitor() {
    const double t = now();
    const int main_trials = this->main_trials();
    std::map<std::string, std::map<std::string, int>> phases;        // phase -> condition -> participants
    std::map<std::string, std::map<std::string, int>> by_condition;  // condition -> enrolled, finished
    std::map<std::string, int> arrangements;  // "condition: fixed,reactive,predictive colours" -> finished
    int owed = 0, earning = 0, held = 0, finished = 0, timed_out = 0, screened_out = 0;
    for (const Record& r : store_.participants()) {
        const std::string condition(to_string(r.condition));
        const std::string phase = phase_of(r, main_trials);
        ++phases[phase][condition];
        ++by_condition[condition]["enrolled"];
        by_condition[condition]["finished"] += 0;  // listed even while none has
        if (phase == "done") {
            ++finished;
            ++by_condition[condition]["finished"];
            owed += r.bonus_cents;
            ++arrangements[condition + ": " + r.colours[0] + "," + r.colours[1] + "," + r.colours[2]];
        } else if (holds_place(r)) {
            ++held;
            earning += r.bonus_cents;
        }
        timed_out += phase == "timed_out";
        screened_out += phase == "screened_out";
    }
    const MonitorCounts counts = store_.monitor_counts();
    const std::vector<double>& sessions = counts.session_seconds;
    // Visitors who have not consented: still reading the consent, or declined.
    phases["consent"]["no place"] = static_cast<int>(counts.reading_consent);
    phases["declined"]["no place"] = static_cast<int>(counts.declined);
    json colours = json::object();
    for (const auto& [k, n] : arrangements) colours[k] = n;
    json median = nullptr;
    if (!sessions.empty()) median = sessions[sessions.size() / 2] / 60;
    return {
        {"time", t},
        {"enrolment",
         {{"status", enrolment_status()},
          {"quota", options_.participants},
          {"finished", finished},
          {"playing", held},
          {"timed_out", timed_out},
          {"screened_out", screened_out},
          {"abandon_after_minutes", options_.abandon_after / 60}}},
        {"phases", phases},
        {"conditions", by_condition},
        {"colours", colours},
        {"trials",
         {{"running", counts.running},
          {"interrupted", counts.interrupted},
          {"restarted", counts.restarted},
          {"finished", counts.main_finished}}},
        {"attention", {{"failed_check", counts.failed_check}, {"final_no", counts.final_no}}},
        {"bonus_cents", {{"owed", owed}, {"earned_by_those_playing", earning}}},
        {"session_minutes",
         {{"median", median},
          {"finished", sessions.size()},
          {"consent_says", consent_minutes_},
          {"consent_basis", consent_basis_}}},
        {"platform", std::string(to_string(options_.platform))},
    };
}

}  // namespace hrc::study
