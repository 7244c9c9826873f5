#pragma once
// The study's data model in one place (docs/study.md "Data"): the schema and
// every statement the service and the export run are in
// src/study/study_store.cpp; they call the typed methods here. A trial's row
// and each decision are columns, the export's cells made from them by the io
// library's writers. The schema has a version (PRAGMA user_version): a
// database of an earlier hrc is migrated when opened, after a backup copy.

#include "hrc/study/design.hpp"
#include "hrc/study/platform.hpp"
#include "hrc/study/store.hpp"

#include "hrc/choice_record.hpp"
#include "hrc/experiment.hpp"
#include "hrc/simulation.hpp"

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace hrc::study {

/// The schema this hrc writes. 0: the databases before it (no user_version;
/// the trial rows and decisions as CSV text), migrated when opened.
inline constexpr int study_schema_version = 1;

/// What the database says about a participant: a visitor before consent
/// (`enrolled` false: only the visitors row), then the participant.
struct ParticipantRecord {
    std::string id;
    bool enrolled = false;  // has a participants row: a place (number, slot, condition, colours)
    bool declined = false;
    PlatformIds platform;  // the ids the page's exit needs (session, MTurk's host)
    int number = 0;
    int slot = 0;  // the design's cell: condition, colours and Latin-square row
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
    bool ended = false;      // timed out or screened out (end_reason)
    std::string end_reason;  // timed_out | attention
};

/// Of a participant, what their place in the design needs.
struct PlaceHolder {
    std::string id;
    int slot = 0;
    bool consented = false;
    bool finished = false;  // answered the final question
    bool ended = false;
};

/// A page load: the visitor's row, before any consent.
struct NewVisitor {
    std::string id;
    double created = 0;  // [unix s]
    Platform platform = Platform::none;
    std::string platform_participant;  // the keyed hash of the platform's id ("": none)
    PlatformIds ids;                   // study, session, return_to ("": not given)
};

/// The place, condition and colours a participant gets at consent.
struct Enrolment {
    std::string id;
    bool had_row = false;  // a page load of an earlier hrc made their participants row: updated, not inserted
    int number = 0;
    std::uint64_t seed = 0;
    Condition condition = Condition::oracle;
    std::array<std::string, 3> colours;  // by role
    double consented = 0;                // [unix s]
    int slot = 0;
};

/// One attempt at a trial, as it starts.
struct AttemptStart {
    std::string participant;
    int seq = 0;
    int attempt = 1;
    double started = 0;                // [unix s]
    std::optional<std::string> cause;  // start | reload | connection (nullopt: not said)
    double speed = 1;
};

/// One decision of a participant: the choices CSV's record (its trial's
/// fields, participant to seed, are the trial row's and are not kept twice).
struct StoredDecision {
    std::string participant;
    int seq = 0;
    int attempt = 1;
    int side = 0;  // hrc::Side as a number (docs/model.md §2.4); 0 for a steering participant
    ChoiceRecord choice;
    double at = 0;                      // [unix s] the server's clock
    std::optional<double> response_ms;  // the page's measure (nullopt: not said)
};

/// A finished trial: its study fields and the trial CSV's (hrc experiment's).
struct StoredTrial {
    std::string participant;  // the id
    int seq = 0;
    bool practice = false;
    int block = 0;      // 1-based; practice: none
    std::string robot;  // to_string(RobotKind)
    std::string colour;
    std::string layout;  // the stimulus's name
    std::uint64_t seed = 0;
    int attempt = 1;
    int bonus_cents = 0;
    std::string task_order;  // the chosen task ids, then the rest: hrc simulate --order
    double finished = 0;     // [unix s]
    ParticipantParams human;
    bool has_avoid_penalty = true;  // false: a row of an hrc before avoid_penalty (docs/model.md §8.4)
    TrialResult result;             // its decisions are not kept here
};

/// The trial CSV row's participant and condition, as hrc experiment's columns name them.
struct ExportTrial {
    int number = 0;         // the participant's
    std::string condition;  // practice | oracle | bayesian
    StoredTrial trial;
    std::string restarts;         // the causes of the attempts after the first, ';'-joined
    std::optional<double> speed;  // the finished attempt's
};

struct ExportChoice {
    ChoiceRecord choice;  // participant to seed from the trial it belongs to
    std::optional<double> response_ms;
};

struct ExportSamples {
    int number = 0;
    int seq = 0;
    std::string layout, robot;
    std::uint64_t seed = 0;
    std::string samples;  // the page's batch as it sent it: JSON [[t, x, y], ...]
};

struct ExportPreference {
    int number = 0;
    std::string condition;
    int block = 0, trials = 0;
    std::string role;                    // the one chosen
    std::array<std::string, 3> colours;  // by role
};

struct ExportSurveyAnswer {
    int number = 0;
    std::string condition, role, colour, scale, item;
    int reversed = 0, response = 0;
};

struct ExportParticipant {
    int number = 0;
    std::string condition;
    std::array<std::string, 3> colours;
    std::optional<int> attention_ok;
    std::optional<std::string> final_attention;
    bool completed = false;
    int bonus_cents = 0;
    std::string completion_code;
    std::optional<double> created, consented, finished, ended;
    int place = 0;
    std::string end_reason, platform_session;
};

/// Everything `hrc study export` writes, read in one snapshot, each list in
/// the files' order.
struct StudyTables {
    std::vector<ExportTrial> trials;  // main trials
    std::vector<ExportChoice> choices;
    std::vector<ExportSamples> samples;
    std::vector<ExportPreference> preferences;
    std::vector<ExportSurveyAnswer> survey;
    std::vector<ExportParticipant> participants;
};

/// The monitor's counts of the database's rows (docs/study.md "The monitor").
struct MonitorCounts {
    std::int64_t reading_consent = 0;  // visitors who have not consented or declined
    std::int64_t declined = 0;
    std::int64_t running = 0;  // attempts running of participants still in the study
    std::int64_t interrupted = 0;
    std::int64_t restarted = 0;           // trials finished at a later attempt
    std::int64_t main_finished = 0;       // main trials finished
    std::int64_t failed_check = 0;        // the attention check
    std::int64_t final_no = 0;            // the final attention question answered no
    std::vector<double> session_seconds;  // of those finished, consent to finish, sorted
};

/// Writes that commit together or not at all (one Store::Unit, group
/// committed): the handlers collect them, then StudyStore::commit.
class StudyWrites {
public:
    void add_visitor(const NewVisitor& v);
    /// Declined consent (a visitors row made if the page of an earlier hrc had none).
    void decline(const std::string& id, Platform platform, double at);
    void enrol(const Enrolment& e);
    void attention(const std::string& id, const std::string& single, const std::string& joint, bool ok);
    /// The session ends without finishing: `reason` timed_out | attention.
    void end_session(const std::string& id, double at, const std::string& reason);
    /// Every running attempt of the participant is interrupted (`seq` nullopt), or that trial's.
    void interrupt_attempts(const std::string& id, std::optional<int> seq = std::nullopt);
    void start_attempt(const AttemptStart& a);
    /// A sample batch as the page sent it (`batch` -1: the start, made by the server).
    void add_samples(const std::string& id, int seq, int attempt, int batch, const std::string& samples_json,
                     double at);
    void add_decision(const StoredDecision& d);
    /// The trial's row, and its attempt marked finished.
    void add_trial(const StoredTrial& t);
    void add_preference(const std::string& id, int block, int trials, const std::string& role, double at);
    void add_survey_answer(const std::string& id, const std::string& role, const std::string& scale,
                           const std::string& item, bool reversed, int response);
    void finish_session(const std::string& id, const std::string& answer, const std::string& code, double at);

private:
    friend class StudyStore;
    Store::Unit unit_;
};

/// The study's database. Opening one of an earlier schema writes a backup
/// copy beside it (`<db>.v<old>.bak`), said on `log`, then migrates it in one
/// transaction; one of a later schema is refused (StoreError naming both versions).
class StudyStore {
public:
    /// `full`: synchronous=FULL (else NORMAL; store.hpp).
    explicit StudyStore(const std::filesystem::path& path, bool full = true, std::ostream* log = nullptr);

    const std::filesystem::path& path() const { return store_.path(); }
    /// The file's only writer (Store::claim_single_writer).
    void claim_single_writer() { store_.claim_single_writer(); }
    /// The backup written when this open migrated the database (empty: none).
    const std::filesystem::path& backup() const { return backup_; }

    void commit(StudyWrites writes);

    /// Every participant (enrolled), in number order.
    std::vector<ParticipantRecord> participants();
    /// An enrolled participant or a visitor who has not consented.
    std::optional<ParticipantRecord> participant(const std::string& id);
    std::vector<PlaceHolder> places();
    /// The first visitor with this platform id's hash: their id and session.
    std::optional<std::pair<std::string, std::string>> visitor_of_platform(const std::string& hashed);
    /// The study's settings kept with it (stimuli, control, enrolment).
    std::optional<std::string> setting(const std::string& key);
    void set_setting(const std::string& key, const std::string& value);
    /// The number the next participant gets (enrolment order, from 0).
    int next_number();
    /// Participants who answered the final question.
    int finished_count();
    /// The next attempt of the participant's trial `seq` (1: the first).
    int next_attempt(const std::string& id, int seq);
    /// Every decision's response time [ms] the pages measured, sorted.
    std::vector<double> response_times();
    MonitorCounts monitor_counts();
    /// The export's rows, one snapshot even while the study runs.
    StudyTables export_tables();

private:
    Store store_;
    std::filesystem::path backup_;
};

}  // namespace hrc::study
