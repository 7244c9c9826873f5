// The study's schema and every statement on it (docs/study.md "Data"); the
// migration of a database made before the schema had a version is in
// study_migration.cpp.

#include "hrc/study/study_store.hpp"

#include "study_schema.hpp"

#include <algorithm>
#include <utility>

namespace hrc::study {
namespace {

Value text_or_null(const std::string& v) { return v.empty() ? Value{} : Value{v}; }
Value optional_real(const std::optional<double>& v) { return v ? Value{*v} : Value{}; }
std::optional<double> real_or_null(Statement& s, int column) {
    return s.is_null(column) ? std::nullopt : std::optional<double>(s.real(column));
}
std::int64_t int64(int v) { return std::int64_t{v}; }

// The participants columns read_record reads, in its order.
constexpr const char* record_columns =
    "p.id, number, seed, condition, colour_fixed, colour_reactive, colour_predictive, consented IS NOT NULL, "
    "attention_ok IS NOT NULL, final_attention IS NOT NULL, coalesce(completion_code, ''), "
    "(SELECT count(*) FROM trials WHERE participant = p.id), "
    "(SELECT count(*) FROM preferences WHERE participant = p.id), "
    "(SELECT count(*) FROM survey WHERE participant = p.id), "
    "(SELECT coalesce(sum(bonus_cents), 0) FROM trials WHERE participant = p.id), "
    "coalesce(slot, number), ended IS NOT NULL, coalesce(end_reason, ''), v.declined IS NOT NULL, "
    "coalesce(v.platform_session, ''), coalesce(v.platform_return, '') "
    "FROM participants p LEFT JOIN visitors v ON v.id = p.id";

ParticipantRecord read_record(Statement& s) {
    ParticipantRecord x;
    x.id = s.text(0);
    x.enrolled = true;
    x.number = static_cast<int>(s.integer(1));
    x.seed = static_cast<std::uint64_t>(s.integer(2));
    x.condition = parse_condition(s.text(3));
    x.colours = {s.text(4), s.text(5), s.text(6)};
    x.consented = s.integer(7) != 0;
    x.attention = s.integer(8) != 0;
    x.final_attention = s.integer(9) != 0;
    x.completion_code = s.text(10);
    x.trials_done = static_cast<int>(s.integer(11));
    x.preferences = static_cast<int>(s.integer(12));
    x.survey = s.integer(13) > 0;
    x.bonus_cents = static_cast<int>(s.integer(14));
    x.slot = static_cast<int>(s.integer(15));
    x.ended = s.integer(16) != 0;
    x.end_reason = s.text(17);
    x.declined = s.integer(18) != 0;
    x.platform.session = s.text(19);
    x.platform.return_to = s.text(20);
    return x;
}

TrialStatus parse_status(const std::string& text) { return text == "ok" ? TrialStatus::ok : TrialStatus::failed; }

}  // namespace

// --- the schema ---------------------------------------------------------------

const std::vector<const char*>& study_schema_statements() {
    static const std::vector<const char*> statements = {
        "CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT NOT NULL)",
        R"sql(CREATE TABLE IF NOT EXISTS participants (
  id TEXT PRIMARY KEY,              -- random, the participant's key in the URL
  number INTEGER UNIQUE NOT NULL,   -- enrolment order (at consent): the exports' participant column
  seed INTEGER NOT NULL,            -- random; the schedule and every trial seed derive from it
  condition TEXT NOT NULL,          -- oracle | bayesian
  colour_fixed TEXT NOT NULL, colour_reactive TEXT NOT NULL, colour_predictive TEXT NOT NULL,
  created REAL NOT NULL,            -- server clock [unix s]
  consented REAL,
  attention_single TEXT, attention_joint TEXT, attention_ok INTEGER,
  final_attention TEXT,
  completion_code TEXT,
  finished REAL,
  slot INTEGER,                     -- the design's cell (condition, colours, Latin-square row); NULL: = number
  ended REAL,                       -- left without finishing: when the server ended the session
  end_reason TEXT                   -- timed_out (no request for --abandon-after) | attention (screened out)
))sql",
        R"sql(CREATE TABLE IF NOT EXISTS visitors (
  id TEXT PRIMARY KEY,              -- the key in the URL from the first page load, before consent
  created REAL NOT NULL,
  platform TEXT NOT NULL,           -- none | prolific | mturk
  platform_participant TEXT,        -- HMAC-SHA256 of PROLIFIC_PID or workerId under the key file (never the id)
  platform_study TEXT,              -- STUDY_ID | hitId
  platform_session TEXT,            -- SESSION_ID | assignmentId: what the platform pays by
  platform_return TEXT,             -- mturk's turkSubmitTo
  declined REAL                     -- consent declined
))sql",
        "CREATE INDEX IF NOT EXISTS visitors_by_platform_participant ON visitors (platform_participant)",
        R"sql(CREATE TABLE IF NOT EXISTS attempts (
  participant TEXT NOT NULL REFERENCES participants(id), seq INTEGER NOT NULL, attempt INTEGER NOT NULL,
  status TEXT NOT NULL,             -- running | finished | interrupted
  started REAL NOT NULL,
  cause TEXT,                       -- start | reload | connection (a restart's; NULL: not said)
  speed REAL,                       -- the page's animation speed (1: real time; NULL: not said)
  PRIMARY KEY (participant, seq, attempt)))sql",
        // A decision: the choices CSV's record (include/hrc/io/choices.hpp) but
        // for its trial's fields (participant to seed), which are the trial's row.
        R"sql(CREATE TABLE IF NOT EXISTS decisions (
  participant TEXT NOT NULL, seq INTEGER NOT NULL, attempt INTEGER NOT NULL,
  step INTEGER NOT NULL,            -- the choices CSV's decision: 0, 1, ... in the attempt
  task TEXT NOT NULL,               -- chosen
  side INTEGER NOT NULL, t REAL NOT NULL,
  at REAL NOT NULL,
  response_ms REAL,                 -- the page's: from the choice offered to the click (NULL: not said)
  human_x REAL, human_y REAL,       -- [units]
  remaining TEXT,                   -- the ids of the tasks left, in layout order, ';'-joined (as the CSV has them)
  robot_target TEXT,                -- NULL: none
  robot_target_visible INTEGER,
  PRIMARY KEY (participant, seq, attempt, step),
  FOREIGN KEY (participant, seq, attempt) REFERENCES attempts(participant, seq, attempt)))sql",
        R"sql(CREATE TABLE IF NOT EXISTS samples (  -- hrc serve --control keys: the participant's avatar (docs/model.md §3.10)
  participant TEXT NOT NULL, seq INTEGER NOT NULL, attempt INTEGER NOT NULL, batch INTEGER NOT NULL,
  samples TEXT NOT NULL,            -- JSON [[t, x, y], ...] as the page sent it: trial time [s], position [units]
  at REAL NOT NULL,
  PRIMARY KEY (participant, seq, attempt, batch),
  FOREIGN KEY (participant, seq, attempt) REFERENCES attempts(participant, seq, attempt)))sql",
        // A finished trial: the study's fields, then the trial CSV's (docs/model.md
        // §7.3) that are not among them (participant and condition are the participant's).
        R"sql(CREATE TABLE IF NOT EXISTS trials (
  participant TEXT NOT NULL REFERENCES participants(id), seq INTEGER NOT NULL,
  practice INTEGER NOT NULL, block INTEGER, robot TEXT NOT NULL, colour TEXT NOT NULL,
  layout TEXT NOT NULL, seed INTEGER NOT NULL, attempt INTEGER NOT NULL,
  completion_time REAL NOT NULL, bonus_cents INTEGER NOT NULL,
  task_order TEXT NOT NULL,         -- the chosen task ids, then the rest: hrc simulate --order
  finished REAL NOT NULL,
  beta_choice REAL, bezier_b REAL,
  avoid_penalty REAL,               -- NULL: a row of an hrc before it (docs/model.md §8.4)
  single_tasks INTEGER, robot_single INTEGER, human_single INTEGER, both_single INTEGER,
  robot_contested INTEGER, human_contested INTEGER, contested INTEGER, replans INTEGER,
  error_rate REAL, error_rate_belief REAL,  -- NULL: not a bayesian robot (or, the belief's, an hrc before it)
  status TEXT,                      -- ok | failed
  PRIMARY KEY (participant, seq)))sql",
        R"sql(CREATE TABLE IF NOT EXISTS preferences (
  participant TEXT NOT NULL REFERENCES participants(id), block INTEGER NOT NULL, trials INTEGER NOT NULL,
  role TEXT NOT NULL, at REAL NOT NULL,
  PRIMARY KEY (participant, block)))sql",
        R"sql(CREATE TABLE IF NOT EXISTS survey (
  participant TEXT NOT NULL REFERENCES participants(id), role TEXT NOT NULL, scale TEXT NOT NULL,
  item TEXT NOT NULL, reversed INTEGER NOT NULL, response INTEGER NOT NULL,
  PRIMARY KEY (participant, role, scale, item)))sql",
    };
    return statements;
}

