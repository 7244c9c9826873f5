// `hrc study export` (docs/study.md "Data"): the database's tables as CSV files.

#include "hrc/study/export.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/study_store.hpp"

#include "study_schema.hpp"

#include "hrc/io/choices.hpp"
#include "hrc/io/csv.hpp"
#include "hrc/io/text_file.hpp"
#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/io/trial_csv.hpp"
#include "hrc/text.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <initializer_list>
#include <iostream>
#include <ostream>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace hrc::study {
namespace {

// Each file is built whole, then written by the io library's one file writer
// (write_text_file: refuses to replace without --force, gives the OS's reason).

/// One record of the export's files: every cell through the io library's
/// RFC 4180 quoting (csv_quote), the cells joined by commas.
template <class Cells>
void write_cells(std::ostream& out, const Cells& cells) {
    bool first = true;
    for (const std::string_view cell : cells) {
        if (!first) out << ',';
        out << csv_quote(cell);
        first = false;
    }
    out << '\n';
}
void write_record(std::ostream& out, std::initializer_list<std::string_view> cells) { write_cells(out, cells); }

}  // namespace

std::vector<std::string> trial_fields(const ExportTrial& e) {
    const StoredTrial& t = e.trial;
    TrialSpec spec;
    spec.participant = e.number;
    spec.condition = e.condition;
    spec.seed = t.seed;
    spec.human = t.human;
    // The trial CSV's own writer (hrc experiment's), then its cells: the export quotes each as it writes it.
    std::vector<std::string> fields = split_csv_record(csv_row({spec, t.layout, t.result, t.robot}, false));
    if (!t.has_avoid_penalty) fields.at(7).clear();  // not recorded (an hrc before it)
    return fields;
}

std::string choice_line(const ChoiceRecord& choice) {
    std::ostringstream row;
    write_choice_row(row, choice);
    std::string line = row.str();
    line.pop_back();  // its line end
    return line;
}

void export_study(const std::filesystem::path& db, const std::filesystem::path& out, bool force) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(db, ec)) throw InputError(db.string() + ": no such database");
    StudyStore store(db, true, &std::cerr);  // a database of an earlier hrc: migrated, after a backup
    std::filesystem::create_directories(out, ec);
    if (ec) throw InputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
    const StudyTables tables = store.export_tables();

    std::ostringstream trials;
    // hrc experiment's columns, then the study's own: how many attempts the
    // trial took, why each restart happened, and the finished attempt's speed.
    trials << csv_header(false) << ",attempts,restarts,speed\n";
    for (const ExportTrial& t : tables.trials) {
        std::vector<std::string> fields = trial_fields(t);
        fields.push_back(std::to_string(t.trial.attempt));
        fields.push_back(t.restarts);
        fields.push_back(t.speed ? number(*t.speed) : std::string());
        write_cells(trials, fields);
    }
    write_text_file(out / "trials.csv", trials.str(), force);

    // The decisions of each finished trial's own attempt (an interrupted one is not the trial).
    std::ostringstream choices;
    // hrc fit's columns, then the page's response time of each decision (hrc fit reads it and ignores it).
    std::ostringstream header_line;
    write_choices_header(header_line);
    std::string choices_header = header_line.str();
    choices_header.pop_back();  // its line end
    choices << choices_header << ',' << choices_response_column << '\n';
    for (const ExportChoice& c : tables.choices)
        choices << choice_line(c.choice) << ',' << (c.response_ms ? number(*c.response_ms) : std::string()) << '\n';
    write_text_file(out / "choices.csv", choices.str(), force);

    // --control keys: the participants' avatars, every sample of each finished
    // main trial's own attempt (docs/study.md "The keys study"), from the start at t = 0.
    std::ostringstream trajectories;
    write_record(trajectories, {"participant", "trial", "layout", "robot", "seed", "t", "x", "y"});
    for (const ExportSamples& s : tables.samples) {
        const nlohmann::json batch = nlohmann::json::parse(s.samples);
        const std::string participant = std::to_string(s.number);
        const std::string trial = std::to_string(s.seq - practice_trials + 1);
        const std::string seed = std::to_string(s.seed);
        for (const auto& sample : batch)
            write_record(trajectories, {participant, trial, s.layout, s.robot, seed, number(sample[0].get<double>()),
                                        number(sample[1].get<double>()), number(sample[2].get<double>())});
    }
    write_text_file(out / "trajectories.csv", trajectories.str(), force);

    const auto robot_column = [](const std::string& role, const std::string& condition) {
        return role == "predictive" ? condition : role;
    };
    std::ostringstream prefs;
    write_record(prefs, {"participant", "condition", "block", "trial", "robot", "colour", "chosen"});
    for (const ExportPreference& p : tables.preferences)
        for (int k = 0; k < roles; ++k) {
            const std::string role = role_names[static_cast<std::size_t>(k)];
            write_record(prefs, {std::to_string(p.number), p.condition, std::to_string(p.block),
                                 std::to_string(p.trials), robot_column(role, p.condition),
                                 p.colours[static_cast<std::size_t>(k)], p.role == role ? "1" : "0"});
        }
    write_text_file(out / "preferences.csv", prefs.str(), force);

    std::ostringstream survey;
    write_record(survey, {"participant", "condition", "robot", "colour", "scale", "item", "reversed", "response"});
    for (const ExportSurveyAnswer& v : tables.survey)
        write_record(survey, {std::to_string(v.number), v.condition, robot_column(v.role, v.condition), v.colour,
                              v.scale, v.item, std::to_string(v.reversed), std::to_string(v.response)});
    write_text_file(out / "survey.csv", survey.str(), force);

    std::ostringstream people;
    // The session's times on the server's clock [unix s], and its length from
    // consent to the last answer; then its place in the design, how it ended
    // if it did not finish, and the platform's session (what a platform pays by).
    write_record(people, {"participant", "condition", "colours", "attention_colours_ok", "attention_final", "completed",
                          "bonus_cents", "completion_code", "created", "consented", "finished", "session_seconds",
                          "place", "ended", "end_reason", "platform_session"});
    const auto time = [](const std::optional<double>& t) { return t ? number(*t) : std::string(); };
    for (const ExportParticipant& p : tables.participants) {
        const std::string colours =
            "fixed=" + p.colours[0] + ";reactive=" + p.colours[1] + ';' + p.condition + '=' + p.colours[2];
        const std::string session = p.consented && p.finished ? number(*p.finished - *p.consented) : std::string();
        // The final question's yes or no as 1 or 0, as the analysis reads it (empty: not answered).
        const std::string final_answer = !p.final_attention ? std::string() : *p.final_attention == "yes" ? "1" : "0";
        write_record(people, {std::to_string(p.number), p.condition, colours,
                              p.attention_ok ? std::to_string(*p.attention_ok) : std::string(), final_answer,
                              std::to_string(p.completed ? 1 : 0), std::to_string(p.bonus_cents), p.completion_code,
                              time(p.created), time(p.consented), time(p.finished), session, std::to_string(p.place),
                              time(p.ended), p.end_reason, p.platform_session});
    }
    write_text_file(out / "participants.csv", people.str(), force);
}

}  // namespace hrc::study
