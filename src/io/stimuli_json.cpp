// The stimulus records (docs/layouts.md): generation.json and selection.json
// as `hrc layouts generate` and `hrc layouts select` write them, and reading
// a folder of candidates. The generation and the selection themselves are the
// core's (hrc/stimuli.hpp).

#include "hrc/io/stimuli_json.hpp"

#include "hrc/error.hpp"
#include "hrc/io/layout_json.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <set>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

}  // namespace

std::string generation_record(const GenerationSettings& s) {
    ojson doc;
    doc["generator"] = "hrc layouts generate";
    doc["seed"] = s.seed;
    doc["count"] = s.count;
    doc["tasks"] = s.task_counts;
    doc["single"] = s.single_counts;
    doc["size"] = s.size;
    doc["min_separation"] = s.min_separation;
    doc["prefix"] = s.prefix;
    doc["attempts"] = s.attempts;
    doc["coordinates"] = "uniform in [0, size]^2, rounded to 0.001";
    doc["stream"] = "layout k: SplitMix64(derive_seed({seed, k}))";
    return doc.dump(2) + "\n";
}

std::vector<NamedLayout> load_candidate_dir(const std::filesystem::path& dir) {
    std::error_code ec;
    if (!std::filesystem::is_directory(dir, ec)) throw InputError(dir.string() + ": not a directory of layouts");
    std::vector<std::filesystem::path> files;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
        const auto& p = entry.path();
        if (p.extension() != ".json" || !entry.is_regular_file()) continue;
        if (p.filename() == "generation.json" || p.filename() == "selection.json") continue;
        files.push_back(p);
    }
    if (ec) throw InputError(dir.string() + ": cannot list: " + ec.message());
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(dir.string() + ": no candidate *.json layout files");
    std::vector<NamedLayout> out;
    for (const auto& f : files) out.push_back({f.stem().string(), load_layout(f)});
    return out;
}

std::string selection_record(const std::vector<CandidateEvaluation>& evaluations, const Selection& selection,
                             const SelectionSettings& settings, const DecisionTreeOptions& options,
                             const std::optional<std::string>& generation_json) {
    ojson doc;
    doc["tool"] = "hrc layouts select";
    if (generation_json) {
        try {
            doc["generation"] = ojson::parse(*generation_json);
        } catch (const ojson::parse_error& e) {
            // Not the library's text: it echoes the bytes read, binary ones too.
            throw InputError("generation.json: not valid JSON (at byte " + std::to_string(e.byte) + ")");
        } catch (const ojson::exception&) {
            throw InputError("generation.json: not valid JSON (a number out of range)");
        }
    } else {
        doc["generation"] = nullptr;
    }
    ojson& sel = doc["settings"];
    sel["high"] = settings.high;
    sel["low"] = settings.low;
    sel["keep_high"] = settings.keep_high;
    sel["keep_low"] = settings.keep_low;
    sel["robots"] = {"reactive", "bayesian"};
    sel["human"] = "boltzmann";
    sel["beta_choice"] = options.beta_choice;
    sel["bezier_a"] = options.motion.a;
    sel["bezier_b"] = options.motion.b;
    sel["side_rule"] = "movement_side: bit 0 of SplitMix64 over the end points' coordinates (docs/layouts.md)";
    sel["dt"] = options.trial.dt;
    sel["time_limit"] = options.trial.time_limit;
    sel["allocator"] = "search";
    sel["inference"] = {{"beta", options.inference.beta},
                        {"gamma", options.inference.gamma},
                        {"utility", options.inference.utility},
                        {"cost", options.inference.cost},
                        {"headings", options.inference.headings}};
    sel["rank"] = "(leaves faster than the expected time + half the tied leaves, within tie) / leaves";
    sel["tie"] = options.tie;
    sel["ratio"] = "rank(bayesian) / rank(reactive)";

    auto ratio_json = [](const CandidateEvaluation& e) { return e.ratio ? ojson(*e.ratio) : ojson(nullptr); };
    doc["high_available"] = selection.high_available;
    doc["low_available"] = selection.low_available;
    ojson selected = ojson::array();
    std::vector<const char*> group(evaluations.size(), nullptr);
    for (const SelectedLayout& s : selection.selected) {
        const CandidateEvaluation& e = evaluations[s.candidate];
        group[s.candidate] = s.high ? "high" : "low";
        ojson item;
        item["layout"] = e.name;
        item["group"] = group[s.candidate];
        item["ratio"] = ratio_json(e);
        item["rank_reactive"] = e.reactive.rank;
        item["rank_bayesian"] = e.bayesian.rank;
        item["expected_reactive"] = e.reactive.expected_time;
        item["expected_bayesian"] = e.bayesian.expected_time;
        selected.push_back(std::move(item));
    }
    doc["selected"] = std::move(selected);

    auto tree_json = [](const DecisionTreeStats& t, std::size_t leaves) {
        ojson j;
        j["expected_time"] = t.expected_time;
        j["rank"] = t.rank;
        j["leaves"] = leaves;
        j["decision_points"] = t.decision_points;
        j["min_time"] = t.min_time;
        j["max_time"] = t.max_time;
        j["probability_sum"] = t.probability_sum;
        return j;
    };
    ojson candidates = ojson::array();
    for (std::size_t i = 0; i < evaluations.size(); ++i) {
        const CandidateEvaluation& e = evaluations[i];
        ojson c;
        c["layout"] = e.name;
        c["tasks"] = e.tasks;
        c["single"] = e.single;
        c["reactive"] = tree_json(e.reactive, e.reactive.leaf_count);
        c["bayesian"] = tree_json(e.bayesian, e.bayesian.leaf_count);
        c["ratio"] = ratio_json(e);
        c["selected"] = group[i] ? ojson(group[i]) : ojson(nullptr);
        candidates.push_back(std::move(c));
    }
    doc["candidates"] = std::move(candidates);
    return doc.dump(2) + "\n";
}

}  // namespace hrc
