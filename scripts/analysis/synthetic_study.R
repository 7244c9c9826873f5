# Writes a synthetic study export (the files `hrc study export` writes:
# preferences.csv, survey.csv, participants.csv; docs/study-analysis.md) with
# known effects, and DIR/truth.json, the values the H3/H4 analysis
# (scripts/analysis/study.R) must recover. Used by tests/cli/study_analysis.sh
# and for the synthetic example in docs/results.md.
#   Rscript scripts/analysis/synthetic_study.R --out DIR [--null] [--seed S]
#           [--participants N]   (N per condition, default 60)
# Participants 0..2N-1 pass the attention checks (even: oracle condition, odd:
# bayesian, as tests/fixtures/analysis/synthetic.R numbers its trials); 12 more
# (2N..2N+11) fail one (6 the colour question, 4 the final question, 2 did not
# complete) and answer as if they hated every adaptive robot, so that keeping
# any of them shows in the estimates. --null: no robot differs (utilities and
# ratings alike), only the excluded participants' answers differ.
#
# The effects (none with --null):
#  - preference questions after trials 9, 18, ..., 45: the participant picks
#    robot r with probability softmax(u) over the three robots, u_fixed = 0,
#    u_reactive = 0.8, u_predictive = 0.8 + delta + 0.04 (trial - 27), delta
#    1.5 (oracle) or 1.0 (bayesian); no participant differences. The analysis
#    fits a logistic model to the three 0/1 rows of each question, whose
#    coefficients are not these utilities: truth.json has the model's
#    large-sample (pseudo-true) values, the same fixed-effects model fitted
#    by glm to the exact choice probabilities of the design.
#  - forced choice: a full ranking drawn from the Plackett-Luce model with the
#    utilities at trial 45 (best from softmax over three, then the better of
#    the other two), so the rank-ordered logit's truth is these utilities.
#  - Likert items: latent = 3 + robot effect + scale offset + participant
#    effect N(0, 0.5^2) + item noise N(0, 0.9^2), rounded and clamped to 1..7;
#    a reversed item is answered 8 - that. Robot effects: fixed 0, reactive
#    0.7, oracle 2.1, bayesian 1.6 (reactive +0.7 over fixed, oracle +1.4 and
#    bayesian +0.9 over reactive: the paper's H4 estimates). Clamping shrinks
#    the differences a little; truth.json has the exact expected differences.

stopf <- function(...) stop(sprintf(...), call. = FALSE)
opts <- list(out = NULL, seed = "7", participants = "60")
null <- FALSE
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (k == "null") { null <- TRUE; i <- i + 1; next }
    if (!(k %in% names(opts)) || i == length(a)) stopf("synthetic_study.R: bad argument %s", a[i])
    opts[[k]] <- a[i + 1]
    i <- i + 2
}
if (is.null(opts$out)) stopf("synthetic_study.R: --out DIR is required")
set.seed(as.integer(opts$seed))
N <- as.integer(opts$participants)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)

adaptivities <- c("fixed", "reactive", "predictive")
colours <- c("red", "blue", "yellow")
perms <- list(c(1, 2, 3), c(1, 3, 2), c(2, 1, 3), c(2, 3, 1), c(3, 1, 2), c(3, 2, 1))
trials <- 9 * (1:5)
scales <- list(fluency = 2, contribution = 3, trust = 2, capability = 2, perceptiveness = 2)
reversed <- list(contribution = 1, perceptiveness = 2)
scale_offset <- c(fluency = 0.1, contribution = -0.2, trust = 0, capability = 0.2, perceptiveness = -0.1)
sd_participant <- 0.5
sd_item <- 0.9
base <- 3

e <- if (null) 0 else 1
utility <- function(cond, trial) {
    delta <- c(oracle = 1.5, bayesian = 1.0)[[cond]]
    c(fixed = 0, reactive = 0.8, predictive = 0.8 + delta + 0.04 * (trial - 27)) * e
}
rating_effect <- c(fixed = 0, reactive = 0.7, oracle = 2.1, bayesian = 1.6) * e
softmax <- function(u) exp(u) / sum(exp(u))

