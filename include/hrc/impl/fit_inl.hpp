#pragma once
// Maximum-likelihood fit of the human's choice model (docs/fitting.md,
// docs/model.md §3).
//
// Both models are multinomial logits: decision i picks g in R_i with
// P(g) = exp(u_g) / sum exp(u_g'), u_g = -beta d_g - mu a_g, where a_g = 1 for
// the robot's visible one-agent target and mu = beta * lambda (the blind
// model has mu = 0). In (beta, mu) the log-likelihood is concave (a linear
// function minus a log-sum-exp of linear functions), so Newton's method with a
// line search and the box beta, mu >= 0 finds the global maximum, and the
// boundaries are decided exactly: lambda = +inf exactly when no decision chose
// the visible target while it could have been avoided (then log L rises
// strictly with mu to the log-likelihood of the data with that target
// removed), and 0 when the maximum over mu >= 0 sits at mu = 0.

#include "hrc/fit.hpp"

#include "hrc/error.hpp"
#include "hrc/text.hpp"

#include <algorithm>
#include <cmath>
#include <map>

namespace hrc {
namespace detail {

inline constexpr double fit_inf = std::numeric_limits<double>::infinity();
inline constexpr double fit_nan = std::numeric_limits<double>::quiet_NaN();

// Appended piece by piece: "..." + std::string(s) trips GCC 12's -Wrestrict
// false positive (GCC bug 105329) once the function has external linkage.
HRC_INLINE std::string fit_quote(std::string_view s) {
    std::string out = "\"";
    out += s;
    out += '"';
    return out;
}

/// The log-likelihood and its derivatives in (beta, mu).
struct FitEval {
    double f = 0;
    double g[2] = {0, 0};              // gradient
    double h[2][2] = {{0, 0}, {0, 0}};  // Hessian (negative semidefinite)
};

/// Adds one decision's log P(chosen) and, with `derivatives`, its gradient and
/// Hessian in (beta, mu) to `e`. `p` is scratch space.
/// `exclude`: the visible target has probability 0 (mu = +inf; `mu` is unused).
inline void fit_add_decision(FitEval& e, std::vector<double>& p, const Decision& d, double beta, double mu,
                             bool exclude, bool derivatives) {
    const std::size_t n = d.distance.size();
    const auto vis = static_cast<std::size_t>(d.visible);  // huge for -1: never equal to an index
    if (exclude && d.chosen == d.visible) {
        e.f = -fit_inf;
        return;
    }
    const auto utility = [&](std::size_t i) { return -beta * d.distance[i] - (i == vis ? mu : 0.0); };
    double umax = -fit_inf;
    for (std::size_t i = 0; i < n; ++i)
        if (!(exclude && i == vis)) umax = std::max(umax, utility(i));
    p.assign(n, 0.0);
    double z = 0;
    for (std::size_t i = 0; i < n; ++i) {
        if (exclude && i == vis) continue;
        p[i] = std::exp(utility(i) - umax);
        z += p[i];
    }
    const auto c = static_cast<std::size_t>(d.chosen);
    e.f += utility(c) - umax - std::log(z);
    if (!derivatives) return;
    // Features x_g = (-d_g, -a_g): gradient x_c - E[x], Hessian -Cov[x],
    // the covariance centred in a second pass for accuracy.
    double mean_d = 0, mean_a = 0;
    for (std::size_t i = 0; i < n; ++i) {
        p[i] /= z;
        mean_d += p[i] * d.distance[i];
    }
    if (!exclude && d.visible >= 0) mean_a = p[vis];
    double var_d = 0, cov_da = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const double dd = d.distance[i] - mean_d;
        var_d += p[i] * dd * dd;
        if (!exclude && i == vis) cov_da += p[i] * dd;
    }
    const double var_a = mean_a * (1 - mean_a);
    e.g[0] += mean_d - d.distance[c];
    e.g[1] += mean_a - (c == vis && !exclude ? 1.0 : 0.0);
    e.h[0][0] -= var_d;
    e.h[0][1] -= cov_da;  // Cov(-d, -a) = Cov(d, a) = E[a (d - mean_d)]
    e.h[1][1] -= var_a;
}

/// The log-likelihood of all decisions and its derivatives in (beta, mu).
HRC_INLINE FitEval fit_evaluate(const ChoiceData& data, double beta, double mu, bool exclude, bool derivatives = true) {
    FitEval e;
    std::vector<double> p;
    for (const Decision& d : data.decisions) fit_add_decision(e, p, d, beta, mu, exclude, derivatives);
    e.h[1][0] = e.h[0][1];
    return e;
}

struct OneD {
    double beta = fit_nan;
    Bound bound = Bound::interior;
    double f = 0;
    double h = 0;  // d2 log L / d beta2 at beta
    bool converged = false;
    int iterations = 0;
};

/// Whether beta matters: some decision offers allowed tasks at different distances.
HRC_INLINE bool distances_vary(const ChoiceData& data, bool exclude) {
    for (const Decision& d : data.decisions) {
        double lo = fit_inf, hi = -fit_inf;
        for (std::size_t i = 0; i < d.distance.size(); ++i) {
            if (exclude && static_cast<int>(i) == d.visible) continue;
            lo = std::min(lo, d.distance[i]);
            hi = std::max(hi, d.distance[i]);
        }
        if (lo < hi) return true;
    }
    return false;
}

/// beta alone, mu fixed (0 or excluded), on [0, +inf]. log L is concave in
/// beta, so its derivative falls: a bracketed, safeguarded Newton on it.
HRC_INLINE OneD fit_beta(const ChoiceData& data, double mu, bool exclude, const FitOptions& options) {
    OneD r;
    if (!distances_vary(data, exclude)) {
        // log L does not depend on beta (no decision, or only ties).
        r.bound = Bound::not_identified;
        r.f = fit_evaluate(data, 0, mu, exclude, false).f;
        r.converged = true;
        return r;
    }
    // +inf: every decision chose a nearest allowed task; log L then rises to
    // the limit sum -log(number of nearest allowed tasks).
    bool all_nearest = true;
    double limit = 0;
    for (const Decision& d : data.decisions) {
        double best = fit_inf;
        for (std::size_t i = 0; i < d.distance.size(); ++i)
            if (!(exclude && static_cast<int>(i) == d.visible)) best = std::min(best, d.distance[i]);
        const double dc = d.distance[static_cast<std::size_t>(d.chosen)];
        if (dc > best) {
            all_nearest = false;
            break;
        }
        int ties = 0;
        for (std::size_t i = 0; i < d.distance.size(); ++i)
            if (!(exclude && static_cast<int>(i) == d.visible) && d.distance[i] == best) ++ties;
        limit -= std::log(static_cast<double>(ties));
    }
    if (all_nearest) {
        r.beta = fit_inf;
        r.bound = Bound::infinite;
        r.f = limit;
        r.converged = true;
        return r;
    }
    FitEval e = fit_evaluate(data, 0, mu, exclude);
    if (e.g[0] <= 0) {
        r.beta = 0;
        r.bound = Bound::zero;
        r.f = e.f;
        r.h = e.h[0][0];
        r.converged = true;
        return r;
    }
    double lo = 0, hi = 1;
    for (;;) {
        e = fit_evaluate(data, hi, mu, exclude);
        if (e.g[0] <= 0 || hi > 1e300) break;
        lo = hi;
        hi *= 2;  // ends: some decision chose a farther task, so the derivative turns negative
    }
    double x = hi;
    for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
        if (e.g[0] > 0) lo = x; else hi = x;
        const double newton = e.h[0][0] < 0 ? e.g[0] / -e.h[0][0] : fit_inf;
        if (std::abs(newton) <= options.tolerance * (1 + x) ||
            hi - lo <= 4 * std::numeric_limits<double>::epsilon() * hi) {
            r.converged = true;
            break;
        }
        double next = e.h[0][0] < 0 ? x - e.g[0] / e.h[0][0] : fit_nan;
        if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
        x = next;
        e = fit_evaluate(data, x, mu, exclude);
    }
    r.beta = x;
    r.f = e.f;
    r.h = e.h[0][0];
    return r;
}

