#pragma once
// The human's choice model fitted to recorded decisions (docs/fitting.md,
// docs/model.md §3): the likelihood of a choices CSV under the blind and the
// sees-robot Boltzmann human, maximum-likelihood estimates with standard
// errors from the observed information (and clustered by participant), the
// likelihood-ratio test between the two, and the population model in which
// each participant has their own beta (fit_random_effects).

#include "hrc/error.hpp"
#include "hrc/config.hpp"

#include "hrc/choice_record.hpp"
#include "hrc/layout.hpp"

#include <atomic>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace hrc {

/// The two choice models of docs/model.md §3. Both pick the next task g among
/// the remaining tasks R with P(g) proportional to exp(-beta * cost(g)).
enum class ChoiceModel {
    blind,       ///< cost = distance from the human to g (the "boltzmann" human)
    sees_robot,  ///< cost = distance + lambda if g is the robot's visible one-agent target
    /// A population model only (fit_random_effects): each participant is an
    /// avoider (sees-robot with lambda = +inf) with probability `avoiders`,
    /// else a racer (blind), for all their decisions (docs/model.md §8.4).
    mixture,
};
std::string_view to_string(ChoiceModel model);         // "blind", "sees-robot", "mixture"
ChoiceModel parse_choice_model(std::string_view text);  // throws ParameterError

struct ChoiceParams {
    double beta = 1.05;                                    ///< [1/units], >= 0
    double lambda = std::numeric_limits<double>::infinity();  ///< [units], >= 0; +inf: never chosen while another remains
};

/// One decision reduced to what the likelihood needs.
struct Decision {
    std::vector<double> distance;  ///< [units] from the human to each remaining task
    int chosen = 0;                ///< index into `distance`
    int visible = -1;              ///< index of the robot's visible one-agent target in `distance`; -1: none
};

/// The decisions of a choices file that carry information: those with at
/// least two remaining tasks (a decision with one has probability 1 under
/// every model and parameter).
struct ChoiceData {
    std::vector<Decision> decisions;
    int skipped = 0;  ///< decisions with a single remaining task
    /// The participant of each decision (the choices file's column), parallel
    /// to `decisions`; empty when unknown (no clustered standard errors, no
    /// random-effects fit).
    std::vector<int> participant;
};

/// Resolves records against their layouts (matched by Layout::name): distances
/// from the recorded position, the chosen task, and the robot's target when it
/// is visible, a one-agent task and still remaining (joint tasks are never
/// penalised). Throws InputError "SOURCE:LINE: column N (NAME): ..." for a
/// layout name not among `layouts` or a task id not in its layout, and for
/// two layouts with the same name.
ChoiceData prepare_choices(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                           const std::string& source_name);

/// P(g) for each remaining task of one decision under the model. The blind
/// model ignores `params.lambda`. Throws ParameterError for beta < 0, lambda
/// < 0 or NaN, and for the mixture (a model of participants, not of one
/// decision; so do choice_log_likelihood and fit_choice_model).
std::vector<double> choice_probabilities(const Decision& decision, ChoiceModel model, const ChoiceParams& params);

/// Sum over decisions of log P(chosen); -inf when a decision chose the robot's
/// visible target with lambda = +inf while another task remained.
double choice_log_likelihood(const ChoiceData& data, ChoiceModel model, const ChoiceParams& params);

/// Where an estimate lies in its parameter space [0, +inf].
enum class Bound {
    interior,        ///< a stationary point; the standard error applies
    zero,            ///< on the boundary 0 (the likelihood falls as it grows from 0)
    infinite,        ///< the likelihood rises without limit toward +inf: the estimate is +inf
    not_identified,  ///< the likelihood does not depend on it (no decision where it could matter)
    fixed,           ///< not a parameter of the model (lambda of the blind model, fixed at 0)
    one,             ///< a fraction on its boundary 1 (the likelihood rises toward it)
};
std::string_view to_string(Bound bound);  // "interior", "zero", "infinite", "not identified", "fixed", "one"
Bound parse_bound(std::string_view text);  // throws ParameterError