// --- the writes ---------------------------------------------------------------

void StudyWrites::add_visitor(const NewVisitor& v) {
    unit_.push_back(
        {"INSERT INTO visitors (id, created, platform, platform_participant, platform_study, "
         "platform_session, platform_return) VALUES (?, ?, ?, ?, ?, ?, ?)",
         {v.id, v.created, std::string(to_string(v.platform)), text_or_null(v.platform_participant),
          text_or_null(v.ids.study), text_or_null(v.ids.session), text_or_null(v.ids.return_to)}});
}

void StudyWrites::decline(const std::string& id, Platform platform, double at) {
    unit_.push_back(
        {"INSERT INTO visitors (id, created, platform, declined) VALUES (?, ?, ?, ?) "
         "ON CONFLICT(id) DO UPDATE SET declined = excluded.declined",
         {id, at, std::string(to_string(platform)), at}});
}

void StudyWrites::enrol(const Enrolment& e) {
    const std::string condition(to_string(e.condition));
    if (e.had_row)
        unit_.push_back(
            {"UPDATE participants SET condition = ?, colour_fixed = ?, colour_reactive = ?, "
             "colour_predictive = ?, consented = ?, slot = ? WHERE id = ?",
             {condition, e.colours[0], e.colours[1], e.colours[2], e.consented, int64(e.slot), e.id}});
    else
        unit_.push_back(
            {"INSERT INTO participants (id, number, seed, condition, colour_fixed, colour_reactive, "
             "colour_predictive, created, consented, slot) VALUES (?, ?, ?, ?, ?, ?, ?, "
             "(SELECT created FROM visitors WHERE id = ?), ?, ?)",
             {e.id, int64(e.number), static_cast<std::int64_t>(e.seed), condition, e.colours[0], e.colours[1],
              e.colours[2], e.id, e.consented, int64(e.slot)}});
}