struct TwoD {
    double beta = fit_nan, mu = fit_nan;
    FitEval e;
    bool converged = false;
    bool diverged = false;  // beta ran off to +inf
    int iterations = 0;
};

/// The largest spread of distances within a decision [units]: a step (db, dm)
/// changes every utility difference of every decision by at most
/// |db| spread + |dm|.
HRC_INLINE double distance_spread(const ChoiceData& data) {
    double spread = 0;
    for (const Decision& d : data.decisions) {
        const auto [lo, hi] = std::minmax_element(d.distance.begin(), d.distance.end());
        spread = std::max(spread, *hi - *lo);
    }
    return spread;
}

/// (beta, mu) on the box [0, inf)^2: projected Newton with an active set and
/// an Armijo line search. Called only when mu's maximiser is finite.
HRC_INLINE TwoD fit_both(const ChoiceData& data, double beta0, const FitOptions& options) {
    TwoD r;
    double x[2] = {beta0, beta0};
    constexpr double beta_cap = 1e12;  // [1/units]: beyond this the choices are deterministic in distance
    const double spread = distance_spread(data);
    for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
        r.e = fit_evaluate(data, x[0], x[1], false);
        const FitEval& e = r.e;
        const bool free[2] = {x[0] > 0 || e.g[0] > 0, x[1] > 0 || e.g[1] > 0};
        double p[2] = {0, 0};
        bool newton = true;  // p is the Newton step of the free coordinates (not a gradient step)
        const double a = -e.h[0][0], b = -e.h[0][1], c = -e.h[1][1];
        if (free[0] && free[1]) {
            const double det = a * c - b * b;
            if (a > 0 && det > 0) {
                p[0] = (c * e.g[0] - b * e.g[1]) / det;
                p[1] = (a * e.g[1] - b * e.g[0]) / det;
            } else {
                // Singular curvature (say beta without effect): each
                // coordinate's own Newton step, or its gradient.
                p[0] = a > 0 ? e.g[0] / a : e.g[0];
                p[1] = c > 0 ? e.g[1] / c : e.g[1];
                newton = false;
            }
        } else {
            for (int i = 0; i < 2; ++i) {
                if (!free[i]) continue;
                const double hi = i == 0 ? a : c;
                p[i] = hi > 0 ? e.g[i] / hi : e.g[i];
                newton = newton && hi > 0;
            }
        }
        const double decrement = e.g[0] * p[0] + e.g[1] * p[1];
        if (std::abs(p[0]) <= options.tolerance * (1 + x[0]) && std::abs(p[1]) <= options.tolerance * (1 + x[1])) {
            r.converged = true;
            break;
        }
        // docs/fitting.md "Convergence": along a full Newton step that stays
        // in the box and changes no utility difference by more than
        // r = |p_beta| spread + |p_mu| <= 1, log L rises by at least
        // (1 - (e^r - 1 - r) / r^2) >= 0.28 times the decrement (its third
        // derivative is at most r times its second), so the Armijo test would
        // pass: it is skipped. Near the maximum it could not be decided
        // anyway: the gain falls below the rounding of log L, and a line
        // search there accepts or rejects by noise and stalls.
        const bool proven = newton && x[0] + p[0] >= 0 && x[1] + p[1] >= 0 &&
                            std::abs(p[0]) * spread + std::abs(p[1]) <= 1;
        double step = 1;
        bool accepted = false;
        double next[2] = {x[0], x[1]};
        for (int k = 0; k < 60; ++k, step *= 0.5) {
            next[0] = std::max(0.0, x[0] + step * p[0]);
            next[1] = std::max(0.0, x[1] + step * p[1]);
            const double gain = e.g[0] * (next[0] - x[0]) + e.g[1] * (next[1] - x[1]);
            if (proven || fit_evaluate(data, next[0], next[1], false, false).f >= e.f + 1e-4 * gain) {
                accepted = true;
                break;
            }
        }
        if (!accepted) {
            // No ascent left at double precision: x is the maximiser to rounding.
            r.converged = decrement < 1e-6;
            break;
        }
        x[0] = next[0];
        x[1] = next[1];
        if (x[0] > beta_cap) {
            r.diverged = true;
            break;
        }
    }
    r.beta = x[0];
    r.mu = x[1];
    r.e = fit_evaluate(data, x[0], x[1], false);
    return r;
}