struct Estimate {
    double value = std::numeric_limits<double>::quiet_NaN();
    std::optional<double> se;  ///< from the observed information; only for interior estimates
    Bound bound = Bound::interior;
};

struct FitOptions {
    int max_iterations = 200;
    double tolerance = 1e-12;  ///< converged when the Newton step is below tolerance * (1 + |parameter|)
    /// Checked at the start and at every iteration: true throws Stopped (a caller's Ctrl-C; null: never).
    const std::atomic<bool>* stop = nullptr;
};

struct FitResult {
    ChoiceModel model = ChoiceModel::blind;
    Estimate beta;    ///< [1/units]
    Estimate lambda;  ///< [units]; the blind model: 0, Bound::fixed
    /// Covariance of (beta, lambda) when both are interior; NaN otherwise.
    double covariance = std::numeric_limits<double>::quiet_NaN();
    /// Participant-clustered (sandwich) standard errors (docs/fitting.md):
    /// robust to the decisions of one participant being alike, for interior
    /// estimates when the data name at least two participants.
    std::optional<double> beta_se_clustered;
    std::optional<double> lambda_se_clustered;
    int participants = 0;  ///< distinct participants among the decisions (0: not known)
    double log_likelihood = 0;  ///< at the estimate (at the limit for an infinite estimate)
    int decisions = 0;          ///< informative decisions used (>= 2 remaining tasks)
    int skipped = 0;            ///< decisions with a single remaining task
    int parameters = 0;         ///< free parameters of the model: 1 (blind) or 2 (sees-robot)
    double aic = 0;             ///< 2 * parameters - 2 * log_likelihood
    bool converged = false;
    int iterations = 0;
};

/// The maximum-likelihood fit (docs/fitting.md): damped Newton on the
/// natural parameters (beta, beta * lambda), in which the log-likelihood is
/// concave, with the boundaries 0 and +inf decided exactly. Standard errors
/// are the square roots of the diagonal of the inverse observed information
/// (the Hessian of -log L) in (beta, lambda) at the estimate.
FitResult fit_choice_model(const ChoiceData& data, ChoiceModel model, const FitOptions& options = {});

/// The population model (docs/fitting.md "Participants who differ"):
/// participant p's beta_p is log-normal, ln beta_p ~ N(ln median, spread^2),
/// the same for all of p's decisions; lambda (sees-robot) is shared by all.
struct PopulationParams {
    double beta_median = 1.05;  ///< [1/units], > 0
    double beta_spread = 0.3;   ///< SD of ln beta_p, >= 0 (0: the pooled model)
    double lambda = std::numeric_limits<double>::infinity();  ///< [units], >= 0 (sees-robot)
    double avoiders = 1.0;  ///< the mixture: the fraction of avoiders, in [0, 1]
};

struct RandomEffectsOptions {
    /// Gauss-Hermite nodes per participant, centred on and scaled to each
    /// participant's posterior of ln beta_p (adaptive quadrature).
    int quadrature_nodes = 16;
    int max_iterations = 100;
    double tolerance = 1e-10;  ///< converged when the Newton step is below tolerance * (1 + |parameter|)
    /// Checked at the start and at every iteration: true throws Stopped (a caller's Ctrl-C; null: never).
    const std::atomic<bool>* stop = nullptr;
};

/// The marginal log-likelihood: the sum over participants of the log of
/// each participant's likelihood integrated over ln beta_p. Throws
/// ParameterError for parameters out of range, or data without participants.
double population_log_likelihood(const ChoiceData& data, ChoiceModel model, const PopulationParams& params,
                                 const RandomEffectsOptions& options = {});

