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
#include "hrc/impl/util.hpp"
#include "hrc/text.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <array>
#include <atomic>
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

/// A caller's stop (FitOptions::stop, RandomEffectsOptions::stop), checked at each iteration.
HRC_INLINE void check_stop(const std::atomic<bool>* stop) {
    if (stop && stop->load(std::memory_order_relaxed)) throw Stopped("fit: stopped by its caller");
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
        check_stop(options.stop);
        e = fit_evaluate(data, hi, mu, exclude);
        if (e.g[0] <= 0 || hi > 1e300) break;
        lo = hi;
        hi *= 2;  // ends: some decision chose a farther task, so the derivative turns negative
    }
    double x = hi;
    for (r.iterations = 1; r.iterations <= options.max_iterations; ++r.iterations) {
        check_stop(options.stop);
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
        check_stop(options.stop);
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
            check_stop(options.stop);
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

/// The mixture is a model of participants: one decision has no likelihood under it.
HRC_INLINE void check_not_mixture(ChoiceModel model, const char* function) {
    if (model == ChoiceModel::mixture)
        throw ParameterError(std::string(function) +
                             ": the mixture is a model of participants (each an avoider or a racer for all their "
                             "decisions): fit it with fit_random_effects");
}

HRC_INLINE void check_choice_params(const ChoiceParams& params) {
    if (!(params.beta >= 0) || std::isinf(params.beta))
        throw ParameterError("beta_choice " + number(params.beta) + " must be finite and >= 0");
    if (!(params.lambda >= 0))
        throw ParameterError("lambda " + number(params.lambda) + " must be >= 0 (+inf allowed)");
}

// ---- The population (random-effects) model: docs/fitting.md "Participants who differ".

/// Gauss-Hermite nodes and weights for the integral of e^(-x^2) f(x):
/// Newton on the orthonormal Hermite recurrence (Golub and Welsch's nodes
/// without an eigensolver; Numerical Recipes' gauher), exact for polynomials
/// f of degree < 2n.
HRC_INLINE void gauss_hermite(int n, std::vector<double>& x, std::vector<double>& w) {
    x.assign(static_cast<std::size_t>(n), 0.0);
    w.assign(static_cast<std::size_t>(n), 0.0);
    const double pim4 = 0.7511255444649425;  // pi^(-1/4)
    const double nd = n;
    double z = 0;
    for (int i = 0; i < (n + 1) / 2; ++i) {
        if (i == 0) z = std::sqrt(2 * nd + 1) - 1.85575 * std::pow(2 * nd + 1, -0.16667);
        else if (i == 1) z -= 1.14 * std::pow(nd, 0.426) / z;
        else if (i == 2) z = 1.86 * z - 0.86 * x[0];
        else if (i == 3) z = 1.91 * z - 0.91 * x[1];
        else z = 2 * z - x[static_cast<std::size_t>(i - 2)];
        double pp = 0;
        for (int it = 0; it < 100; ++it) {
            double p1 = pim4, p2 = 0;
            for (int j = 0; j < n; ++j) {
                const double p3 = p2;
                p2 = p1;
                p1 = z * std::sqrt(2.0 / (j + 1)) * p2 - std::sqrt(static_cast<double>(j) / (j + 1)) * p3;
            }
            pp = std::sqrt(2 * nd) * p2;
            const double z1 = z;
            z = z1 - p1 / pp;
            if (std::abs(z - z1) <= 1e-15 * (1 + std::abs(z))) break;
        }
        x[static_cast<std::size_t>(i)] = z;
        x[static_cast<std::size_t>(n - 1 - i)] = -z;
        w[static_cast<std::size_t>(i)] = w[static_cast<std::size_t>(n - 1 - i)] = 2 / (pp * pp);
    }
}

/// How lambda enters a population fit.
enum class LambdaMode {
    none,     ///< mu = 0: the blind model, or sees-robot at lambda = 0 or without a visible target
    exclude,  ///< lambda = +inf: the visible target has probability 0
    free,     ///< mu = lambda beta_p, lambda a parameter
    mixture,  ///< a participant avoids (exclude) with probability q, else is blind (none); Theta::lambda holds q
};

/// One participant's log-likelihood at beta = e^t and its derivatives in t
/// and lambda.
struct PersonEval {
    double f = 0;
    double dt = 0, dtt = 0;  // d/dt, d2/dt2
    double dl = 0, dll = 0;  // d/dlambda, d2/dlambda2 (LambdaMode::free)
};

/// The mixture of an avoider's log-likelihood `a` and a blind one's `b` with
/// weights q and 1 - q: log(q e^a + (1 - q) e^b), its derivatives in q and,
/// from those of a and b, in t. q < 1 (a participant who chose a visible
/// target has a = -inf).
HRC_INLINE PersonEval mixture_combine(const PersonEval& a, const PersonEval& b, double q, bool derivatives) {
    PersonEval r;
    if (a.f == -fit_inf) {
        r.f = std::log1p(-q) + b.f;
        r.dl = -1 / (1 - q);
        r.dll = -r.dl * r.dl;
        r.dt = b.dt;
        r.dtt = b.dtt;
        return r;
    }
    const double top = std::max(a.f, b.f);
    r.f = top + std::log(q * std::exp(a.f - top) + (1 - q) * std::exp(b.f - top));
    const double ea = std::exp(a.f - r.f), eb = std::exp(b.f - r.f);
    r.dl = ea - eb;
    r.dll = -r.dl * r.dl;
    if (!derivatives) return r;
    // The posterior probabilities of the two kinds weight their derivatives.
    const double wa = q * ea, wb = (1 - q) * eb;
    r.dt = wa * a.dt + wb * b.dt;
    r.dtt = wa * (a.dtt + a.dt * a.dt) + wb * (b.dtt + b.dt * b.dt) - r.dt * r.dt;
    return r;
}

HRC_INLINE PersonEval person_evaluate(const std::vector<const Decision*>& person, double t, double lambda,
                                      LambdaMode mode, bool derivatives, std::vector<double>& scratch) {
    if (mode == LambdaMode::mixture)
        return mixture_combine(person_evaluate(person, t, 0, LambdaMode::exclude, derivatives, scratch),
                               person_evaluate(person, t, 0, LambdaMode::none, derivatives, scratch), lambda,
                               derivatives);
    const double beta = std::exp(t);
    const double lam = mode == LambdaMode::free ? lambda : 0.0;
    FitEval e;
    for (const Decision* d : person)
        fit_add_decision(e, scratch, *d, beta, beta * lam, mode == LambdaMode::exclude, derivatives);
    PersonEval r;
    r.f = e.f;
    if (!derivatives) return r;
    // l(t, lambda) = L(beta = e^t, mu = lambda e^t).
    r.dt = beta * (e.g[0] + lam * e.g[1]);
    r.dtt = r.dt + beta * beta * (e.h[0][0] + 2 * lam * e.h[0][1] + lam * lam * e.h[1][1]);
    r.dl = beta * e.g[1];
    r.dll = beta * beta * e.h[1][1];
    return r;
}

/// The decisions grouped by participant, in participant order.
HRC_INLINE std::vector<std::vector<const Decision*>> group_by_participant(const ChoiceData& data) {
    if (data.participant.size() != data.decisions.size())
        throw ParameterError("the population fit needs each decision's participant (ChoiceData::participant has " +
                             std::to_string(data.participant.size()) + " entries for " +
                             std::to_string(data.decisions.size()) + " decisions)");
    std::map<int, std::vector<const Decision*>> by;
    for (std::size_t i = 0; i < data.decisions.size(); ++i) by[data.participant[i]].push_back(&data.decisions[i]);
    std::vector<std::vector<const Decision*>> groups;
    for (auto& [p, ds] : by) groups.push_back(std::move(ds));
    return groups;
}

/// The population model's parameters: (m, s, lambda) = (ln median, spread, lambda).
struct Theta {
    double m = 0, s = 0, lambda = 0;
};

/// The adaptive quadrature of every participant: nodes t_pi on the scale of
/// ln beta, centred on participant p's posterior mode of ln beta_p under the
/// centring parameters and scaled by its curvature there (Liu and Pierce
/// 1994), with log weights; and each participant's log-likelihood (with its
/// lambda derivatives) at its nodes.
struct Quadrature {
    int nodes = 0;
    std::vector<double> t, log_w;   // [p * nodes + i]
    std::vector<double> f, dl, dll;  // log-likelihood at the nodes, at lambda
    double lambda = fit_nan;         // of f, dl, dll
    std::vector<double> fa, fb;      // LambdaMode::mixture: an avoider's and a blind one's, at the nodes
    std::vector<double> centre;      // per participant, the last centre (a start for the next)
};

/// Participant p's posterior mode of t = ln beta_p and the curvature there:
/// a bracketed, safeguarded Newton on d/dt [l_p(t) - (t - m)^2 / (2 s^2)].
HRC_INLINE std::pair<double, double> person_mode(const std::vector<const Decision*>& person, const Theta& th,
                                                 LambdaMode mode, double start, std::vector<double>& scratch) {
    const double prec = 1 / (th.s * th.s);
    double t = start, lo = -fit_inf, hi = fit_inf, curv = -prec;
    for (int it = 0; it < 100; ++it) {
        const PersonEval e = person_evaluate(person, t, th.lambda, mode, true, scratch);
        const double g = e.dt - (t - th.m) * prec;
        curv = e.dtt - prec;
        if (g > 0) lo = t; else hi = t;
        double step = curv < 0 ? -g / curv : (g > 0 ? th.s : -th.s);
        step = std::clamp(step, -3 * th.s - 1, 3 * th.s + 1);
        double next = t + step;
        if (!(next > lo && next < hi) && std::isfinite(lo) && std::isfinite(hi)) next = 0.5 * (lo + hi);
        if (std::abs(next - t) <= 1e-10 * (1 + std::abs(t)) || hi - lo <= 1e-12 * (1 + std::abs(t))) break;
        t = next;
    }
    return {t, curv < 0 ? 1 / std::sqrt(-curv) : th.s};
}

HRC_INLINE void quadrature_centre(Quadrature& q, const std::vector<std::vector<const Decision*>>& groups,
                                  const Theta& th, LambdaMode mode, int nodes) {
    std::vector<double> x, w, scratch;
    gauss_hermite(nodes, x, w);
    q.nodes = nodes;
    const std::size_t n = static_cast<std::size_t>(nodes);
    q.t.assign(groups.size() * n, 0.0);
    q.log_w.assign(groups.size() * n, 0.0);
    if (q.centre.size() != groups.size()) q.centre.assign(groups.size(), th.m);
    for (std::size_t p = 0; p < groups.size(); ++p) {
        const auto [c, tau] = person_mode(groups[p], th, mode, q.centre[p], scratch);
        q.centre[p] = c;
        // The integral over t of g(t) = sqrt(2) tau * integral over x of g(c + sqrt(2) tau x) e^(x^2) e^(-x^2).
        for (std::size_t i = 0; i < n; ++i) {
            q.t[p * n + i] = c + std::sqrt(2.0) * tau * x[i];
            q.log_w[p * n + i] = std::log(std::sqrt(2.0) * tau * w[i]) + x[i] * x[i];
        }
    }
    q.lambda = fit_nan;
    q.fa.clear();
    q.fb.clear();
}

/// Each participant's log-likelihood at its nodes, at lambda.
HRC_INLINE void quadrature_evaluate(Quadrature& q, const std::vector<std::vector<const Decision*>>& groups,
                                    double lambda, LambdaMode mode) {
    const std::size_t n = static_cast<std::size_t>(q.nodes);
    q.f.assign(q.t.size(), 0.0);
    q.dl.assign(q.t.size(), 0.0);
    q.dll.assign(q.t.size(), 0.0);
    std::vector<double> scratch;
    if (mode == LambdaMode::mixture) {
        // The two kinds' log-likelihoods do not depend on q: computed once per centring.
        if (q.fa.size() != q.t.size()) {
            q.fa.assign(q.t.size(), 0.0);
            q.fb.assign(q.t.size(), 0.0);
            for (std::size_t p = 0; p < groups.size(); ++p)
                for (std::size_t i = 0; i < n; ++i) {
                    q.fa[p * n + i] = person_evaluate(groups[p], q.t[p * n + i], 0, LambdaMode::exclude, false, scratch).f;
                    q.fb[p * n + i] = person_evaluate(groups[p], q.t[p * n + i], 0, LambdaMode::none, false, scratch).f;
                }
        }
        for (std::size_t k = 0; k < q.t.size(); ++k) {
            PersonEval a, b;
            a.f = q.fa[k];
            b.f = q.fb[k];
            const PersonEval e = mixture_combine(a, b, lambda, false);
            q.f[k] = e.f;
            q.dl[k] = e.dl;
            q.dll[k] = e.dll;
        }
        q.lambda = lambda;
        return;
    }
    for (std::size_t p = 0; p < groups.size(); ++p)
        for (std::size_t i = 0; i < n; ++i) {
            const PersonEval e =
                person_evaluate(groups[p], q.t[p * n + i], lambda, mode, mode == LambdaMode::free, scratch);
            q.f[p * n + i] = e.f;
            q.dl[p * n + i] = e.dl;
            q.dll[p * n + i] = e.dll;
        }
    q.lambda = lambda;
}

/// The marginal log-likelihood at theta with the quadrature's nodes, and its
/// gradient and Hessian in (m, s, lambda) (k = 2 without lambda): exact for the
/// quadrature sum, whose terms are smooth in theta.
struct MarginalEval {
    double f = 0;
    double g[3] = {0, 0, 0};
    double h[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
};

HRC_INLINE MarginalEval marginal_evaluate(const Quadrature& q, const Theta& th, bool free_lambda, bool derivatives) {
    MarginalEval r;
    const std::size_t n = static_cast<std::size_t>(q.nodes);
    const std::size_t people = q.t.size() / n;
    const int k = free_lambda ? 3 : 2;
    const double s = th.s, log_norm = -0.5 * std::log(2 * 3.141592653589793238462643383279502884) - std::log(s);
    std::vector<double> a(n);
    for (std::size_t p = 0; p < people; ++p) {
        double amax = -fit_inf;
        for (std::size_t i = 0; i < n; ++i) {
            const double dt = q.t[p * n + i] - th.m;
            a[i] = q.log_w[p * n + i] + q.f[p * n + i] + log_norm - dt * dt / (2 * s * s);
            amax = std::max(amax, a[i]);
        }
        if (amax == -fit_inf) {
            r.f = -fit_inf;
            continue;
        }
        double sum = 0;
        for (std::size_t i = 0; i < n; ++i) sum += std::exp(a[i] - amax);
        const double log_lp = amax + std::log(sum);
        r.f += log_lp;
        if (!derivatives) continue;
        // With the posterior weights W_i at the nodes: gradient E_W[dA],
        // Hessian E_W[d2A] + Cov_W[dA].
        double mean[3] = {0, 0, 0}, second[3][3] = {{0, 0, 0}, {0, 0, 0}, {0, 0, 0}};
        for (std::size_t i = 0; i < n; ++i) {
            const double wi = std::exp(a[i] - log_lp);
            const double dt = q.t[p * n + i] - th.m;
            const double da[3] = {dt / (s * s), -1 / s + dt * dt / (s * s * s), q.dl[p * n + i]};
            const double d2a[3][3] = {{-1 / (s * s), -2 * dt / (s * s * s), 0},
                                      {-2 * dt / (s * s * s), 1 / (s * s) - 3 * dt * dt / (s * s * s * s), 0},
                                      {0, 0, q.dll[p * n + i]}};
            for (int u = 0; u < k; ++u) {
                mean[u] += wi * da[u];
                for (int v = 0; v < k; ++v) second[u][v] += wi * (da[u] * da[v] + d2a[u][v]);
            }
        }
        for (int u = 0; u < k; ++u) {
            r.g[u] += mean[u];
            for (int v = 0; v < k; ++v) r.h[u][v] += second[u][v] - mean[u] * mean[v];
        }
    }
    return r;
}

struct PopulationFit {
    Theta th;
    MarginalEval e;  // at th, in (m, s, lambda), nodes centred at th
    bool converged = false;
    bool collapsed = false;  // the spread ran to 0: the pooled fit
    int iterations = 0;
};

/// Newton in (m, u = ln s[, lambda or q]) with the nodes fixed, the Hessian's
/// eigenvalues taken in absolute value where it is not negative definite and
/// an Armijo line search; then the nodes are centred again at the estimate,
/// until it stays put. `hold_spread`: s stays as given (the mixture at a
/// spread of 0, approached by a tiny s).
HRC_INLINE PopulationFit population_optimise(const std::vector<std::vector<const Decision*>>& groups, LambdaMode mode,
                                             Theta th, const RandomEffectsOptions& o, bool hold_spread = false) {
    const bool fl = mode == LambdaMode::free || mode == LambdaMode::mixture;
    const int k = fl ? 3 : 2;
    constexpr double min_spread = 1e-6;
    Quadrature q;
    PopulationFit r;
    const auto coords = [](const Theta& t) { return std::array<double, 3>{t.m, std::log(t.s), t.lambda}; };
    for (int round = 0; round < 10; ++round) {
        check_stop(o.stop);
        quadrature_centre(q, groups, th, mode, o.quadrature_nodes);
        quadrature_evaluate(q, groups, th.lambda, mode);
        const auto before = coords(th);
        bool inner = false;
        for (int it = 0; it < o.max_iterations; ++it) {
            check_stop(o.stop);
            ++r.iterations;
            if (fl && q.lambda != th.lambda) quadrature_evaluate(q, groups, th.lambda, mode);
            const MarginalEval e = marginal_evaluate(q, th, fl, true);
            const double s = th.s;
            // To (m, u = ln s, lambda): d/du = s d/ds, d2/du2 = s d/ds + s^2 d2/ds2.
            const double jac[3] = {1, s, 1};
            Eigen::MatrixXd info(k, k);
            Eigen::VectorXd g(k);
            for (int u = 0; u < k; ++u) {
                g[u] = jac[u] * e.g[u];
                for (int w = 0; w < k; ++w) info(u, w) = -jac[u] * jac[w] * e.h[u][w];
            }
            info(1, 1) -= s * e.g[1];
            if (hold_spread) {
                g[1] = 0;
                info.row(1).setZero();
                info.col(1).setZero();
                info(1, 1) = 1;
            }
            const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(info);
            Eigen::VectorXd ev = eig.eigenvalues();
            const double scale = ev.cwiseAbs().maxCoeff();
            const bool definite = ev.minCoeff() > 0;
            for (int i = 0; i < k; ++i) ev[i] = std::max(std::abs(ev[i]), 1e-10 * scale + 1e-300);
            const Eigen::VectorXd p = eig.eigenvectors() * (eig.eigenvectors().transpose() * g).cwiseQuotient(ev);
            const double decrement = g.dot(p);
            const auto v = coords(th);
            bool small = true;
            for (int i = 0; i < k; ++i)
                small = small && std::abs(p[i]) <= o.tolerance * (1 + std::abs(v[static_cast<std::size_t>(i)]));
            if (small) {
                inner = true;
                break;
            }
            // Within 1e-3 standard errors of the maximum (decrement < 1e-6) the
            // quadratic model is exact far beyond the gain, which is below
            // the rounding of log L: the Newton step is taken as it is.
            const bool trust = definite && decrement < 1e-6;
            double step = 1;
            if (fl && th.lambda + p[2] <= 0) step = 0.5 * th.lambda / -p[2];  // lambda > 0 here: halfway to 0 at most
            if (mode == LambdaMode::mixture && th.lambda + p[2] >= 1)
                step = 0.5 * (1 - th.lambda) / p[2];  // and a fraction below 1: halfway to 1 at most
            bool accepted = false;
            Theta next = th;
            for (int ls = 0; ls < 60; ++ls, step *= 0.5) {
                check_stop(o.stop);
                next.m = th.m + step * p[0];
                next.s = std::exp(v[1] + step * p[1]);
                if (fl) next.lambda = th.lambda + step * p[2];
                if (trust) {
                    accepted = true;
                    break;
                }
                if (fl) quadrature_evaluate(q, groups, next.lambda, mode);
                const double f = marginal_evaluate(q, next, fl, false).f;
                if (f >= e.f + 1e-4 * step * decrement) {
                    accepted = true;
                    break;
                }
            }
            if (!accepted) {
                inner = decrement < 1e-6;
                break;
            }
            th = next;
            if (!hold_spread && th.s < min_spread) {
                r.collapsed = true;
                r.th = th;
                return r;
            }
        }
        r.converged = inner;
        const auto after = coords(th);
        bool moved = false;
        for (int i = 0; i < k; ++i)
            moved = moved || std::abs(after[static_cast<std::size_t>(i)] - before[static_cast<std::size_t>(i)]) >
                                 1e-7 * (1 + std::abs(before[static_cast<std::size_t>(i)]));
        if (!moved) break;
    }
    quadrature_centre(q, groups, th, mode, o.quadrature_nodes);
    quadrature_evaluate(q, groups, th.lambda, mode);
    r.e = marginal_evaluate(q, th, fl, true);
    r.th = th;
    return r;
}

/// The pooled fit is the population model at spread 0, where d log L / ds
/// vanishes; d log L / d(s^2) there is half the score
/// D = sum over participants of (l_p'(m)^2 + l_p''(m)) (derivatives in
/// t = ln beta at the pooled estimate). D <= 0: the marginal likelihood
/// falls as the spread grows from 0. Also returns a start for the spread:
/// the root in S = s^2 of sum_p [a_p^2 / (1 + b_p S)^2 - b_p / (1 + b_p S)],
/// the score of the model with each participant's likelihood normal
/// (a_p = l_p', b_p = -l_p'').
HRC_INLINE std::pair<double, double> spread_score(const std::vector<std::vector<const Decision*>>& groups, double m,
                                                  double lambda, LambdaMode mode) {
    std::vector<double> a, b, scratch;
    double score = 0;
    for (const auto& person : groups) {
        const PersonEval e = person_evaluate(person, m, lambda, mode, true, scratch);
        score += e.dt * e.dt + e.dtt;
        a.push_back(e.dt);
        b.push_back(std::max(0.0, -e.dtt));
    }
    const auto f = [&](double S) {
        double sum = 0;
        for (std::size_t p = 0; p < a.size(); ++p)
            sum += a[p] * a[p] / ((1 + b[p] * S) * (1 + b[p] * S)) - b[p] / (1 + b[p] * S);
        return sum;
    };
    double lo = 0, hi = 25;
    if (f(hi) > 0) return {score, 5.0};
    for (int i = 0; i < 60; ++i) (f(0.5 * (lo + hi)) > 0 ? lo : hi) = 0.5 * (lo + hi);
    return {score, std::clamp(std::sqrt(0.5 * (lo + hi)), 0.02, 5.0)};
}

HRC_INLINE void check_population_options(const RandomEffectsOptions& o) {
    if (o.quadrature_nodes < 1 || o.quadrature_nodes > 200)
        throw ParameterError("quadrature_nodes " + std::to_string(o.quadrature_nodes) + " must be in 1 .. 200");
    if (o.max_iterations < 1)
        throw ParameterError("max_iterations " + std::to_string(o.max_iterations) + " must be >= 1");
    if (!(o.tolerance > 0)) throw ParameterError("tolerance " + number(o.tolerance) + " must be > 0");
}

}  // namespace detail

namespace detail {
inline constexpr std::array<EnumName<ChoiceModel>, 3> choice_model_names = {
    {{ChoiceModel::blind, "blind"}, {ChoiceModel::sees_robot, "sees-robot"}, {ChoiceModel::mixture, "mixture"}}};
inline constexpr std::array<EnumName<Bound>, 6> bound_names = {{{Bound::interior, "interior"},
                                                                {Bound::zero, "zero"},
                                                                {Bound::infinite, "infinite"},
                                                                {Bound::not_identified, "not identified"},
                                                                {Bound::fixed, "fixed"},
                                                                {Bound::one, "one"}}};
}  // namespace detail

HRC_INLINE std::string_view to_string(ChoiceModel model) {
    return detail::enum_name(detail::choice_model_names, model, "?");
}

HRC_INLINE ChoiceModel parse_choice_model(std::string_view text) {
    if (const auto model = detail::enum_value(detail::choice_model_names, text)) return *model;
    throw ParameterError("unknown choice model " + detail::fit_quote(text) + " (expected " +
                         detail::enum_names(detail::choice_model_names, " or ") + ")");
}

HRC_INLINE std::string_view to_string(Bound bound) { return detail::enum_name(detail::bound_names, bound, "?"); }

HRC_INLINE Bound parse_bound(std::string_view text) {
    if (const auto bound = detail::enum_value(detail::bound_names, text)) return *bound;
    throw ParameterError("bound " + detail::fit_quote(text) + " is not one of " +
                         detail::enum_names(detail::bound_names));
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
        data.participant.push_back(r.participant);
    }
    return data;
}

