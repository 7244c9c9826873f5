# Shared analysis of an `hrc experiment --design paper` trials file: the
# paper's mixed-effects models and contrasts (Liu et al. 2016, Results), used
# by analyze.R (the reproduction) and sweep.R (the robustness sweep).
#
# Model (paper, H1 and H2): per participant and robot, the mean completion
# time over stimuli (or the number of one-agent tasks the robot did, summed
# over stimuli); lmer(y ~ inference * adaptivity + (1 | participant)), with
# adaptivity fixed/reactive/predictive (within participants) and inference
# oracle/bayesian (between participants). F tests: anova() of the lmerTest
# fit (Satterthwaite df). Post-hoc contrasts: emmeans with Satterthwaite df
# and the multivariate t adjustment; which family each contrast is adjusted
# in is documented in docs/results.md ("Statistics").

suppressPackageStartupMessages({
    library(lme4)
    library(lmerTest)
    library(emmeans)
})

trial_header <- c("participant", "condition", "robot", "layout", "seed", "beta_choice", "bezier_b",
                  "avoid_penalty", "completion_time", "single_tasks", "robot_single", "human_single", "both_single",
                  "robot_uncontested", "human_uncontested", "contested", "replans", "error_rate",
                  "error_rate_belief", "status")
# hrc study export's trials.csv: these columns, then the study's own (docs/study.md "Data").
study_trial_columns <- c("attempts", "restarts", "speed")
# The header before avoid_penalty (the participant's own, docs/model.md §8.4) was added.
penalty_less_trial_header <- setdiff(trial_header, "avoid_penalty")
# The header before error_rate_belief (docs/model.md §7.1) was added.
belief_less_trial_header <- setdiff(penalty_less_trial_header, "error_rate_belief")
# The header `hrc experiment` wrote before the contested tasks were split by agent.
old_trial_header <- c("participant", "condition", "robot", "layout", "seed", "completion_time",
                      "robot_single", "human_single", "both_single", "contested", "replans",
                      "error_rate", "status")

# The measures of one-agent tasks done by the robot. The paper's H2 measure
# excludes tasks "completed simultaneously" (competed for); the raw count is
# a named sensitivity.
task_measures <- c("robot_uncontested", "robot_single")
measures <- c("completion_time", task_measures)

robots <- c("fixed", "reactive", "oracle", "bayesian")

# The paper's numbers (its Results section; docs/results.md compares them with ours).
paper <- list(
    completion_time = list(
        anova = list(
            inference = list(numdf = 2, dendf = 194, F = 10.30, p = "<0.01"),
            adaptivity = list(numdf = 2, dendf = 388, F = 709.27, p = "<0.001"),
            `inference:adaptivity` = list(numdf = 2, dendf = 388, F = 10.07, p = "<0.001")),
        contrasts = list(
            `fixed-reactive` = list(estimate = 0.52, se = 0.029, df = 388, t = 17.777, p = "<0.001"),
            `reactive-oracle` = list(estimate = 0.69, se = 0.041, df = 388, t = 16.785, p = "<0.001"),
            `reactive-bayesian` = list(estimate = 0.47, se = 0.041, df = 388, t = 11.339, p = "<0.001"),
            `bayesian-oracle` = list(estimate = 0.34, se = 0.067, df = 329.53, t = 5.03, p = "<0.001"),
            `fixed:bayesian-oracle` = list(estimate = NA, se = NA, df = 329.53, t = 1.528, p = "0.61"),
            `reactive:bayesian-oracle` = list(estimate = NA, se = NA, df = 329.53, t = 1.756, p = "0.46"))),
    robot_uncontested = list(
        anova = list(
            inference = list(numdf = 2, dendf = 194, F = 0.905, p = "0.34"),
            adaptivity = list(numdf = 2, dendf = 388, F = 171.15, p = "<0.001"),
            `inference:adaptivity` = list(numdf = 2, dendf = 388, F = 9.237, p = "<0.001")),
        contrasts = list(
            `reactive-fixed` = list(estimate = 1.2, se = 0.24, df = 388, t = 4.969, p = "<0.001"),
            `oracle-reactive` = list(estimate = 2.3, se = 0.34, df = 388, t = 6.722, p = "<0.001"),
            `bayesian-reactive` = list(estimate = 4.0, se = 0.35, df = 388, t = 11.566, p = "<0.001"),
            `bayesian-oracle` = list(estimate = 1.7, se = 0.58, df = 316.19, t = 2.903, p = "<0.05"))),
    competition_rate = list(fixed = 0.181, reactive = 0.146, bayesian = 0.086, oracle = 0.015),
    error_rate = list(mean = 0.27, se = 0.021, df = 14.043, t = 12.83, min = 0.150, max = 0.410,
                      min_max_se = 0.0118),
    single_tasks = 39,
    participants_per_condition = 98)
