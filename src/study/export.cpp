// `hrc study export` (docs/study.md "Data"): the database's tables as CSV files.

#include "hrc/study/export.hpp"

#include "hrc/study/design.hpp"
#include "hrc/study/store.hpp"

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

/// A trial's row's fields as the current trial CSV has them. A database
/// written by an older hrc holds rows with fewer fields: before avoid_penalty
/// (docs/model.md §8.4), the eighth, one short; before error_rate_belief
/// (§7.1) too, second to last, two short. The missing fields are left empty
/// (not recorded).
std::vector<std::string> current_trial_fields(const std::string& row, std::size_t header_fields) {
    std::vector<std::string> fields = split_csv_record(row, "study trial row");
    const std::size_t missing = header_fields - std::min(header_fields, fields.size());
    if (missing == 0 || missing > 2) return fields;
    if (missing == 2) fields.insert(fields.end() - 1, std::string());  // error_rate_belief, before the status
    fields.insert(fields.begin() + 7, std::string());                   // avoid_penalty, after bezier_b
    return fields;
}

}  // namespace

void export_study(const std::filesystem::path& db, const std::filesystem::path& out, bool force) {
    std::error_code ec;
    if (!std::filesystem::is_regular_file(db, ec)) throw InputError(db.string() + ": no such database");
    Store store(db, study_schema);
    upgrade_study_schema(store);  // a database of an earlier hrc: the newer columns, NULL
    std::filesystem::create_directories(out, ec);
    if (ec) throw InputError(out.string() + ": cannot create the folder (" + ec.message() + ")");
    // One read transaction: the five files are one snapshot even while the study runs.
    Store::Transaction snapshot(store, false);

    const auto trials_path = out / "trials.csv";
    std::ostringstream trials;
    const std::string header = csv_header(false);
    const std::size_t header_fields = split_csv_record(header).size();
    // hrc experiment's columns, then the study's own: how many attempts the
    // trial took, why each restart happened, and the finished attempt's speed.
    trials << header << ",attempts,restarts,speed\n";
    store.query(
        "SELECT t.csv_row, t.attempt, "
        "(SELECT coalesce(group_concat(c, ';'), '') FROM (SELECT coalesce(a.cause, 'unknown') AS c FROM attempts a "
        "WHERE a.participant = t.participant AND a.seq = t.seq AND a.attempt > 1 ORDER BY a.attempt)), "
        "(SELECT a.speed FROM attempts a WHERE a.participant = t.participant AND a.seq = t.seq AND "
        "a.attempt = t.attempt) "
        "FROM trials t JOIN participants p ON p.id = t.participant WHERE t.practice = 0 ORDER BY p.number, t.seq",
        {}, [&](Statement& s) {
            std::vector<std::string> fields = current_trial_fields(s.text(0), header_fields);
            fields.push_back(std::to_string(s.integer(1)));
            fields.push_back(s.text(2));
            fields.push_back(s.is_null(3) ? std::string() : number(s.real(3)));
            write_cells(trials, fields);
        });
    write_text_file(trials_path, trials.str(), force);

    // The decisions of each finished trial's own attempt (an interrupted one is not the trial).
    const auto choices_path = out / "choices.csv";
    std::ostringstream choices;
    // hrc fit's columns, then the page's response time of each decision (hrc fit reads it and ignores it).
    std::ostringstream header_line;
    write_choices_header(header_line);
    std::string choices_header = header_line.str();
    choices_header.pop_back();  // its line end
    choices << choices_header << ',' << choices_response_column << '\n';
    store.query(
        "SELECT d.choice_row, d.response_ms FROM decisions d JOIN trials t ON t.participant = d.participant AND "
        "t.seq = d.seq AND t.attempt = d.attempt JOIN participants p ON p.id = d.participant "
        "WHERE t.practice = 0 ORDER BY p.number, d.seq, d.step",
        {}, [&](Statement& s) {
            choices << s.text(0) << ',' << (s.is_null(1) ? std::string() : number(s.real(1))) << '\n';
        });
    write_text_file(choices_path, choices.str(), force);

    // --control keys: the participants' avatars, every sample of each finished
    // main trial's own attempt (docs/study.md "The keys study"), from the start at t = 0.
    const auto trajectories_path = out / "trajectories.csv";
    std::ostringstream trajectories;
    write_record(trajectories, {"participant", "trial", "layout", "robot", "seed", "t", "x", "y"});
    store.query(
        "SELECT p.number, t.seq, t.layout, t.robot, t.seed, s.samples FROM samples s JOIN trials t ON "
        "t.participant = s.participant AND t.seq = s.seq AND t.attempt = s.attempt JOIN participants p ON "
        "p.id = s.participant WHERE t.practice = 0 ORDER BY p.number, t.seq, s.batch",
        {}, [&](Statement& s) {
            const nlohmann::json batch = nlohmann::json::parse(s.text(5));
            const std::string participant = std::to_string(s.integer(0));
            const std::string trial = std::to_string(s.integer(1) - practice_trials + 1);
            const std::string seed = std::to_string(s.integer(4));
            const std::string layout = s.text(2), robot = s.text(3);
            for (const auto& sample : batch)
                write_record(trajectories, {participant, trial, layout, robot, seed, number(sample[0].get<double>()),
                                            number(sample[1].get<double>()), number(sample[2].get<double>())});
        });
    write_text_file(trajectories_path, trajectories.str(), force);

    const auto robot_column = [](const std::string& role, const std::string& condition) {
        return role == "predictive" ? condition : role;
    };
    const auto prefs_path = out / "preferences.csv";
    std::ostringstream prefs;
    write_record(prefs, {"participant", "condition", "block", "trial", "robot", "colour", "chosen"});
    store.query(
        "SELECT p.number, p.condition, q.block, q.trials, q.role, p.colour_fixed, p.colour_reactive, "
        "p.colour_predictive FROM preferences q JOIN participants p ON p.id = q.participant "
        "ORDER BY p.number, q.block",
        {}, [&](Statement& s) {
            for (int k = 0; k < roles; ++k) {
                const std::string role = role_names[static_cast<std::size_t>(k)];
                write_record(prefs, {std::to_string(s.integer(0)), s.text(1), std::to_string(s.integer(2)),
                                     std::to_string(s.integer(3)), robot_column(role, s.text(1)), s.text(5 + k),
                                     s.text(4) == role ? "1" : "0"});
            }
        });
    write_text_file(prefs_path, prefs.str(), force);

    const auto survey_path = out / "survey.csv";
    std::ostringstream survey;
    write_record(survey, {"participant", "condition", "robot", "colour", "scale", "item", "reversed", "response"});
    // Robots in role order, then the items in the table's order, the forced choices last.
    store.query(
        "SELECT p.number, p.condition, v.role, CASE v.role WHEN 'fixed' THEN p.colour_fixed WHEN 'reactive' THEN "
        "p.colour_reactive ELSE p.colour_predictive END, v.scale, v.item, v.reversed, v.response "
        "FROM survey v JOIN participants p ON p.id = v.participant ORDER BY p.number, "
        "v.scale = 'forced_choice', CASE v.role WHEN 'fixed' THEN 0 WHEN 'reactive' THEN 1 ELSE 2 END, "
        "CASE v.scale WHEN 'fluency' THEN 0 WHEN 'contribution' THEN 1 WHEN 'trust' THEN 2 WHEN 'capability' THEN 3 "
        "WHEN 'perceptiveness' THEN 4 ELSE 5 END, v.item = 'least', v.item",
        {}, [&](Statement& s) {
            write_record(survey,
                         {std::to_string(s.integer(0)), s.text(1), robot_column(s.text(2), s.text(1)), s.text(3),
                          s.text(4), s.text(5), std::to_string(s.integer(6)), std::to_string(s.integer(7))});
        });
    write_text_file(survey_path, survey.str(), force);

    const auto people_path = out / "participants.csv";
    std::ostringstream people;
    // The session's times on the server's clock [unix s], and its length from
    // consent to the last answer; then its place in the design, how it ended
    // if it did not finish, and the platform's session (what a platform pays by).
    write_record(people, {"participant", "condition", "colours", "attention_colours_ok", "attention_final", "completed",
                          "bonus_cents", "completion_code", "created", "consented", "finished", "session_seconds",
                          "place", "ended", "end_reason", "platform_session"});
    store.query(
        "SELECT p.number, p.condition, p.colour_fixed, p.colour_reactive, p.colour_predictive, "
        "p.attention_ok, p.final_attention, p.completion_code IS NOT NULL, "
        "(SELECT coalesce(sum(bonus_cents), 0) FROM trials WHERE participant = p.id), "
        "coalesce(p.completion_code, ''), p.created, p.consented, p.finished, coalesce(p.slot, p.number), p.ended, "
        "coalesce(p.end_reason, ''), coalesce(v.platform_session, '') "
        "FROM participants p LEFT JOIN visitors v ON v.id = p.id ORDER BY p.number",
        {}, [&](Statement& s) {
            const std::string cond = s.text(1);
            const std::string colours = "fixed=" + s.text(2) + ";reactive=" + s.text(3) + ';' + cond + '=' + s.text(4);
            const auto time = [&](int column) { return s.is_null(column) ? std::string() : number(s.real(column)); };
            const std::string session =
                s.is_null(11) || s.is_null(12) ? std::string() : number(s.real(12) - s.real(11));
            // The final question's yes or no as 1 or 0, as the analysis reads it (empty: not answered).
            const std::string final_answer = s.is_null(6) ? std::string() : s.text(6) == "yes" ? "1" : "0";
            write_record(people,
                         {std::to_string(s.integer(0)), cond, colours,
                          s.is_null(5) ? std::string() : std::to_string(s.integer(5)), final_answer,
                          std::to_string(s.integer(7)), std::to_string(s.integer(8)), s.text(9), time(10), time(11),
                          time(12), session, std::to_string(s.integer(13)), time(14), s.text(15), s.text(16)});
        });
    write_text_file(people_path, people.str(), force);
    snapshot.commit();
}

}  // namespace hrc::study