void StudyWrites::attention(const std::string& id, const std::string& single, const std::string& joint, bool ok) {
    unit_.push_back({"UPDATE participants SET attention_single = ?, attention_joint = ?, attention_ok = ? WHERE id = ?",
                     {single, joint, std::int64_t{ok}, id}});
}

void StudyWrites::end_session(const std::string& id, double at, const std::string& reason) {
    unit_.push_back({"UPDATE participants SET ended = ?, end_reason = ? WHERE id = ?", {at, reason, id}});
}

void StudyWrites::interrupt_attempts(const std::string& id, std::optional<int> seq) {
    if (seq)
        unit_.push_back(
            {"UPDATE attempts SET status = 'interrupted' WHERE participant = ? AND seq = ? AND status = 'running'",
             {id, int64(*seq)}});
    else
        unit_.push_back(
            {"UPDATE attempts SET status = 'interrupted' WHERE participant = ? AND status = 'running'", {id}});
}

void StudyWrites::start_attempt(const AttemptStart& a) {
    unit_.push_back(
        {"INSERT INTO attempts (participant, seq, attempt, status, started, cause, speed) "
         "VALUES (?, ?, ?, 'running', ?, ?, ?)",
         {a.participant, int64(a.seq), int64(a.attempt), a.started, a.cause ? Value{*a.cause} : Value{}, a.speed}});
}