# One participant's answers. hostile: the excluded participants' pattern
# (the fixed robot always best, rated 7; the others rated 1).
answer <- function(id, cond, hostile, blocks) {
    robot <- c("fixed", "reactive", cond)
    colour <- colours[perms[[id %% 6 + 1]]]
    pref <- list()
    for (b in seq_len(blocks)) {
        p <- if (hostile) c(1, 0, 0) else softmax(utility(cond, trials[b]))
        pick <- sample.int(3, 1, prob = p)
        pref[[b]] <- data.frame(participant = id, condition = cond, block = b, trial = trials[b],
                                robot = robot, colour = colour, chosen = as.integer(1:3 == pick))
    }
    survey <- NULL
    if (blocks == 5) {
        u <- utility(cond, 45)
        best <- if (hostile) 1 else sample.int(3, 1, prob = softmax(u))
        rest <- setdiff(1:3, best)
        worst <- if (hostile) 3 else rest[sample.int(2, 1, prob = softmax(-u[rest]))]
        b_i <- stats::rnorm(1, 0, sd_participant)
        rows <- list()
        for (k in 1:3) for (s in names(scales)) for (item in seq_len(scales[[s]])) {
            rev <- !is.null(reversed[[s]]) && reversed[[s]] == item
            x <- if (hostile) (if (k == 1) 7 else 1) else
                min(7, max(1, round(base + rating_effect[[robot[k]]] + scale_offset[[s]] + b_i + stats::rnorm(1, 0, sd_item))))
            rows[[length(rows) + 1]] <- data.frame(participant = id, condition = cond, robot = robot[k],
                                                   colour = colour[k], scale = s, item = as.character(item),
                                                   reversed = as.integer(rev), response = if (rev) 8 - x else x)
        }
        for (q in c("most", "least")) {
            chosen <- if (q == "most") best else worst
            rows[[length(rows) + 1]] <- data.frame(participant = id, condition = cond, robot = robot, colour = colour,
                                                   scale = "forced_choice", item = q, reversed = 0L,
                                                   response = as.integer(1:3 == chosen))
        }
        survey <- do.call(rbind, rows)
    }
    list(pref = do.call(rbind, pref), survey = survey,
         colours = paste(sprintf("%s=%s", robot, colour), collapse = " "))
}

ids <- 0:(2 * N + 11)
failure <- c(rep("none", 2 * N), rep("colours", 6), rep("final", 4), rep("incomplete", 2))
pref <- list()
survey <- list()
part <- list()
for (j in seq_along(ids)) {
    id <- ids[j]
    cond <- if (id %% 2 == 0) "oracle" else "bayesian"
    f <- failure[j]
    r <- answer(id, cond, hostile = f != "none", blocks = if (f == "incomplete") 2 else 5)
    pref[[j]] <- r$pref
    survey[[j]] <- r$survey
    part[[j]] <- data.frame(participant = id, condition = cond, colours = r$colours,
                            attention_colours_ok = as.integer(f != "colours"),
                            attention_final = as.integer(f != "final"),
                            completed = as.integer(f != "incomplete"),
                            bonus_cents = sample(0:135, 1), completion_code = sprintf("SYN%05d", id))
    # The session's times (not drawn from the stream: the other columns keep their values).
    part[[j]]$created <- 1.8e9 + 3600 * id
    part[[j]]$consented <- part[[j]]$created + 20
    part[[j]]$finished <- if (f == "incomplete") NA else part[[j]]$consented + 1500 + id
    part[[j]]$session_seconds <- part[[j]]$finished - part[[j]]$consented
}
write <- function(x, name) utils::write.csv(do.call(rbind, x), file.path(opts$out, name), row.names = FALSE, quote = FALSE, na = "")
write(pref, "preferences.csv")
write(survey, "survey.csv")
write(part, "participants.csv")

# ---- the truth --------------------------------------------------------------
# Preferences: the pseudo-true coefficients of the analysis' fixed effects
# (chosen ~ inference * adaptivity + trial + trial x predictive), from the exact
# probabilities on the balanced design (every participant answers every question).
grid <- expand.grid(adaptivity = adaptivities, trial = trials, inference = c("oracle", "bayesian"),
                    stringsAsFactors = FALSE)
grid$p <- vapply(seq_len(nrow(grid)), function(k)
    softmax(utility(grid$inference[k], grid$trial[k]))[[grid$adaptivity[k]]], 0)
