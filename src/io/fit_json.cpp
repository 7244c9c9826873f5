// The choice-model fits as JSON (hrc/io/fit_json.hpp).

#include "hrc/io/fit_json.hpp"

#include <nlohmann/json.hpp>

#include <cmath>

namespace hrc {
namespace {

using ojson = nlohmann::ordered_json;

/// JSON has no infinity: +inf is the string "inf", NaN (no value) is null.
ojson number(double v) {
    if (std::isnan(v)) return nullptr;
    if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
    return v;
}
ojson number(const std::optional<double>& v) { return v ? number(*v) : nullptr; }

ojson to_json(const FitResult& r) {
    ojson j;
    j["model"] = to_string(r.model);
    j["beta"] = number(r.beta.value);
    j["beta_se"] = number(r.beta.se);
    j["beta_bound"] = to_string(r.beta.bound);
    j["lambda"] = number(r.lambda.value);
    j["lambda_se"] = number(r.lambda.se);
    j["lambda_bound"] = to_string(r.lambda.bound);
    j["log_likelihood"] = number(r.log_likelihood);
    j["aic"] = number(r.aic);
    j["decisions"] = r.decisions;
    j["skipped"] = r.skipped;
    j["parameters"] = r.parameters;
    j["converged"] = r.converged;
    j["iterations"] = r.iterations;
    return j;
}

/// `j` (which holds the leading key) with the report's keys after it, as one line.
std::string dump(ojson j, const FitReport& f) {
    j["records"] = f.records;
    j["models"] = ojson::array();
    for (const auto& m : f.models) j["models"].push_back(to_json(m));
    if (f.lr) {
        j["lr_test"]["statistic"] = number(f.lr->statistic);
        j["lr_test"]["p_value"] = number(f.lr->p_value);
        j["lr_test"]["null_distribution"] = "0.5 chi2_0 + 0.5 chi2_1";
    }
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

}  // namespace hrc