void StudyWrites::add_samples(const std::string& id, int seq, int attempt, int batch, const std::string& samples_json,
                              double at) {
    unit_.push_back({"INSERT INTO samples (participant, seq, attempt, batch, samples, at) VALUES (?, ?, ?, ?, ?, ?)",
                     {id, int64(seq), int64(attempt), int64(batch), samples_json, at}});
}

void StudyWrites::add_decision(const StoredDecision& d) {
    const ChoiceRecord& c = d.choice;
    std::string remaining;
    for (const auto& task : c.remaining) remaining += (remaining.empty() ? "" : ";") + task;
    unit_.push_back(
        {"INSERT INTO decisions (participant, seq, attempt, step, task, side, t, at, response_ms, "
         "human_x, human_y, remaining, robot_target, robot_target_visible) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
         {d.participant, int64(d.seq), int64(d.attempt), int64(c.decision), c.chosen, int64(d.side), c.t, d.at,
          optional_real(d.response_ms), c.human.x(), c.human.y(), remaining, text_or_null(c.robot_target),
          std::int64_t{c.robot_target_visible}}});
}

void StudyWrites::add_trial(const StoredTrial& t) {
    const TrialResult& r = t.result;
    unit_.push_back(
        {"INSERT INTO trials (participant, seq, practice, block, robot, colour, layout, seed, attempt, "
         "completion_time, bonus_cents, task_order, finished, beta_choice, bezier_b, avoid_penalty, single_tasks, "
         "robot_single, human_single, both_single, robot_contested, human_contested, contested, replans, "
         "error_rate, error_rate_belief, status) "
         "VALUES (?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?, ?)",
         {t.participant,
          int64(t.seq),
          std::int64_t{t.practice},
          t.practice ? Value{} : Value{int64(t.block)},
          t.robot,
          t.colour,
          t.layout,
          static_cast<std::int64_t>(t.seed),
          int64(t.attempt),
          r.completion_time,
          int64(t.bonus_cents),
          t.task_order,
          t.finished,
          t.human.beta_choice,
          t.human.bezier_b,
          t.has_avoid_penalty ? Value{t.human.avoid_penalty} : Value{},
          int64(r.single_tasks),
          int64(r.robot_single),
          int64(r.human_single),
          int64(r.both_single),
          int64(r.robot_contested),
          int64(r.human_contested),
          int64(r.contested),
          int64(r.replans),
          optional_real(r.error_rate),
          optional_real(r.error_rate_belief),
          std::string(to_string(r.status))}});
    unit_.push_back({"UPDATE attempts SET status = 'finished' WHERE participant = ? AND seq = ? AND attempt = ?",
                     {t.participant, int64(t.seq), int64(t.attempt)}});
}

void StudyWrites::add_preference(const std::string& id, int block, int trials, const std::string& role, double at) {
    unit_.push_back({"INSERT INTO preferences (participant, block, trials, role, at) VALUES (?, ?, ?, ?, ?)",
                     {id, int64(block), int64(trials), role, at}});
}