HRC_INLINE std::optional<double> se_of(double information) {
    if (!(information > 0) || !std::isfinite(information)) return std::nullopt;
    return 1 / std::sqrt(information);
}

HRC_INLINE void check_choice_params(const ChoiceParams& params) {
    if (!(params.beta >= 0) || std::isinf(params.beta))
        throw ParameterError("beta_choice " + number(params.beta) + " must be finite and >= 0");
    if (!(params.lambda >= 0))
        throw ParameterError("lambda " + number(params.lambda) + " must be >= 0 (+inf allowed)");
}

}  // namespace detail

HRC_INLINE std::string_view to_string(ChoiceModel model) {
    return model == ChoiceModel::blind ? "blind" : "sees-robot";
}

HRC_INLINE ChoiceModel parse_choice_model(std::string_view text) {
    if (text == "blind") return ChoiceModel::blind;
    if (text == "sees-robot") return ChoiceModel::sees_robot;
    throw ParameterError("unknown choice model " + detail::fit_quote(text) + " (expected blind or sees-robot)");
}

HRC_INLINE std::string_view to_string(Bound bound) {
    switch (bound) {
        case Bound::interior: return "interior";
        case Bound::zero: return "zero";
        case Bound::infinite: return "infinite";
        case Bound::not_identified: return "not identified";
        case Bound::fixed: return "fixed";
    }
    return "?";
}