# The raw count is compared with the same numbers as the paper's measure.
paper$robot_single <- paper$robot_uncontested

# Variance components the paper's SEs imply, assuming its balanced design
# (98 participants per condition): a within-participant cell contrast has
# SE = sqrt(2 / n) * residual SD, a between-participant one
# SE = sqrt(2 / n) * sqrt(participant SD^2 + residual SD^2).
paper_implied_sd <- function(se_within, se_between, n = paper$participants_per_condition) {
    residual <- se_within * sqrt(n / 2)
    total <- se_between * sqrt(n / 2)
    list(participant_sd = sqrt(max(0, total^2 - residual^2)), residual_sd = residual,
         from = "the paper's SEs of a within-participant (reactive vs predictive) and the between-participant (bayesian-oracle) cell contrast, 98 participants per condition")
}
paper$completion_time$variance <- paper_implied_sd(0.041, 0.067)
paper$robot_uncontested$variance <- paper_implied_sd((0.34 + 0.35) / 2, 0.58)
paper$robot_single$variance <- paper$robot_uncontested$variance

stopf <- function(...) stop(sprintf(...), call. = FALSE)

# Reads and checks a trials CSV; adds adaptivity/inference factors.
read_trials <- function(path) {
    if (!file.exists(path)) stopf("%s: no such file", path)
    first <- readLines(path, n = 1, warn = FALSE)
    header <- strsplit(first, ",", fixed = TRUE)[[1]]
    if (identical(header, old_trial_header))
        stopf("%s: header is the one hrc experiment wrote before robot_uncontested and human_uncontested existed; rerun the experiment with this hrc (expected %s)",
              path, paste(trial_header, collapse = ","))
    if (identical(header, penalty_less_trial_header))
        stopf("%s: header is the one hrc experiment wrote before avoid_penalty existed; rerun the experiment with this hrc (expected %s)",
              path, paste(trial_header, collapse = ","))
    if (identical(header, belief_less_trial_header))
        stopf("%s: header is the one hrc experiment wrote before error_rate_belief existed; rerun the experiment with this hrc (expected %s)",
              path, paste(trial_header, collapse = ","))
    if (!identical(header, trial_header) && !identical(header, c(trial_header, study_trial_columns)))
        stopf("%s: header is not %s (hrc experiment; hrc study export adds %s)", path,
              paste(trial_header, collapse = ","), paste(study_trial_columns, collapse = ","))
    d <- utils::read.csv(path, colClasses = c(seed = "character", layout = "character",
                                              condition = "character", robot = "character",
                                              status = "character"))
    if (nrow(d) == 0) stopf("%s: no trials", path)
    if (!all(d$robot %in% robots)) stopf("%s: unknown robot %s", path, setdiff(d$robot, robots)[1])
    if (!all(d$condition %in% c("oracle", "bayesian")))
        stopf("%s: condition must be oracle or bayesian (the paper design), found %s", path,
              setdiff(d$condition, c("oracle", "bayesian"))[1])
    pred <- d$robot %in% c("oracle", "bayesian")
    if (any(d$robot[pred] != d$condition[pred]))
        stopf("%s: a predictive robot differs from its participant's condition", path)
    counts <- c("single_tasks", "robot_single", "human_single", "both_single", "robot_uncontested",
                "human_uncontested", "contested")
    for (v in c("completion_time", counts))
        if (any(!is.finite(d[[v]]))) stopf("%s: non-finite %s", path, v)
    # The counts must fit together (docs/model.md §7): a task contested by the
    # other agent is in the raw count, not the uncontested one; contested is
    # robot-won + human-won + both at once.
    line <- function(bad) 1 + which(bad)[1]
    bad <- d$robot_uncontested < 0 | d$robot_uncontested > d$robot_single |
        d$human_uncontested < 0 | d$human_uncontested > d$human_single
    if (any(bad)) stopf("%s: line %d: an uncontested count is negative or above its raw count", path, line(bad))
    bad <- d$contested != (d$robot_single - d$robot_uncontested) + (d$human_single - d$human_uncontested) + d$both_single
    if (any(bad)) stopf("%s: line %d: contested is not robot-won + human-won + both_single", path, line(bad))
    bad <- d$robot_single + d$human_single + d$both_single > d$single_tasks
    if (any(bad)) stopf("%s: line %d: more one-agent tasks completed than single_tasks", path, line(bad))
    d$adaptivity <- factor(ifelse(pred, "predictive", d$robot),
                           levels = c("fixed", "reactive", "predictive"))
    d$inference <- factor(d$condition, levels = c("oracle", "bayesian"))
    d$robot <- factor(d$robot, levels = robots)
    d$participant <- factor(d$participant)
    d$singles <- d$single_tasks
    d
}