void StudyWrites::add_survey_answer(const std::string& id, const std::string& role, const std::string& scale,
                                    const std::string& item, bool reversed, int response) {
    unit_.push_back(
        {"INSERT INTO survey (participant, role, scale, item, reversed, response) VALUES (?, ?, ?, ?, ?, ?)",
         {id, role, scale, item, std::int64_t{reversed}, int64(response)}});
}

void StudyWrites::finish_session(const std::string& id, const std::string& answer, const std::string& code, double at) {
    unit_.push_back({"UPDATE participants SET final_attention = ?, completion_code = ?, finished = ? WHERE id = ?",
                     {answer, code, at, id}});
}

// --- the store ----------------------------------------------------------------

StudyStore::StudyStore(const std::filesystem::path& path, bool full, std::ostream* log) : store_(path, "", full) {
    backup_ = open_study_schema(store_, log);
}

void StudyStore::commit(StudyWrites writes) {
    if (!writes.unit_.empty()) store_.commit_unit(std::move(writes.unit_));
}

std::vector<ParticipantRecord> StudyStore::participants() {
    std::vector<ParticipantRecord> out;
    store_.query(std::string("SELECT ") + record_columns + " ORDER BY number", {},
                 [&](Statement& s) { out.push_back(read_record(s)); });
    return out;
}

std::optional<ParticipantRecord> StudyStore::participant(const std::string& id) {
    std::optional<ParticipantRecord> r;
    store_.query(std::string("SELECT ") + record_columns + " WHERE p.id = ?", {id},
                 [&](Statement& s) { r = read_record(s); });
    if (r) return r;
    // A visitor who has not consented (yet).
    store_.query(
        "SELECT declined IS NOT NULL, coalesce(platform_session, ''), coalesce(platform_return, '') "
        "FROM visitors WHERE id = ?",
        {id}, [&](Statement& s) {
            ParticipantRecord x;
            x.id = id;
            x.declined = s.integer(0) != 0;
            x.platform.session = s.text(1);
            x.platform.return_to = s.text(2);
            r = x;
        });
    return r;
}

std::vector<PlaceHolder> StudyStore::places() {
    std::vector<PlaceHolder> out;
    store_.query(
        "SELECT id, coalesce(slot, number), consented IS NOT NULL, final_attention IS NOT NULL, "
        "ended IS NOT NULL FROM participants",
        {}, [&](Statement& s) {
            out.push_back(
                {s.text(0), static_cast<int>(s.integer(1)), s.integer(2) != 0, s.integer(3) != 0, s.integer(4) != 0});
        });
    return out;
}

std::optional<std::pair<std::string, std::string>> StudyStore::visitor_of_platform(const std::string& hashed) {
    std::optional<std::pair<std::string, std::string>> seen;
    store_.query(
        "SELECT id, coalesce(platform_session, '') FROM visitors WHERE platform_participant = ? "
        "ORDER BY created LIMIT 1",
        {hashed}, [&](Statement& s) { seen.emplace(s.text(0), s.text(1)); });
    return seen;
}

std::optional<std::string> StudyStore::setting(const std::string& key) {
    std::optional<std::string> value;
    store_.query("SELECT value FROM meta WHERE key = ?", {key}, [&](Statement& s) { value = s.text(0); });
    return value;
}

void StudyStore::set_setting(const std::string& key, const std::string& value) {
    store_.run("INSERT INTO meta (key, value) VALUES (?, ?) ON CONFLICT(key) DO UPDATE SET value = excluded.value",
               {key, value});
}

int StudyStore::next_number() {
    return static_cast<int>(store_.integer("SELECT coalesce(max(number) + 1, 0) FROM participants").value_or(0));
}

int StudyStore::finished_count() {
    return static_cast<int>(
        store_.integer("SELECT count(*) FROM participants WHERE final_attention IS NOT NULL").value_or(0));
}

