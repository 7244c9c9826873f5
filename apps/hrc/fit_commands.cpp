// `hrc fit`: the human's choice model fitted to a choices CSV (docs/fitting.md).
// Thin: parse, call the library, print.

#include "cli_support.hpp"
#include "commands.hpp"

#include "hrc/error.hpp"
#include "hrc/experiment.hpp"
#include "hrc/fit.hpp"
#include "hrc/io/choices.hpp"
#include "hrc/io/fit_json.hpp"
#include "hrc/io/trajectory_csv.hpp"

#include <cmath>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace hrc::cli {
namespace {

struct FitArgs {
    std::string choices;
    std::string model = "both";
    std::string layouts;
    std::string by;
    std::string format = "json";
    bool random_effects = false;
    RandomEffectsOptions population;
};

/// CSV text of a number: empty for none, inf for +inf.
std::string text(double v) {
    if (std::isnan(v)) return "";
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return format_number(v);
}
std::string text(const std::optional<double>& v) { return v ? text(*v) : ""; }

constexpr const char* csv_header =
    "participant,model,decisions,skipped,beta,beta_se,beta_bound,lambda,lambda_se,lambda_bound,log_likelihood,aic,"
    "converged,lr_statistic,lr_p_value,beta_se_clustered,lambda_se_clustered";

void write_csv(std::ostream& out, const std::string& participant, const FitReport& f) {
    for (const auto& m : f.models) {
        const bool lr = f.lr && m.model == ChoiceModel::sees_robot;
        out << participant << ',' << to_string(m.model) << ',' << m.decisions << ',' << m.skipped << ','
            << text(m.beta.value) << ',' << text(m.beta.se) << ',' << to_string(m.beta.bound) << ','
            << text(m.lambda.value) << ',' << text(m.lambda.se) << ',' << to_string(m.lambda.bound) << ','
            << text(m.log_likelihood) << ',' << text(m.aic) << ',' << (m.converged ? 1 : 0) << ','
            << (lr ? text(f.lr->statistic) : "") << ',' << (lr ? text(f.lr->p_value) : "") << ','
            << text(m.beta_se_clustered) << ',' << text(m.lambda_se_clustered) << '\n';
    }
}

// --random-effects: the population model (docs/fitting.md "Participants who differ").

void write_population(const PopulationFitReport& report, const std::string& source, const FitArgs& a) {
    const std::vector<RandomEffectsResult>& models = report.models;
    if (a.format == "csv") {
        std::cout << "model,participants,decisions,skipped,beta_median,beta_median_se,beta_median_bound,beta_spread,"
                     "beta_spread_se,beta_spread_bound,lambda,lambda_se,lambda_bound,log_likelihood,aic,converged,"
                     "lr_statistic,lr_p_value,avoiders,avoiders_se,avoiders_bound\n";
        for (const auto& m : models) {
            const std::optional<LikelihoodRatioTest>& lr =
                m.model == ChoiceModel::sees_robot ? report.lr : report.lr_mixture;
            const bool test = lr && m.model != ChoiceModel::blind;
            std::cout << to_string(m.model) << ',' << m.participants << ',' << m.decisions << ',' << m.skipped << ','
                      << text(m.beta_median.value) << ',' << text(m.beta_median.se) << ','
                      << to_string(m.beta_median.bound) << ',' << text(m.beta_spread.value) << ','
                      << text(m.beta_spread.se) << ',' << to_string(m.beta_spread.bound) << ','
                      << text(m.lambda.value) << ',' << text(m.lambda.se) << ',' << to_string(m.lambda.bound) << ','
                      << text(m.log_likelihood) << ',' << text(m.aic) << ',' << (m.converged ? 1 : 0) << ','
                      << (test ? text(lr->statistic) : "") << ',' << (test ? text(lr->p_value) : "") << ','
                      << text(m.avoiders.value) << ',' << text(m.avoiders.se) << ',' << to_string(m.avoiders.bound)
                      << '\n';
        }
        return;
    }
    std::cout << population_fit_json(report, source) << '\n';
}

void fit(const FitArgs& a) {
    std::vector<ChoiceRecord> records;
    std::string source = a.choices;
    if (a.choices == "-") {
        source = "stdin";
        records = read_choices(std::cin, source);
        if (records.empty()) throw InputError(source + ": no decisions after the header");
    } else {
        records = read_choices_file(a.choices);
    }
    const std::vector<Layout> layouts =
        load_choice_layouts(a.layouts.empty() ? default_stimuli("fit") : std::filesystem::path(a.layouts));

    const std::vector<ChoiceModel> models = parse_choice_models(a.model);
    if (a.random_effects)
        return write_population(fit_population(records, layouts, source, models, a.population), source, a);
    if (a.model == "mixture" || a.model == "all")
        throw UsageError("--model " + a.model +
                         ": the mixture is a model of participants (each an avoider or a racer for all their "
                         "decisions); fit it with --random-effects");
    if (a.by.empty()) {
        const FitReport f = fit_choices(records, layouts, source, models);
        if (a.format == "csv") {
            std::cout << csv_header << '\n';
            write_csv(std::cout, "", f);
        } else {
            std::cout << fit_json(f, source) << '\n';
        }
        return;
    }
    // --by participant: each participant's decisions fitted on their own, in participant order.
    if (a.format == "csv") std::cout << csv_header << '\n';
    for (const auto& [participant, f] : fit_choices_by_participant(records, layouts, source, models)) {
        if (a.format == "csv") {
            write_csv(std::cout, std::to_string(participant), f);
        } else {
            std::cout << participant_fit_json(f, participant) << '\n';
        }
    }
}

}  // namespace

void register_fit(CLI::App& app) {
    auto args = std::make_shared<FitArgs>();
    CLI::App* cmd = app.add_subcommand("fit", "fit the human's choice model to a choices CSV (docs/fitting.md)");
    cmd->add_option("choices", args->choices, "choices CSV file (- for stdin)")->required();
    cmd->add_option("--model", args->model,
                    "choice model to fit: blind, sees-robot, both; with --random-effects also mixture (avoiders "
                    "and racers, docs/fitting.md) and all (the three)")
        ->check(CLI::IsMember({"blind", "sees-robot", "both", "mixture", "all"}))
        ->capture_default_str();
    cmd->add_option("--layouts", args->layouts, "folder of the layouts named in the file (default: the paper stimuli)");
    cmd->add_option("--by", args->by, "fit each participant separately (one JSON line or CSV rows each)")
        ->check(CLI::IsMember({"participant"}));
    cmd->add_option("--format", args->format, "json (JSON Lines with --by) or csv")
        ->check(CLI::IsMember({"json", "csv"}))
        ->capture_default_str();
    cmd->add_flag("--random-effects", args->random_effects,
                  "fit the population: each participant's beta log-normal (median, spread), by marginal likelihood")
        ->excludes("--by");
    cmd->add_option("--quadrature-nodes", args->population.quadrature_nodes,
                    "--random-effects: Gauss-Hermite nodes per participant (adaptive quadrature)")
        ->check(CLI::Range(1, 200))
        ->capture_default_str();
    cmd->callback([args] { fit(*args); });
}

}  // namespace hrc::cli
