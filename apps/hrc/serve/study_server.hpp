#pragma once
// `hrc serve`: the paper's experiment for real participants (docs/study.md).
// StudyService is the study's logic, request JSON in and reply JSON out, with
// no HTTP in it (unit-testable); run_server puts it behind cpp-httplib.

#include "study_design.hpp"
#include "study_store.hpp"

#include "hrc/experiment.hpp"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace hrc::cli::study {

/// A request the study refuses: the HTTP status (4xx) and a message for the JSON error body.
struct RequestError {
    int status = 400;
    std::string message;
};

/// The layouts of the study: the stimuli of the main trials and the practice
/// trials' layouts, and for the bonus every stimulus's achievable completion
/// times with each robot (the decision tree's leaves, docs/model.md §9.2).
struct Stimuli {
    std::vector<NamedLayout> main;
    std::vector<NamedLayout> practice;
    std::map<std::pair<int, RobotKind>, std::vector<double>> achievable;  // (main layout index, robot) -> times [s]
};

/// Loads the stimuli from `dir` (a multiple of 3 layouts, at least 9),
/// generates the four practice layouts, and walks the decision trees on `jobs` threads.
Stimuli load_stimuli(const std::filesystem::path& dir, int jobs);

/// The database's tables (docs/study.md "Data").
extern const char* const study_schema;

/// The human's avatar: the Bezier motion `hrc experiment` gives its humans by
/// default (docs/model.md §2.3); beta_choice only fills the CSV's column.
HumanModel avatar_model();

struct Record;  // a participant, as the database has them (study_service.cpp)

class StudyService {
public:
    /// `condition`: every new participant's condition (nullopt: balanced).
    StudyService(Store& store, const Stimuli& stimuli, std::optional<Condition> condition);
    ~StudyService();

    nlohmann::json create_participant();
    nlohmann::json state(const std::string& id);
    /// POST /api/participants/ID/ACTION with a JSON object; throws RequestError.
    nlohmann::json act(const std::string& id, const std::string& action, const nlohmann::json& body);

    struct Slot;  // one participant's record, running trial and mutex

private:
    /// The participant's slot, made (from the database) on first use; nullptr: no such participant.
    Slot* slot(const std::string& id);
    nlohmann::json state_of(const Record& record) const;

    Store& store_;
    const Stimuli& stimuli_;
    std::optional<Condition> condition_;
    std::mutex slots_mutex_;
    std::map<std::string, std::unique_ptr<Slot>> slots_;
};

struct ServeOptions {
    std::filesystem::path db;
    std::string host = "127.0.0.1";
    int port = 8080;  // 0: any free port
    std::filesystem::path stimuli;
    std::optional<Condition> condition;
    int threads = 64;  // a keep-alive connection holds a thread while it lasts: at least one per participant at once
    bool sync_full = true;  // SQLite synchronous=FULL (else NORMAL)
};

/// Serves until SIGINT or SIGTERM; prints the URL on stdout. Returns 0.
int run_server(const ServeOptions& options);

/// Writes trials.csv, choices.csv, preferences.csv, survey.csv and
/// participants.csv into `out` (created); refuses to replace files unless `force`.
void export_study(const std::filesystem::path& db, const std::filesystem::path& out, bool force);

}  // namespace hrc::cli::study