HRC_INLINE ChoiceData prepare_choices(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                           const std::string& source_name) {
    std::map<std::string, const Layout*, std::less<>> by_name;
    std::string names;
    for (const Layout& layout : layouts) {
        if (!by_name.emplace(layout.name, &layout).second)
            throw InputError(source_name + ": two layouts are named " + detail::fit_quote(layout.name));
        names += (names.empty() ? "" : ", ") + layout.name;
    }
    ChoiceData data;
    for (const ChoiceRecord& r : records) {
        const auto fail = [&](int column, const std::string& what) {
            return InputError(source_name + ":" + std::to_string(r.line) + ": column " + std::to_string(column + 1) +
                              " (" + choices_columns[column] + "): " + what);
        };
        const auto it = by_name.find(r.layout);
        if (it == by_name.end())
            throw fail(3, detail::fit_quote(r.layout) + " is not one of the layouts (" +
                              (names.size() > 300 ? names.substr(0, 300) + ", ..." : names) + ")");
        const Layout& layout = *it->second;
        if (r.remaining.empty()) throw fail(9, "is empty");
        const auto task_of = [&](const std::string& id, int column) {
            const TaskIndex k = find_task(layout, id);
            if (k < 0)
                throw fail(column,
                           "task " + detail::fit_quote(id) + " is not in layout " + detail::fit_quote(layout.name));
            return k;
        };
        Decision d;
        d.chosen = -1;
        const TaskIndex target = r.robot_target.empty() ? -1 : task_of(r.robot_target, 10);
        for (std::size_t i = 0; i < r.remaining.size(); ++i) {
            const TaskIndex k = task_of(r.remaining[i], 9);
            const Task& task = layout.tasks[static_cast<std::size_t>(k)];
            d.distance.push_back((task.pos - r.human).norm());
            if (r.remaining[i] == r.chosen) d.chosen = static_cast<int>(i);
            // docs/model.md §3: only a one-agent target the human can see is avoided.
            if (r.robot_target_visible && k == target && !is_joint(task)) d.visible = static_cast<int>(i);
        }
        if (d.chosen < 0) throw fail(12, detail::fit_quote(r.chosen) + " is not one of the remaining tasks");
        if (d.distance.size() < 2) {
            ++data.skipped;
            continue;
        }
        data.decisions.push_back(std::move(d));
    }
    return data;
}