int StudyStore::next_attempt(const std::string& id, int seq) {
    return static_cast<int>(
        store_
            .integer("SELECT coalesce(max(attempt) + 1, 1) FROM attempts WHERE participant = ? AND seq = ?",
                     {id, int64(seq)})
            .value_or(1));
}

std::vector<double> StudyStore::response_times() {
    std::vector<double> out;
    store_.query("SELECT response_ms FROM decisions WHERE response_ms IS NOT NULL ORDER BY response_ms", {},
                 [&](Statement& s) { out.push_back(s.real(0)); });
    return out;
}

MonitorCounts StudyStore::monitor_counts() {
    MonitorCounts m;
    const auto count = [&](const char* sql) { return store_.integer(sql).value_or(0); };
    m.reading_consent = count(
        "SELECT count(*) FROM visitors v WHERE declined IS NULL AND NOT EXISTS "
        "(SELECT 1 FROM participants p WHERE p.id = v.id)");
    m.declined = count("SELECT count(*) FROM visitors WHERE declined IS NOT NULL");
    m.running = count(
        "SELECT count(*) FROM attempts a JOIN participants p ON p.id = a.participant "
        "WHERE a.status = 'running' AND p.ended IS NULL AND p.finished IS NULL");
    m.interrupted = count("SELECT count(*) FROM attempts WHERE status = 'interrupted'");
    m.restarted = count("SELECT count(*) FROM trials WHERE attempt > 1");
    m.main_finished = count("SELECT count(*) FROM trials WHERE practice = 0");
    m.failed_check = count("SELECT count(*) FROM participants WHERE attention_ok = 0");
    m.final_no = count("SELECT count(*) FROM participants WHERE final_attention = 'no'");
    store_.query(
        "SELECT finished - consented FROM participants WHERE finished IS NOT NULL AND consented IS NOT NULL "
        "ORDER BY 1",
        {}, [&](Statement& s) { m.session_seconds.push_back(s.real(0)); });
    return m;
}

// --- the export's reads -------------------------------------------------------

std::vector<ExportTrial> read_trials(Store& store, bool main_only) {
    std::vector<ExportTrial> out;
    store.query(
        std::string(
            "SELECT p.number, CASE WHEN t.practice THEN 'practice' ELSE p.condition END, t.participant, t.seq, "
            "t.practice, coalesce(t.block, 0), t.robot, t.colour, t.layout, t.seed, t.attempt, t.completion_time, "
            "t.bonus_cents, t.task_order, t.finished, t.beta_choice, t.bezier_b, t.avoid_penalty, t.single_tasks, "
            "t.robot_single, t.human_single, t.both_single, t.robot_contested, t.human_contested, t.contested, "
            "t.replans, t.error_rate, t.error_rate_belief, t.status, "
            "(SELECT coalesce(group_concat(c, ';'), '') FROM (SELECT coalesce(a.cause, 'unknown') AS c FROM attempts "
            "a WHERE a.participant = t.participant AND a.seq = t.seq AND a.attempt > 1 ORDER BY a.attempt)), "
            "(SELECT a.speed FROM attempts a WHERE a.participant = t.participant AND a.seq = t.seq AND "
            "a.attempt = t.attempt) "
            "FROM trials t JOIN participants p ON p.id = t.participant ") +
            (main_only ? "WHERE t.practice = 0 " : "") + "ORDER BY p.number, t.seq",
        {}, [&](Statement& s) {
            ExportTrial e;
            e.number = static_cast<int>(s.integer(0));
            e.condition = s.text(1);
            StoredTrial& t = e.trial;
            t.participant = s.text(2);
            t.seq = static_cast<int>(s.integer(3));
            t.practice = s.integer(4) != 0;
            t.block = static_cast<int>(s.integer(5));
            t.robot = s.text(6);
            t.colour = s.text(7);
            t.layout = s.text(8);
            t.seed = static_cast<std::uint64_t>(s.integer(9));
            t.attempt = static_cast<int>(s.integer(10));
            t.bonus_cents = static_cast<int>(s.integer(12));
            t.task_order = s.text(13);
            t.finished = s.real(14);
            t.human.beta_choice = s.real(15);
            t.human.bezier_b = s.real(16);
            t.has_avoid_penalty = !s.is_null(17);
            if (t.has_avoid_penalty) t.human.avoid_penalty = s.real(17);
            TrialResult& r = t.result;
            r.completion_time = s.real(11);
            r.single_tasks = static_cast<int>(s.integer(18));
            r.robot_single = static_cast<int>(s.integer(19));
            r.human_single = static_cast<int>(s.integer(20));
            r.both_single = static_cast<int>(s.integer(21));
            r.robot_contested = static_cast<int>(s.integer(22));
            r.human_contested = static_cast<int>(s.integer(23));
            r.contested = static_cast<int>(s.integer(24));
            r.replans = static_cast<int>(s.integer(25));
            r.error_rate = real_or_null(s, 26);
            r.error_rate_belief = real_or_null(s, 27);
            r.status = parse_status(s.text(28));
            e.restarts = s.text(29);
            e.speed = real_or_null(s, 30);
            out.push_back(std::move(e));
        });
    return out;
}