# Per participant and robot: mean completion time over stimuli and the sums
# of one-agent tasks done by the robot (the paper's uncontested count and the
# raw count).
participant_means <- function(d) {
    key <- interaction(d$participant, d$adaptivity, drop = TRUE)
    first <- !duplicated(key)
    pm <- d[first, c("participant", "condition", "robot", "adaptivity", "inference")]
    per <- function(v, fun) as.numeric(tapply(d[[v]], key, fun)[as.character(key[first])])
    pm$completion_time <- per("completion_time", mean)
    for (v in task_measures) pm[[v]] <- per(v, sum)
    pm$trials <- per("completion_time", length)
    rownames(pm) <- NULL
    if (length(unique(pm$trials)) != 1)
        stopf("participants did not all do the same number of trials with every robot")
    pm
}

# With participants who do not differ (--beta-choice-spread 0, the blind
# human) the participant variance is often estimated as 0 (a singular fit):
# recorded, not printed.
fit_lmer <- function(pm, y) {
    f <- stats::as.formula(paste(y, "~ inference * adaptivity + (1 | participant)"))
    quiet_lmer(f, pm)
}

quiet_lmer <- function(f, data) {
    withCallingHandlers(lmerTest::lmer(f, data = data, REML = TRUE),
                        message = function(m) if (grepl("singular", conditionMessage(m))) invokeRestart("muffleMessage"))
}

variance_components <- function(m) {
    vc <- as.data.frame(lme4::VarCorr(m))
    sds <- stats::setNames(as.list(vc$sdcor), ifelse(vc$grp == "Residual", "residual_sd", paste0(vc$grp, "_sd")))
    c(sds, list(singular = lme4::isSingular(m)))
}

anova_table <- function(m) {
    a <- stats::anova(m, type = 3, ddf = "Satterthwaite")
    out <- lapply(rownames(a), function(r)
        list(numdf = a[r, "NumDF"], dendf = a[r, "DenDF"], F = a[r, "F value"], p = a[r, "Pr(>F)"]))
    names(out) <- rownames(a)
    out
}

# Contrast rows as a data frame: name, estimate, se, df, t, p (mvt-adjusted
# within the family), lower, upper (the unadjusted 95% CI: mvt-adjusted
# intervals need qmvt, ~10 s of CPU per family of 15, for little use here).
contrast_frame <- function(ct, names, family) {
    s <- summary(ct, infer = c(FALSE, TRUE), adjust = "mvt")
    q <- stats::qt(0.975, s$df)
    data.frame(contrast = names, estimate = s$estimate, se = s$SE, df = s$df, t = s$t.ratio,
               p = s$p.value, lower = s$estimate - q * s$SE, upper = s$estimate + q * s$SE,
               family = family, row.names = NULL, stringsAsFactors = FALSE)
}

