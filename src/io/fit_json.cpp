// The choice-model fits as JSON (hrc/io/fit_json.hpp).

#include "hrc/io/fit_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

/// JSON has no infinity: +inf is the string "inf", NaN (no value) is null.
ojson json_number(double v) {
    if (std::isnan(v)) return nullptr;
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return v;
}
ojson json_number(const std::optional<double>& v) { return v ? json_number(*v) : nullptr; }

/// An estimate as three keys: NAME, NAME_se and NAME_bound.
void add_estimate(ojson& j, const std::string& name, const Estimate& e) {
    j[name] = json_number(e.value);
    j[name + "_se"] = json_number(e.se);
    j[name + "_bound"] = to_string(e.bound);
}

ojson to_json(const FitResult& r) {
    ojson j;
    j["model"] = to_string(r.model);
    add_estimate(j, "beta", r.beta);
    add_estimate(j, "lambda", r.lambda);
    j["log_likelihood"] = json_number(r.log_likelihood);
    j["aic"] = json_number(r.aic);
    j["decisions"] = r.decisions;
    j["skipped"] = r.skipped;
    j["parameters"] = r.parameters;
    j["converged"] = r.converged;
    j["iterations"] = r.iterations;
    // Participant-clustered standard errors (docs/fitting.md).
    j["participants"] = r.participants;
    j["beta_se_clustered"] = json_number(r.beta_se_clustered);
    j["lambda_se_clustered"] = json_number(r.lambda_se_clustered);
    return j;
}

ojson to_json(const RandomEffectsResult& r) {
    ojson j;
    j["model"] = to_string(r.model);
    add_estimate(j, "beta_median", r.beta_median);
    add_estimate(j, "beta_spread", r.beta_spread);
    add_estimate(j, "lambda", r.lambda);
    add_estimate(j, "avoiders", r.avoiders);
    j["log_likelihood"] = json_number(r.log_likelihood);
    j["aic"] = json_number(r.aic);
    j["participants"] = r.participants;
    j["decisions"] = r.decisions;
    j["skipped"] = r.skipped;
    j["parameters"] = r.parameters;
    j["quadrature_nodes"] = r.quadrature_nodes;
    j["converged"] = r.converged;
    j["iterations"] = r.iterations;
    return j;
}

void add_lr_test(ojson& j, const std::optional<LikelihoodRatioTest>& lr, const char* key = "lr_test") {
    if (!lr) return;
    j[key]["statistic"] = json_number(lr->statistic);
    j[key]["p_value"] = json_number(lr->p_value);
    j[key]["null_distribution"] = "0.5 chi2_0 + 0.5 chi2_1";
}

/// `j` (which holds the leading key) with the report's keys after it, as one line.
std::string dump(ojson j, const FitReport& f) {
    j["records"] = f.records;
    j["models"] = ojson::array();
    for (const auto& m : f.models) j["models"].push_back(to_json(m));
    add_lr_test(j, f.lr);
    return j.dump();
}

}  // namespace

std::string fit_json(const FitReport& report, std::string_view choices) {
    ojson j;
    j["choices"] = choices;
    return dump(std::move(j), report);
}

std::string participant_fit_json(const FitReport& report, int participant) {
    ojson j;
    j["participant"] = participant;
    return dump(std::move(j), report);
}

std::string calibration_json(const CalibrationResult& r, const PilotDesign& pilot, const CalibrationOptions& options,
                             int layouts) {
    ojson j;
    j["pilot_robot"] = pilot.robot ? std::string(to_string(*pilot.robot)) : std::string("all");
    j["participants"] = pilot.settings.participants;
    j["layouts"] = layouts;
    j["trials"] = r.trials;
    j["human"] = to_string(pilot.settings.human.kind);
    j["beta_choice_spread"] = json_number(pilot.settings.spread.beta_choice);
    j["avoiders"] = json_number(pilot.settings.spread.avoiders);
    j["seed"] = pilot.settings.seed;
    j["target"] = json_number(options.target);
    j["median"] = json_number(r.median);
    j["median_se"] = json_number(r.median_se);
    j["estimate"] = json_number(r.fit.beta.value);
    j["estimate_se"] = json_number(r.fit.beta.se);
    j["estimate_se_clustered"] = json_number(r.fit.beta_se_clustered);
    j["decisions"] = r.fit.decisions;
    j["slope"] = json_number(r.slope);
    j["evaluations"] = ojson::array();
    for (const CalibrationPoint& p : r.evaluations)
        j["evaluations"].push_back({{"median", json_number(p.median)}, {"estimate", json_number(p.estimate)}});
    return j.dump();
}

std::string population_fit_json(const PopulationFitReport& report, std::string_view choices) {
    ojson j;
    j["choices"] = choices;
    j["records"] = report.records;
    j["random_effects"] = true;
    j["models"] = ojson::array();
    for (const auto& m : report.models) j["models"].push_back(to_json(m));
    add_lr_test(j, report.lr);
    add_lr_test(j, report.lr_mixture, "lr_test_mixture");
    return j.dump();
}

}  // namespace hrc