struct RandomEffectsResult {
    ChoiceModel model = ChoiceModel::blind;
    Estimate beta_median;  ///< [1/units]
    Estimate beta_spread;  ///< SD of ln beta_p; Bound::zero: the pooled fit
    Estimate lambda;       ///< [units]; the blind model: 0, Bound::fixed; the mixture's avoiders: +inf, Bound::fixed
    /// The fraction of participants who avoid the robot's visible target: the
    /// mixture's parameter; 0 (blind) and 1 (sees-robot), Bound::fixed, otherwise.
    Estimate avoiders;
    double log_likelihood = 0;  ///< marginal, at the estimate
    int participants = 0;
    int decisions = 0;
    int skipped = 0;
    int parameters = 0;  ///< 2 (blind) or 3 (sees-robot, mixture)
    double aic = 0;      ///< 2 * parameters - 2 * log_likelihood
    int quadrature_nodes = 0;
    bool converged = false;
    int iterations = 0;  ///< Newton iterations, over all re-centrings of the quadrature
};

/// The maximum-marginal-likelihood fit of the population model, with
/// standard errors from the observed information of the marginal likelihood.
/// Throws ParameterError when `data.participant` does not name every
/// decision's participant.
RandomEffectsResult fit_random_effects(const ChoiceData& data, ChoiceModel model,
                                       const RandomEffectsOptions& options = {});

/// The likelihood-ratio test of blind (lambda = 0) against sees-robot (or,
/// for the population models, against the mixture: avoiders = 0 is blind).
struct LikelihoodRatioTest {
    double statistic = 0;  ///< 2 (ll_sees - ll_blind), >= 0
    /// Under lambda = 0 (avoiders = 0) the null lies on the boundary of the parameter space, so the
    /// statistic is a 50:50 mixture of chi2_0 and chi2_1 (Self and Liang 1987):
    /// p = 0.5 P(chi2_1 > statistic) for statistic > 0, and 1 at 0.
    double p_value = 1;
};
/// Throws ParameterError unless `blind` and `sees` are fits of those models to the same decisions.
LikelihoodRatioTest likelihood_ratio_test(const FitResult& blind, const FitResult& sees);
/// The same test between two population models: blind, and sees-robot or the mixture.
LikelihoodRatioTest likelihood_ratio_test(const RandomEffectsResult& blind, const RandomEffectsResult& sees);

// --- what `hrc fit` fits (docs/fitting.md), for the CLI and the Python module alike

/// The models `hrc fit --model` names: blind, sees-robot, mixture, both (blind
/// and sees-robot) or all (the three), in that order. Throws ParameterError.
std::vector<ChoiceModel> parse_choice_models(std::string_view text);

/// The fits of one set of choices: its number of records, the models fitted
/// (blind, sees-robot or both, in that order) and, when both were, the
/// likelihood-ratio test between them.
struct FitReport {
    int records = 0;
    std::vector<FitResult> models;
    std::optional<LikelihoodRatioTest> lr;
};

/// Each of `models` (blind and/or sees-robot) fitted to the records' decisions
/// (prepare_choices), with the test when both are. Throws ParameterError for the
/// mixture, a model of participants (fit_population), and InputError as
/// prepare_choices does.
FitReport fit_choices(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                      const std::string& source_name, std::span<const ChoiceModel> models,
                      const FitOptions& options = {});

/// fit_choices for each participant's records on their own, in participant order.
std::vector<std::pair<int, FitReport>> fit_choices_by_participant(std::span<const ChoiceRecord> records,
                                                                  std::span<const Layout> layouts,
                                                                  const std::string& source_name,
                                                                  std::span<const ChoiceModel> models,
                                                                  const FitOptions& options = {});

/// The population fits of one set of choices (`hrc fit --random-effects`).
struct PopulationFitReport {
    int records = 0;
    std::vector<RandomEffectsResult> models;
    std::optional<LikelihoodRatioTest> lr;          ///< blind against sees-robot
    std::optional<LikelihoodRatioTest> lr_mixture;  ///< blind against the mixture
};

/// Each of `models` fitted as a population (fit_random_effects), each against
/// blind when blind is fitted too.
PopulationFitReport fit_population(std::span<const ChoiceRecord> records, std::span<const Layout> layouts,
                                   const std::string& source_name, std::span<const ChoiceModel> models,
                                   const RandomEffectsOptions& options = {});

}  // namespace hrc

#ifndef HRC_COMPILED
#include "hrc/impl/fit_inl.hpp"
#endif