# The paper's contrasts for one measure. sign = +1: "first minus second" as
# named for completion time (fixed-reactive: slower minus faster); the task
# counts name them the other way (reactive-fixed).
#  - the within-participant adaptivity contrast averaged over inference type:
#    pairwise among fixed, reactive, predictive (3 contrasts, mvt);
#  - the cell contrasts (reactive vs predictive within each condition, and
#    between conditions at every adaptivity level): all 15 pairwise
#    comparisons among the 6 adaptivity x inference cells, mvt. This family
#    reproduces the paper's adjusted p for the between-participant contrasts
#    (t = 1.528 -> p = 0.61 needs a family of that size).
paper_contrasts <- function(m, measure, seed) {
    emm_a <- suppressMessages(emmeans::emmeans(m, ~adaptivity, lmer.df = "satterthwaite"))
    emm_c <- emmeans::emmeans(m, ~ adaptivity * inference, lmer.df = "satterthwaite")
    # cells: 1 fixed:oracle 2 reactive:oracle 3 predictive:oracle
    #        4 fixed:bayesian 5 reactive:bayesian 6 predictive:bayesian
    cell <- function(i, j) { v <- numeric(6); v[i] <- 1; v[j] <- -1; v }
    pairs6 <- utils::combn(6, 2)
    lab <- c("fixed:oracle", "reactive:oracle", "predictive:oracle",
             "fixed:bayesian", "reactive:bayesian", "predictive:bayesian")
    fam15 <- lapply(seq_len(ncol(pairs6)), function(k) cell(pairs6[1, k], pairs6[2, k]))
    names(fam15) <- paste(lab[pairs6[1, ]], lab[pairs6[2, ]], sep = " - ")
    fam3 <- list(`fixed - reactive` = c(1, -1, 0), `fixed - predictive` = c(1, 0, -1),
                 `reactive - predictive` = c(0, 1, -1))
    set.seed(seed)
    a <- contrast_frame(emmeans::contrast(emm_a, fam3), names(fam3), "adaptivity (3 pairwise)")
    set.seed(seed)
    c15 <- contrast_frame(emmeans::contrast(emm_c, fam15), names(fam15), "cells (15 pairwise)")
    pick <- function(frame, name, new, sign) {
        r <- frame[frame$contrast == name, ]
        stopifnot(nrow(r) == 1)
        if (sign < 0) {
            r$estimate <- -r$estimate; r$t <- -r$t
            lo <- r$lower; r$lower <- -r$upper; r$upper <- -lo
        }
        r$source <- r$contrast
        r$contrast <- new
        r
    }
    if (measure == "completion_time") {
        out <- rbind(
            pick(a, "fixed - reactive", "fixed-reactive", +1),
            pick(c15, "reactive:oracle - predictive:oracle", "reactive-oracle", +1),
            pick(c15, "reactive:bayesian - predictive:bayesian", "reactive-bayesian", +1),
            pick(c15, "predictive:oracle - predictive:bayesian", "bayesian-oracle", -1),
            pick(c15, "fixed:oracle - fixed:bayesian", "fixed:bayesian-oracle", -1),
            pick(c15, "reactive:oracle - reactive:bayesian", "reactive:bayesian-oracle", -1))
    } else {
        out <- rbind(
            pick(a, "fixed - reactive", "reactive-fixed", -1),
            pick(c15, "reactive:oracle - predictive:oracle", "oracle-reactive", -1),
            pick(c15, "reactive:bayesian - predictive:bayesian", "bayesian-reactive", -1),
            pick(c15, "predictive:oracle - predictive:bayesian", "bayesian-oracle", -1),
            pick(c15, "fixed:oracle - fixed:bayesian", "fixed:bayesian-oracle", -1),
            pick(c15, "reactive:oracle - reactive:bayesian", "reactive:bayesian-oracle", -1))
    }
    rownames(out) <- NULL
    list(contrasts = out, families = rbind(a, c15))
}

# Competition rate per robot: contested / one-agent tasks, over all trials;
# and who completed the contested tasks (robot-won = robot_single -
# robot_uncontested, human-won likewise, both at the same instant).
competition_rates <- function(d) {
    out <- lapply(robots, function(r) {
        x <- d[d$robot == r, ]
        list(contested = sum(x$contested), single_tasks = sum(x$singles),
             rate = if (sum(x$singles) > 0) sum(x$contested) / sum(x$singles) else NA_real_,
             won_by_robot = sum(x$robot_single - x$robot_uncontested),
             won_by_human = sum(x$human_single - x$human_uncontested),
             both_single = sum(x$both_single))
    })
    names(out) <- robots
    out
}