HRC_INLINE std::vector<double> choice_probabilities(const Decision& decision, ChoiceModel model,
                                                    const ChoiceParams& params) {
    detail::check_not_mixture(model, "choice_probabilities");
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
    detail::check_not_mixture(model, "choice_log_likelihood");
    detail::check_choice_params(params);
    if (model == ChoiceModel::blind) return detail::fit_evaluate(data, params.beta, 0, false, false).f;
    if (std::isinf(params.lambda)) return detail::fit_evaluate(data, params.beta, 0, true, false).f;
    return detail::fit_evaluate(data, params.beta, params.beta * params.lambda, false, false).f;
}

namespace detail {

HRC_INLINE FitResult fit_pooled(const ChoiceData& data, ChoiceModel model, const FitOptions& options) {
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

/// Participant-clustered (sandwich) standard errors (docs/fitting.md): the
/// variance A^-1 B A^-1 with A the observed information and B = G / (G - 1)
/// times the sum over the G participants of the outer product of each
/// participant's score, in the free interior parameters at the estimate;
/// mapped to (beta, lambda) by the delta method as the model-based ones.
HRC_INLINE void add_clustered_se(FitResult& r, const ChoiceData& data) {
    if (data.participant.size() != data.decisions.size() || data.decisions.empty()) return;
    std::map<int, std::array<double, 2>> score;
    for (int p : data.participant) score[p] = {0, 0};
    r.participants = static_cast<int>(score.size());
    if (r.beta.bound != Bound::interior || score.size() < 2) return;
    const bool two = r.lambda.bound == Bound::interior;
    const bool exclude = r.lambda.bound == Bound::infinite;
    const double beta = r.beta.value, mu = two ? beta * r.lambda.value : 0.0;
    double a = 0, b = 0, c = 0;  // the observed information in (beta, mu)
    std::vector<double> scratch;
    for (std::size_t i = 0; i < data.decisions.size(); ++i) {
        FitEval e;
        fit_add_decision(e, scratch, data.decisions[i], beta, mu, exclude, true);
        auto& s = score[data.participant[i]];
        s[0] += e.g[0];
        s[1] += e.g[1];
        a -= e.h[0][0];
        b -= e.h[0][1];
        c -= e.h[1][1];
    }
    const double g = static_cast<double>(score.size()), factor = g / (g - 1);
    double bb = 0, bm = 0, mm = 0;  // the meat
    for (const auto& [p, s] : score) {
        bb += factor * s[0] * s[0];
        bm += factor * s[0] * s[1];
        mm += factor * s[1] * s[1];
    }
    if (!two) {
        if (a > 0) r.beta_se_clustered = std::sqrt(bb) / a;
        return;
    }
    const double det = a * c - b * b;
    if (!(a > 0 && det > 0)) return;
    const double ia = c / det, ib = -b / det, ic = a / det;  // A^-1 = [[ia, ib], [ib, ic]]
    // V = A^-1 B A^-1
    const double t00 = ia * bb + ib * bm, t01 = ia * bm + ib * mm, t10 = ib * bb + ic * bm, t11 = ib * bm + ic * mm;
    const double v_bb = t00 * ia + t01 * ib, v_bm = t00 * ib + t01 * ic, v_mm = t10 * ib + t11 * ic;
    const double j = -mu / (beta * beta), k = 1 / beta;
    r.beta_se_clustered = std::sqrt(v_bb);
    r.lambda_se_clustered = std::sqrt(std::max(0.0, j * j * v_bb + 2 * j * k * v_bm + k * k * v_mm));
}

}  // namespace detail

HRC_INLINE FitResult fit_choice_model(const ChoiceData& data, ChoiceModel model, const FitOptions& options) {
    detail::check_not_mixture(model, "fit_choice_model");
    detail::check_stop(options.stop);
    FitResult r = detail::fit_pooled(data, model, options);
    detail::add_clustered_se(r, data);
    return r;
}

namespace detail {
// The test between a blind and a sees-robot fit, pooled or of the population
// (both have the model, the decisions and the log-likelihood it needs).
template <class Fit>
LikelihoodRatioTest likelihood_ratio(const Fit& blind, const Fit& sees) {
    if (blind.model != ChoiceModel::blind || sees.model == ChoiceModel::blind)
        throw ParameterError("likelihood_ratio_test: needs a blind fit and a sees-robot (or mixture) fit, in that order");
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
}  // namespace detail

HRC_INLINE LikelihoodRatioTest likelihood_ratio_test(const FitResult& blind, const FitResult& sees) {
    return detail::likelihood_ratio(blind, sees);
}

HRC_INLINE double population_log_likelihood(const ChoiceData& data, ChoiceModel model, const PopulationParams& params,
                                            const RandomEffectsOptions& options) {
    detail::check_population_options(options);
    if (!(params.beta_median > 0) || std::isinf(params.beta_median))
        throw ParameterError("beta_median " + number(params.beta_median) + " must be finite and > 0");
    if (!(params.beta_spread >= 0) || std::isinf(params.beta_spread))
        throw ParameterError("beta_spread " + number(params.beta_spread) + " must be finite and >= 0");
    if (model == ChoiceModel::sees_robot && !(params.lambda >= 0))
        throw ParameterError("lambda " + number(params.lambda) + " must be >= 0 (+inf allowed)");
    if (model == ChoiceModel::mixture && !(params.avoiders >= 0 && params.avoiders <= 1))
        throw ParameterError("avoiders " + number(params.avoiders) + " must be a fraction in [0, 1]");
    const auto groups = detail::group_by_participant(data);
    if (model == ChoiceModel::mixture) {
        const detail::Theta th{std::log(params.beta_median), params.beta_spread, params.avoiders};
        if (params.beta_spread == 0) {
            double f = 0;
            std::vector<double> scratch;
            for (const auto& person : groups)
                f += detail::person_evaluate(person, th.m, th.lambda, detail::LambdaMode::mixture, false, scratch).f;
            return f;
        }
        detail::Quadrature q;
        detail::quadrature_centre(q, groups, th, detail::LambdaMode::mixture, options.quadrature_nodes);
        detail::quadrature_evaluate(q, groups, th.lambda, detail::LambdaMode::mixture);
        return detail::marginal_evaluate(q, th, true, false).f;
    }
    if (params.beta_spread == 0) return choice_log_likelihood(data, model, {params.beta_median, params.lambda});
    detail::LambdaMode mode = detail::LambdaMode::none;
    if (model == ChoiceModel::sees_robot && params.lambda > 0)
        mode = std::isinf(params.lambda) ? detail::LambdaMode::exclude : detail::LambdaMode::free;
    if (mode == detail::LambdaMode::exclude)
        for (const Decision& d : data.decisions)
            if (d.chosen == d.visible) return -detail::fit_inf;
    const detail::Theta th{std::log(params.beta_median), params.beta_spread,
                           mode == detail::LambdaMode::free ? params.lambda : 0.0};
    detail::Quadrature q;
    detail::quadrature_centre(q, groups, th, mode, options.quadrature_nodes);
    detail::quadrature_evaluate(q, groups, th.lambda, mode);
    return detail::marginal_evaluate(q, th, mode == detail::LambdaMode::free, false).f;
}

HRC_INLINE RandomEffectsResult fit_random_effects(const ChoiceData& data, ChoiceModel model,
                                                  const RandomEffectsOptions& options) {
    using detail::LambdaMode;
    detail::check_population_options(options);
    detail::check_stop(options.stop);
    const auto groups = detail::group_by_participant(data);
    // The pooled fits it starts from and compares with: the default options, the caller's stop.
    FitOptions pooled_options;
    pooled_options.stop = options.stop;
    const auto pooled_fit = [&](const ChoiceData& d, ChoiceModel m) { return fit_choice_model(d, m, pooled_options); };
    RandomEffectsResult r;
    r.model = model;
    r.participants = static_cast<int>(groups.size());
    r.decisions = static_cast<int>(data.decisions.size());
    r.skipped = data.skipped;
    r.parameters = model == ChoiceModel::blind ? 2 : 3;
    r.quadrature_nodes = options.quadrature_nodes;
    const auto done = [&] {
        r.aic = 2 * r.parameters - 2 * r.log_likelihood;
        return r;
    };
    // Spread 0, or a pooled fit on a boundary of beta (degenerate logs): the pooled fit.
    const auto from_pooled = [&](const FitResult& pooled, Bound spread) {
        r.beta_median = pooled.beta;
        r.beta_spread = {spread == Bound::zero ? 0.0 : detail::fit_nan, std::nullopt, spread};
        r.lambda = pooled.lambda;
        r.log_likelihood = pooled.log_likelihood;
        r.converged = pooled.converged;
        r.iterations = pooled.iterations;
        return done();
    };
    // `third`: the third parameter's estimate (lambda or avoiders), or none.
    // `spread_held`: the spread is on its boundary 0 (held at a tiny value).
    const auto from_fit = [&](const detail::PopulationFit& f, Estimate* third, bool spread_held = false) {
        std::vector<int> free = {0};
        if (!spread_held) free.push_back(1);
        if (third) free.push_back(2);
        const int k = static_cast<int>(free.size());
        Eigen::MatrixXd info(k, k);
        for (int u = 0; u < k; ++u)
            for (int v = 0; v < k; ++v) info(u, v) = -f.e.h[free[static_cast<std::size_t>(u)]][free[static_cast<std::size_t>(v)]];
        r.beta_median = {std::exp(f.th.m), std::nullopt, Bound::interior};
        r.beta_spread = spread_held ? Estimate{0, std::nullopt, Bound::zero} : Estimate{f.th.s, std::nullopt, Bound::interior};
        if (third) *third = {f.th.lambda, std::nullopt, Bound::interior};
        const Eigen::LLT<Eigen::MatrixXd> llt(info);
        if (llt.info() == Eigen::Success) {
            const Eigen::MatrixXd cov = llt.solve(Eigen::MatrixXd::Identity(k, k));
            // Delta method: d median / d m = median.
            r.beta_median.se = std::exp(f.th.m) * std::sqrt(cov(0, 0));
            if (!spread_held) r.beta_spread.se = std::sqrt(cov(1, 1));
            if (third) third->se = std::sqrt(cov(k - 1, k - 1));
        }
        r.log_likelihood = f.e.f;
        r.converged = f.converged;
        r.iterations = f.iterations;
        return done();
    };
    // lambda fixed (none: 0 or without effect; exclude: +inf): beta's population alone.
    const auto fixed_lambda = [&](const FitResult& pooled, LambdaMode mode) {
        if (pooled.beta.bound != Bound::interior) return from_pooled(pooled, Bound::not_identified);
        const double m = std::log(pooled.beta.value);
        const auto [score, s0] = detail::spread_score(groups, m, 0, mode);
        if (score <= 0) return from_pooled(pooled, Bound::zero);
        const detail::PopulationFit f = detail::population_optimise(groups, mode, {m, s0, 0}, options);
        if (f.collapsed) return from_pooled(pooled, Bound::zero);
        r.lambda = pooled.lambda;
        return from_fit(f, nullptr);
    };
    if (model == ChoiceModel::blind) {
        r.avoiders = {0, std::nullopt, Bound::fixed};
        return fixed_lambda(pooled_fit(data, model), LambdaMode::none);
    }
    int with_visible = 0, chose_visible = 0;
    for (const Decision& d : data.decisions) {
        if (d.visible < 0) continue;
        ++with_visible;
        if (d.chosen == d.visible) ++chose_visible;
    }
    if (model == ChoiceModel::mixture) {
        // docs/fitting.md "Avoiders and racers": each participant avoids the
        // visible target (lambda = +inf) with probability `avoiders`, else is
        // blind. The fraction's boundaries are decided as lambda's are.
        const auto as_mixture = [&](const RandomEffectsResult& fit, Estimate avoiders) {
            r = fit;
            r.model = model;
            r.parameters = 3;
            r.lambda = {detail::fit_inf, std::nullopt, Bound::fixed};
            r.avoiders = avoiders;
            return done();
        };
        if (with_visible == 0)  // nobody could avoid anything: the fraction has no effect
            return as_mixture(fixed_lambda(pooled_fit(data, ChoiceModel::blind), LambdaMode::none),
                              {detail::fit_nan, std::nullopt, Bound::not_identified});
        if (chose_visible == 0)  // nobody chose a visible target: everyone avoids, the sees-robot population at +inf
            return as_mixture(fixed_lambda(pooled_fit(data, ChoiceModel::sees_robot), LambdaMode::exclude),
                              {1, std::nullopt, Bound::one});
        const FitResult pooled_blind = pooled_fit(data, ChoiceModel::blind);
        const RandomEffectsResult blind = fixed_lambda(pooled_blind, LambdaMode::none);
        if (pooled_blind.beta.bound != Bound::interior)
            return as_mixture(blind, {detail::fit_nan, std::nullopt, Bound::not_identified});
        // avoiders = 0 is the blind population model; it is the maximum
        // exactly when the marginal likelihood does not rise with the fraction
        // there (log L is concave in the fraction: each participant's
        // likelihood is linear in it).
        const bool blind_spread = blind.beta_spread.bound == Bound::interior;
        const detail::Theta at_zero{std::log(blind.beta_median.value), blind_spread ? blind.beta_spread.value : 1e-6, 0};
        detail::Quadrature q;
        detail::quadrature_centre(q, groups, at_zero, LambdaMode::mixture, options.quadrature_nodes);
        detail::quadrature_evaluate(q, groups, 0, LambdaMode::mixture);
        if (detail::marginal_evaluate(q, at_zero, true, true).g[2] <= 0)
            return as_mixture(blind, {0, std::nullopt, Bound::zero});
        // Start: the share of participants who never chose a visible target
        // among those who had one (a racer with many such decisions rarely
        // avoids it every time).
        std::map<int, std::pair<int, int>> seen;  // participant: visible decisions, chosen
        for (std::size_t i = 0; i < data.decisions.size(); ++i) {
            const Decision& d = data.decisions[i];
            if (d.visible < 0) continue;
            auto& [had, chose] = seen[data.participant[i]];
            ++had;
            chose += d.chosen == d.visible;
        }
        int never = 0;
        for (const auto& [p, counts] : seen) never += counts.second == 0;
        const double q0 = std::clamp(static_cast<double>(never) / static_cast<double>(seen.size()), 0.05, 0.95);
        detail::PopulationFit f =
            detail::population_optimise(groups, LambdaMode::mixture, {at_zero.m, blind_spread ? at_zero.s : 0.3, q0}, options);
        r.lambda = {detail::fit_inf, std::nullopt, Bound::fixed};  // model and parameters are set above
        if (!f.collapsed) {
            from_fit(f, &r.avoiders);
        } else {
            // The spread ran to 0: the mixture with one beta for all, the spread
            // held at a value (1e-6) at which the quadrature is that to ~1e-12.
            f = detail::population_optimise(groups, LambdaMode::mixture, {f.th.m, 1e-6, f.th.lambda}, options, true);
            from_fit(f, &r.avoiders, true);
        }
        return done();
    }
    r.avoiders = {1, std::nullopt, Bound::fixed};
    // As in the pooled fit: lambda without effect, or +inf, is decided by the data.
    if (with_visible == 0) return fixed_lambda(pooled_fit(data, model), LambdaMode::none);
    if (chose_visible == 0) return fixed_lambda(pooled_fit(data, model), LambdaMode::exclude);
    // lambda = 0 is the blind population model; it is the maximum exactly
    // when the marginal likelihood does not rise with lambda there.
    const FitResult pooled_blind = pooled_fit(data, ChoiceModel::blind);
    const RandomEffectsResult blind = fixed_lambda(pooled_blind, LambdaMode::none);
    double lambda_score = 1;
    if (blind.beta_spread.bound == Bound::interior) {
        const detail::Theta th{std::log(blind.beta_median.value), blind.beta_spread.value, 0};
        detail::Quadrature q;
        detail::quadrature_centre(q, groups, th, LambdaMode::free, options.quadrature_nodes);
        detail::quadrature_evaluate(q, groups, 0, LambdaMode::free);
        lambda_score = detail::marginal_evaluate(q, th, true, true).g[2];
    } else if (pooled_blind.beta.bound == Bound::interior) {
        lambda_score = detail::fit_evaluate(data, pooled_blind.beta.value, 0, false).g[1];
    }
    if (lambda_score <= 0) {
        r = blind;
        r.model = model;
        r.parameters = 3;
        r.lambda = {0, std::nullopt, Bound::zero};
        return done();
    }
    const FitResult pooled = pooled_fit(data, model);
    if (pooled.beta.bound != Bound::interior || pooled.lambda.bound != Bound::interior)
        return from_pooled(pooled, Bound::not_identified);
    const double m = std::log(pooled.beta.value);
    const auto [score, s0] = detail::spread_score(groups, m, pooled.lambda.value, LambdaMode::free);
    if (score <= 0) return from_pooled(pooled, Bound::zero);
    const detail::PopulationFit f =
        detail::population_optimise(groups, LambdaMode::free, {m, s0, pooled.lambda.value}, options);
    if (f.collapsed) return from_pooled(pooled, Bound::zero);
    return from_fit(f, &r.lambda);
}

HRC_INLINE LikelihoodRatioTest likelihood_ratio_test(const RandomEffectsResult& blind,
                                                     const RandomEffectsResult& sees) {
    return detail::likelihood_ratio(blind, sees);
}

// ---------------------------------------------------------------------------
// What `hrc fit` fits.

HRC_INLINE std::vector<ChoiceModel> parse_choice_models(std::string_view text) {
    if (text == "both") return {ChoiceModel::blind, ChoiceModel::sees_robot};
    if (text == "all") return {ChoiceModel::blind, ChoiceModel::sees_robot, ChoiceModel::mixture};
    try {
        return {parse_choice_model(text)};
    } catch (const ParameterError&) {
        throw ParameterError("model \"" + std::string(text) + "\" is not one of blind, sees-robot, mixture, both, all");
    }
}

namespace detail {
inline bool has_model(std::span<const ChoiceModel> models, ChoiceModel model) {
    return std::find(models.begin(), models.end(), model) != models.end();
}
}  // namespace detail

HRC_INLINE FitReport fit_choices(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                                 const std::string& source_name, std::span<const ChoiceModel> models,
                                 const FitOptions& options) {
    if (detail::has_model(models, ChoiceModel::mixture))
        throw ParameterError(
            "model mixture: the mixture is a model of participants (each an avoider or a racer for "
            "all their decisions); fit it as a population (random effects)");
    FitReport f;
    f.records = static_cast<int>(records.size());
    const ChoiceData data = prepare_choices(records, layouts, source_name);
    for (ChoiceModel m : {ChoiceModel::blind, ChoiceModel::sees_robot})
        if (detail::has_model(models, m)) f.models.push_back(fit_choice_model(data, m, options));
    if (f.models.size() == 2) f.lr = likelihood_ratio_test(f.models[0], f.models[1]);
    return f;
}

HRC_INLINE std::vector<std::pair<int, FitReport>> fit_choices_by_participant(std::span<const ChoiceRecord> records,
                                                                             std::span<const Layout> layouts,
                                                                             const std::string& source_name,
                                                                             std::span<const ChoiceModel> models,
                                                                             const FitOptions& options) {
    std::map<int, std::vector<ChoiceRecord>> by;
    for (const ChoiceRecord& r : records) by[r.participant].push_back(r);
    std::vector<std::pair<int, FitReport>> out;
    for (const auto& [participant, rs] : by)
        out.emplace_back(participant, fit_choices(rs, layouts, source_name, models, options));
    return out;
}

HRC_INLINE PopulationFitReport fit_population(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                                              const std::string& source_name, std::span<const ChoiceModel> models,
                                              const RandomEffectsOptions& options) {
    const ChoiceData data = prepare_choices(records, layouts, source_name);
    PopulationFitReport report;
    report.records = static_cast<int>(records.size());
    for (ChoiceModel m : {ChoiceModel::blind, ChoiceModel::sees_robot, ChoiceModel::mixture})
        if (detail::has_model(models, m)) report.models.push_back(fit_random_effects(data, m, options));
    // Each model against blind, when blind is fitted too.
    if (report.models.size() > 1 && report.models[0].model == ChoiceModel::blind) {
        for (std::size_t k = 1; k < report.models.size(); ++k)
            (report.models[k].model == ChoiceModel::sees_robot ? report.lr : report.lr_mixture) =
                likelihood_ratio_test(report.models[0], report.models[k]);
    }
    return report;
}

}  // namespace hrc