std::vector<DecisionOfTrial> read_decisions(Store& store, bool exported_only) {
    std::vector<DecisionOfTrial> out;
    // Exported: the decisions of each finished main trial's own attempt (an
    // interrupted one is not the trial). Else every decision of a finished trial.
    store.query(
        std::string("SELECT p.number, CASE WHEN t.practice THEN 'practice' ELSE p.condition END, t.robot, "
                    "t.layout, t.seed, d.step, d.t, d.human_x, d.human_y, d.remaining, "
                    "coalesce(d.robot_target, ''), d.robot_target_visible, d.task, d.response_ms, d.participant, "
                    "d.seq, d.attempt FROM decisions d JOIN trials t ON t.participant = d.participant AND "
                    "t.seq = d.seq ") +
            (exported_only ? "AND t.attempt = d.attempt " : "") + "JOIN participants p ON p.id = d.participant " +
            (exported_only ? "WHERE t.practice = 0 " : "") + "ORDER BY p.number, d.seq, d.attempt, d.step",
        {}, [&](Statement& s) {
            DecisionOfTrial d;
            ChoiceRecord& c = d.choice.choice;
            c.participant = static_cast<int>(s.integer(0));
            c.condition = s.text(1);
            c.robot = s.text(2);
            c.layout = s.text(3);
            c.seed = static_cast<std::uint64_t>(s.integer(4));
            c.decision = static_cast<int>(s.integer(5));
            c.t = s.real(6);
            c.human = {s.real(7), s.real(8)};
            const std::string remaining = s.text(9);
            for (std::size_t from = 0; from <= remaining.size();) {
                const std::size_t end = std::min(remaining.find(';', from), remaining.size());
                c.remaining.push_back(remaining.substr(from, end - from));
                from = end + 1;
            }
            c.robot_target = s.text(10);
            c.robot_target_visible = s.integer(11) != 0;
            c.chosen = s.text(12);
            d.choice.response_ms = real_or_null(s, 13);
            d.participant = s.text(14);
            d.seq = static_cast<int>(s.integer(15));
            d.attempt = static_cast<int>(s.integer(16));
            out.push_back(std::move(d));
        });
    return out;
}