# Error rate of the bayesian robot (paper, Manipulation checks): an
# intercept-only lmer with participants and stimuli as random effects; then
# stimuli as fixed effects (participants random) for the range across stimuli.
# `column` is the reading (docs/model.md §7.1): error_rate (the MAP goal is
# not the target) or error_rate_belief (the target's probability is below 0.5).
error_rate_models <- function(d, column = "error_rate") {
    b <- d[d$robot == "bayesian", ]
    if (nrow(b) == 0) stopf("no bayesian trials: the error rate needs the bayesian condition")
    b$error_rate <- b[[column]]
    if (any(!is.finite(b$error_rate))) {
        n <- sum(!is.finite(b$error_rate))
        warning(sprintf("%d bayesian trials without %s are left out", n, column), call. = FALSE)
        b <- b[is.finite(b$error_rate), ]
        if (nrow(b) == 0) return(NULL)
    }
    b$layout <- factor(b$layout)
    nl <- nlevels(b$layout)
    res <- list(trials = nrow(b), raw_mean = mean(b$error_rate), layouts = nl)
    if (nl >= 2) {
        m0 <- quiet_lmer(error_rate ~ 1 + (1 | participant) + (1 | layout), b)
    } else {
        m0 <- quiet_lmer(error_rate ~ 1 + (1 | participant), b)
    }
    res$variance <- variance_components(m0)
    co <- summary(m0, ddf = "Satterthwaite")$coefficients
    res$mean <- co[1, "Estimate"]
    res$se <- co[1, "Std. Error"]
    res$df <- co[1, "df"]
    res$t <- co[1, "t value"]
    res$p <- co[1, "Pr(>|t|)"]
    m1 <- quiet_lmer(error_rate ~ 0 + layout + (1 | participant), b)
    c1 <- summary(m1, ddf = "Satterthwaite")$coefficients
    per <- data.frame(layout = sub("^layout", "", rownames(c1)), estimate = c1[, "Estimate"],
                      se = c1[, "Std. Error"], row.names = NULL, stringsAsFactors = FALSE)
    per$raw_mean <- as.numeric(tapply(b$error_rate, b$layout, mean)[per$layout])
    res$per_layout <- per
    res$min <- min(per$estimate)
    res$min_layout <- per$layout[which.min(per$estimate)]
    res$min_se <- per$se[which.min(per$estimate)]
    res$max <- max(per$estimate)
    res$max_layout <- per$layout[which.max(per$estimate)]
    res$max_se <- per$se[which.max(per$estimate)]
    res
}

# Bootstrapped 95% CI of the mean (percentile), resampling participants.
boot_ci <- function(x, B = 1000) {
    n <- length(x)
    means <- vapply(seq_len(B), function(i) mean(x[sample.int(n, n, replace = TRUE)]), 0)
    stats::quantile(means, c(0.025, 0.975), names = FALSE)
}

# Everything one experiment gives: used by analyze.R and, per run, sweep.R.
analyze_trials <- function(d, seed) {
    pm <- participant_means(d)
    n_per <- table(pm$inference[pm$adaptivity == "fixed"])
    if (any(n_per < 2)) stopf("need at least 2 participants in each condition")
    res <- list(pm = pm, participants = nlevels(droplevels(d$participant)),
                failed = sum(d$status != "ok"), trials = nrow(d))
    for (y in measures) {
        m <- fit_lmer(pm, y)
        ct <- paper_contrasts(m, y, seed)
        res[[y]] <- list(model = m, anova = anova_table(m), contrasts = ct$contrasts,
                         families = ct$families, variance = variance_components(m))
    }
    res$competition <- competition_rates(d)
    res$error_rate <- error_rate_models(d)
    res$error_rate_belief <- error_rate_models(d, "error_rate_belief")
    # The participants' own human parameters (docs/model.md §8.2), one row each.
    pp <- d[!duplicated(d$participant), c("beta_choice", "bezier_b")]
    res$participant_params <- lapply(pp, function(x) {
        x <- x[is.finite(x)]
        if (length(x) == 0) return(list(n = 0))
        list(n = length(x), median = stats::median(x), min = min(x), max = max(x),
             sd_log = if (length(x) > 1 && all(x > 0)) stats::sd(log(x)) else NA_real_)
    })
    res
}