HRC_INLINE std::vector<double> choice_probabilities(const Decision& decision, ChoiceModel model,
                                                    const ChoiceParams& params) {
    detail::check_choice_params(params);
    const std::size_t n = decision.distance.size();
    // docs/model.md §3: when the robot's visible target is the only task left, the human takes it.
    const bool sees = model == ChoiceModel::sees_robot && decision.visible >= 0 && n > 1;
    const bool exclude = sees && std::isinf(params.lambda);
    const auto vis = static_cast<std::size_t>(decision.visible);
    std::vector<double> p(n, 0.0);
    double umax = -detail::fit_inf;
    const auto utility = [&](std::size_t i) {
        return -params.beta * (decision.distance[i] + (sees && !exclude && i == vis ? params.lambda : 0.0));
    };
    for (std::size_t i = 0; i < n; ++i)
        if (!(exclude && i == vis)) umax = std::max(umax, utility(i));
    double z = 0;
    for (std::size_t i = 0; i < n; ++i)
        if (!(exclude && i == vis)) z += p[i] = std::exp(utility(i) - umax);
    for (double& q : p) q /= z;
    return p;
}

HRC_INLINE double choice_log_likelihood(const ChoiceData& data, ChoiceModel model, const ChoiceParams& params) {
    detail::check_choice_params(params);
    if (model == ChoiceModel::blind) return detail::fit_evaluate(data, params.beta, 0, false, false).f;
    if (std::isinf(params.lambda)) return detail::fit_evaluate(data, params.beta, 0, true, false).f;
    return detail::fit_evaluate(data, params.beta, params.beta * params.lambda, false, false).f;
}