StudyTables StudyStore::export_tables() {
    StudyTables x;
    // One read transaction: the files are one snapshot even while the study runs.
    Store::Transaction snapshot(store_, false);
    x.trials = read_trials(store_, true);
    for (DecisionOfTrial& d : read_decisions(store_, true)) x.choices.push_back(std::move(d.choice));
    // --control keys: every sample of each finished main trial's own attempt, from the start (batch -1).
    store_.query(
        "SELECT p.number, t.seq, t.layout, t.robot, t.seed, s.samples FROM samples s JOIN trials t ON "
        "t.participant = s.participant AND t.seq = s.seq AND t.attempt = s.attempt JOIN participants p ON "
        "p.id = s.participant WHERE t.practice = 0 ORDER BY p.number, t.seq, s.batch",
        {}, [&](Statement& s) {
            x.samples.push_back({static_cast<int>(s.integer(0)), static_cast<int>(s.integer(1)), s.text(2), s.text(3),
                                 static_cast<std::uint64_t>(s.integer(4)), s.text(5)});
        });
    store_.query(
        "SELECT p.number, p.condition, q.block, q.trials, q.role, p.colour_fixed, p.colour_reactive, "
        "p.colour_predictive FROM preferences q JOIN participants p ON p.id = q.participant "
        "ORDER BY p.number, q.block",
        {}, [&](Statement& s) {
            x.preferences.push_back({static_cast<int>(s.integer(0)),
                                     s.text(1),
                                     static_cast<int>(s.integer(2)),
                                     static_cast<int>(s.integer(3)),
                                     s.text(4),
                                     {s.text(5), s.text(6), s.text(7)}});
        });
    // Robots in role order, then the items in the table's order, the forced choices last.
    store_.query(
        "SELECT p.number, p.condition, v.role, CASE v.role WHEN 'fixed' THEN p.colour_fixed WHEN 'reactive' THEN "
        "p.colour_reactive ELSE p.colour_predictive END, v.scale, v.item, v.reversed, v.response "
        "FROM survey v JOIN participants p ON p.id = v.participant ORDER BY p.number, "
        "v.scale = 'forced_choice', CASE v.role WHEN 'fixed' THEN 0 WHEN 'reactive' THEN 1 ELSE 2 END, "
        "CASE v.scale WHEN 'fluency' THEN 0 WHEN 'contribution' THEN 1 WHEN 'trust' THEN 2 WHEN 'capability' THEN 3 "
        "WHEN 'perceptiveness' THEN 4 ELSE 5 END, v.item = 'least', v.item",
        {}, [&](Statement& s) {
            x.survey.push_back({static_cast<int>(s.integer(0)), s.text(1), s.text(2), s.text(3), s.text(4), s.text(5),
                                static_cast<int>(s.integer(6)), static_cast<int>(s.integer(7))});
        });
    store_.query(
        "SELECT p.number, p.condition, p.colour_fixed, p.colour_reactive, p.colour_predictive, "
        "p.attention_ok, p.final_attention, p.completion_code IS NOT NULL, "
        "(SELECT coalesce(sum(bonus_cents), 0) FROM trials WHERE participant = p.id), "
        "coalesce(p.completion_code, ''), p.created, p.consented, p.finished, coalesce(p.slot, p.number), p.ended, "
        "coalesce(p.end_reason, ''), coalesce(v.platform_session, '') "
        "FROM participants p LEFT JOIN visitors v ON v.id = p.id ORDER BY p.number",
        {}, [&](Statement& s) {
            ExportParticipant p;
            p.number = static_cast<int>(s.integer(0));
            p.condition = s.text(1);
            p.colours = {s.text(2), s.text(3), s.text(4)};
            if (!s.is_null(5)) p.attention_ok = static_cast<int>(s.integer(5));
            if (!s.is_null(6)) p.final_attention = s.text(6);
            p.completed = s.integer(7) != 0;
            p.bonus_cents = static_cast<int>(s.integer(8));
            p.completion_code = s.text(9);
            p.created = real_or_null(s, 10);
            p.consented = real_or_null(s, 11);
            p.finished = real_or_null(s, 12);
            p.place = static_cast<int>(s.integer(13));
            p.ended = real_or_null(s, 14);
            p.end_reason = s.text(15);
            p.platform_session = s.text(16);
            x.participants.push_back(std::move(p));
        });
    snapshot.commit();
    return x;
}

}  // namespace hrc::study