grid$adaptivity <- factor(grid$adaptivity, levels = adaptivities)
grid$inference <- factor(grid$inference, levels = c("oracle", "bayesian"))
grid$trial_predictive <- grid$trial * (grid$adaptivity == "predictive")
pt <- stats::glm(p ~ inference * adaptivity + trial + trial_predictive, family = stats::quasibinomial, data = grid)
at27 <- expand.grid(adaptivity = factor(adaptivities, levels = adaptivities),
                    inference = factor(c("oracle", "bayesian"), levels = c("oracle", "bayesian")))
at27$trial <- mean(trials)
at27$trial_predictive <- at27$trial * (at27$adaptivity == "predictive")
eta <- stats::predict(pt, at27)
cellv <- function(ad, inf) eta[at27$adaptivity == ad & at27$inference == inf]
preferences <- list(
    `fixed-reactive` = mean(c(cellv("fixed", "oracle") - cellv("reactive", "oracle"),
                              cellv("fixed", "bayesian") - cellv("reactive", "bayesian"))),
    `oracle-reactive` = cellv("predictive", "oracle") - cellv("reactive", "oracle"),
    `bayesian-reactive` = cellv("predictive", "bayesian") - cellv("reactive", "bayesian"),
    `fixed:oracle-bayesian` = cellv("fixed", "oracle") - cellv("fixed", "bayesian"),
    `reactive:oracle-bayesian` = cellv("reactive", "oracle") - cellv("reactive", "bayesian"),
    `predictive:oracle-bayesian` = cellv("predictive", "oracle") - cellv("predictive", "bayesian"))
coefficients <- list(trial = stats::coef(pt)[["trial"]], trial_predictive = stats::coef(pt)[["trial_predictive"]])

# Final rankings: the Plackett-Luce utilities at trial 45.
u_o <- utility("oracle", 45)
u_b <- utility("bayesian", 45)
rankings <- list(
    `reactive-fixed` = u_o[["reactive"]] - u_o[["fixed"]],
    `predictive-reactive` = mean(c(u_o[["predictive"]], u_b[["predictive"]])) - u_o[["reactive"]],
    `predictive-fixed` = mean(c(u_o[["predictive"]], u_b[["predictive"]])) - u_o[["fixed"]],
    `oracle-bayesian` = u_o[["predictive"]] - u_b[["predictive"]])

# Survey: the exact expected response of a latent N(mu, sd^2), rounded and
# clamped to 1..7; the participant effect is part of sd (expectation over
# participants); the mean over a robot's 11 items weights each scale's mean equally
# (the analysis averages items within a scale, then the model scales).
expected <- function(mu) {
    s <- sqrt(sd_participant^2 + sd_item^2)
    cuts <- c(-Inf, 1.5:6.5, Inf)
    sum((1:7) * diff(stats::pnorm(cuts, mu, s)))
}
cell_mean <- function(robot) mean(vapply(names(scales), function(s) expected(base + rating_effect[[robot]] + scale_offset[[s]]), 0))
m <- vapply(c("fixed", "reactive", "oracle", "bayesian"), cell_mean, 0)
survey_truth <- list(`reactive-fixed` = m[["reactive"]] - m[["fixed"]], `oracle-reactive` = m[["oracle"]] - m[["reactive"]],
                     `bayesian-reactive` = m[["bayesian"]] - m[["reactive"]], `oracle-bayesian` = m[["oracle"]] - m[["bayesian"]])

truth <- list(
    null = null, seed = as.integer(opts$seed), participants_per_condition = N,
    included = 2 * N, excluded = ids[failure != "none"],
    excluded_by = list(colours = sum(failure == "colours"), final = sum(failure == "final"),
                       incomplete = sum(failure == "incomplete")),
    generating = list(utilities_at_trial_27 = list(oracle = as.list(utility("oracle", 27)),
                                                   bayesian = as.list(utility("bayesian", 27))),
                      utility_slope_predictive = 0.04 * e, rating_effects = as.list(rating_effect)),
    preferences = preferences, preference_coefficients = coefficients,
    rankings = rankings, survey = survey_truth)
writeLines(jsonlite::toJSON(truth, auto_unbox = TRUE, pretty = TRUE, digits = I(8)), file.path(opts$out, "truth.json"))