HRC_INLINE FitResult fit_choice_model(const ChoiceData& data, ChoiceModel model, const FitOptions& options) {
    FitResult r;
    r.model = model;
    r.decisions = static_cast<int>(data.decisions.size());
    r.skipped = data.skipped;
    r.parameters = model == ChoiceModel::blind ? 1 : 2;
    const auto finish = [&](const detail::OneD& b) {
        r.beta.value = b.beta;
        r.beta.bound = b.bound;
        if (b.bound == Bound::interior) r.beta.se = detail::se_of(-b.h);
        r.log_likelihood = b.f;
        r.converged = b.converged;
        r.iterations = b.iterations;
    };
    if (model == ChoiceModel::blind || data.decisions.empty()) {
        finish(detail::fit_beta(data, 0, false, options));
        r.lambda = model == ChoiceModel::blind ? Estimate{0, std::nullopt, Bound::fixed}
                                               : Estimate{detail::fit_nan, std::nullopt, Bound::not_identified};
        r.aic = 2 * r.parameters - 2 * r.log_likelihood;
        return r;
    }
    int with_visible = 0, chose_visible = 0;
    for (const Decision& d : data.decisions) {
        if (d.visible < 0) continue;
        ++with_visible;
        if (d.chosen == d.visible) ++chose_visible;
    }
    if (with_visible == 0) {
        // No decision had a visible one-agent target to avoid: log L does not depend on lambda.
        finish(detail::fit_beta(data, 0, false, options));
        r.lambda = {detail::fit_nan, std::nullopt, Bound::not_identified};
    } else if (chose_visible == 0) {
        // log L rises strictly with lambda (the visible target always has
        // probability > 0 at finite lambda and was never chosen): the MLE is
        // +inf, and the likelihood there is that of the data without it.
        finish(detail::fit_beta(data, 0, true, options));
        r.lambda = {detail::fit_inf, std::nullopt, Bound::infinite};
    } else {
        const detail::OneD blind = detail::fit_beta(data, 0, false, options);
        if (blind.bound == Bound::infinite) {
            // Every decision chose a nearest task, the visible target among
            // them at times: log L rises toward beta = inf with lambda = 0
            // (with lambda > 0 those choices would lose probability). Up to
            // exact ties in distance, which a penalty could break, this is
            // the supremum.
            r.beta = {detail::fit_inf, std::nullopt, Bound::infinite};
            r.lambda = {0, std::nullopt, Bound::zero};
            r.log_likelihood = blind.f;
            r.converged = true;
            r.aic = 2 * r.parameters - 2 * r.log_likelihood;
            return r;
        }
        // At mu = 0 the sees-robot model is the blind one (every utility is
        // -beta d), so the maximum on that face is the blind fit; log L being
        // concave in (beta, mu), that point is the maximum over the whole box
        // exactly when log L does not rise with mu there. Then the sees-robot
        // fit is the blind fit, to the last digit.
        const auto blind_at_zero = [&] {
            finish(blind);
            r.lambda = {0, std::nullopt, Bound::zero};
            r.aic = 2 * r.parameters - 2 * r.log_likelihood;
            return r;
        };
        if (blind.bound == Bound::interior && detail::fit_evaluate(data, blind.beta, 0, false).g[1] <= 0)
            return blind_at_zero();
        const double beta0 = blind.bound == Bound::interior ? blind.beta : 1.0;
        const detail::TwoD t = detail::fit_both(data, beta0, options);
        if (t.mu == 0 && t.beta > 0 && !t.diverged && blind.bound == Bound::interior) return blind_at_zero();
        r.log_likelihood = t.e.f;
        r.converged = t.converged;
        r.iterations = t.iterations;
        if (!detail::distances_vary(data, false)) {
            // Only ties: beta has no effect, so neither it nor lambda = mu / beta is identified.
            r.beta = {detail::fit_nan, std::nullopt, Bound::not_identified};
            r.lambda = {detail::fit_nan, std::nullopt, Bound::not_identified};
        } else if (t.diverged) {
            r.beta = {detail::fit_inf, std::nullopt, Bound::infinite};
            r.lambda = {0, std::nullopt, Bound::zero};  // mu finite, beta -> inf: lambda = mu / beta -> 0
        } else if (t.beta == 0) {
            r.beta = {0, std::nullopt, Bound::zero};
            r.lambda = t.mu > 0 ? Estimate{detail::fit_inf, std::nullopt, Bound::infinite}
                                : Estimate{detail::fit_nan, std::nullopt, Bound::not_identified};
        } else if (t.mu == 0) {
            r.beta = {t.beta, detail::se_of(-t.e.h[0][0]), Bound::interior};
            r.lambda = {0, std::nullopt, Bound::zero};
        } else {
            // Observed information in (beta, mu), inverted, then the delta
            // method to (beta, lambda = mu / beta); at a stationary point this
            // equals inverting the Hessian taken in (beta, lambda) directly.
            const double a = -t.e.h[0][0], b = -t.e.h[0][1], c = -t.e.h[1][1];
            const double det = a * c - b * b;
            r.beta.value = t.beta;
            r.lambda.value = t.mu / t.beta;
            if (a > 0 && det > 0) {
                const double v_bb = c / det, v_bm = -b / det, v_mm = a / det;
                const double j = -t.mu / (t.beta * t.beta), k = 1 / t.beta;  // d lambda / d beta, d lambda / d mu
                const double v_ll = j * j * v_bb + 2 * j * k * v_bm + k * k * v_mm;
                r.beta.se = std::sqrt(v_bb);
                r.lambda.se = std::sqrt(v_ll);
                r.covariance = j * v_bb + k * v_bm;
            }
        }
    }
    r.aic = 2 * r.parameters - 2 * r.log_likelihood;
    return r;
}

HRC_INLINE LikelihoodRatioTest likelihood_ratio_test(const FitResult& blind, const FitResult& sees) {
    if (blind.model != ChoiceModel::blind || sees.model != ChoiceModel::sees_robot)
        throw ParameterError("likelihood_ratio_test: needs a blind fit and a sees-robot fit, in that order");
    if (blind.decisions != sees.decisions)
        throw ParameterError("likelihood_ratio_test: the fits used " + std::to_string(blind.decisions) + " and " +
                             std::to_string(sees.decisions) + " decisions; they must be of the same data");
    LikelihoodRatioTest t;
    // The sees-robot model contains the blind one (lambda = 0), so the
    // statistic is >= 0 up to the optimiser's rounding, which is clamped.
    t.statistic = std::max(0.0, 2 * (sees.log_likelihood - blind.log_likelihood));
    t.p_value = t.statistic > 0 ? 0.5 * std::erfc(std::sqrt(t.statistic / 2)) : 1.0;
    return t;
}

}  // namespace hrc
