# The paper's subjective analyses (Liu et al. 2016, Results, H3 and H4) of a
# study with people, from the files `hrc study export` writes
# (docs/study-analysis.md): preferences.csv, survey.csv, participants.csv.
#   Rscript scripts/analysis/study.R --study DIR --out OUT [--seed S]
#           [--trials-out FILE] [--label TEXT]
# Participants who failed an attention check or did not complete are
# excluded from everything (the paper excluded 32). --trials-out: also write
# DIR/trials.csv's rows of the included participants there (the H1/H2
# analysis, analyze.R, runs on that file). Writes OUT/study.json,
# OUT/study.md (blocks that fill_doc.R can paste into a page),
# OUT/preferences.png and OUT/survey.png. --label: the study's name in the
# tables and figures (default: DIR's name).
#
# Models (docs/results.md, "H3 and H4: the study's subjective measures"):
#  - H3, preferences over time: glmer(chosen ~ inference * adaptivity + trial
#    + trial:predictive + (1 | participant), binomial), one 0/1 row per robot
#    per question; Wald chi-square tests of each term's coefficients (type
#    III, R's default treatment coding, as car::Anova(type = 3)); emmeans
#    contrasts at the mean trial on the logit scale, mvt-adjusted.
#  - H3, final rankings: score 1 (most preferred), 2 (least), 1.5 (the other);
#    the paper's logistic model as a binomial of 2 trials, 2 (score - 1) =
#    [not chosen most] + [chosen least], glmer(~ inference * adaptivity +
#    (1 | participant)), Wald tests, Tukey; and the rank-ordered logit the
#    ranking supports (see docs/results.md for why both).
#  - H4: per participant, robot and scale the mean of its items (reversed
#    items as 8 - x); lmer(response ~ adaptivity * inference * measure +
#    (1 | participant)); anova() of the lmerTest fit (Satterthwaite);
#    emmeans contrasts averaged over measures, mvt-adjusted.

args <- commandArgs(trailingOnly = FALSE)
here <- dirname(normalizePath(sub("^--file=", "", args[grep("^--file=", args)][1])))
stopf <- function(...) stop(sprintf(...), call. = FALSE)

opts <- list(study = NULL, out = NULL, seed = "20160509", `trials-out` = NULL, label = NULL)
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (!(k %in% names(opts)) || i == length(a)) stopf("study.R: bad argument %s", a[i])
    opts[[k]] <- a[i + 1]
    i <- i + 2
}
if (is.null(opts$study) || is.null(opts$out)) stopf("study.R: --study and --out are required")
seed <- as.integer(opts$seed)

# ---- the export's formats (docs/study-analysis.md) ------------------------------
participants_header <- c("participant", "condition", "colours", "attention_colours_ok", "attention_final",
                         "completed", "bonus_cents", "completion_code", "created", "consented", "finished",
                         "session_seconds", "place", "ended", "end_reason", "platform_session")
# Exports of earlier hrc versions: before the places and ends, and before the session's times.
participants_headers_before <- list(participants_header[1:12], participants_header[1:8])
preferences_header <- c("participant", "condition", "block", "trial", "robot", "colour", "chosen")
survey_header <- c("participant", "condition", "robot", "colour", "scale", "item", "reversed", "response")
scale_items <- c(fluency = 2, contribution = 3, trust = 2, capability = 2, perceptiveness = 2)
reversed_items <- c(contribution = "1", perceptiveness = "2")
colour_names <- c("red", "blue", "yellow")
blocks <- 1:5

read_export <- function(name, header, also = list()) {
    path <- file.path(opts$study, name)
    if (!file.exists(path)) stopf("%s: no such file", path)
    first <- strsplit(readLines(path, n = 1, warn = FALSE), ",", fixed = TRUE)[[1]]
    if (!identical(first, header) && !any(vapply(also, identical, logical(1), first)))
        stopf("%s: header is not %s", path, paste(header, collapse = ","))
    d <- utils::read.csv(path, colClasses = "character", na.strings = character())
    attr(d, "path") <- path
    d
}
# Fails on the first row where bad is TRUE, naming file, line and value.
require_rows <- function(d, bad, what, column = NULL) {
    bad[is.na(bad)] <- TRUE
    if (any(bad)) {
        k <- which(bad)[1]
        stopf("%s: line %d: %s%s", attr(d, "path"), k + 1, what,
              if (is.null(column)) "" else sprintf(", got %s '%s'", column, d[[column]][k]))
    }
}
whole <- function(x, lo, hi) grepl("^[0-9]+$", x) & suppressWarnings(as.numeric(x)) >= lo & suppressWarnings(as.numeric(x)) <= hi

pa <- read_export("participants.csv", participants_header, participants_headers_before)
require_rows(pa, duplicated(pa$participant), "a participant listed twice", "participant")
require_rows(pa, !(pa$condition %in% c("oracle", "bayesian")), "condition must be oracle or bayesian", "condition")
# The attention answers are empty when not given (a participant who left before them).
for (v in c("attention_colours_ok", "attention_final"))
    require_rows(pa, !(pa[[v]] %in% c("0", "1", "")), sprintf("%s must be 0, 1 or empty", v), v)
require_rows(pa, !(pa$completed %in% c("0", "1")), "completed must be 0 or 1", "completed")
pa$included <- pa$attention_colours_ok == "1" & pa$attention_final == "1" & pa$completed == "1"
condition_of <- stats::setNames(pa$condition, pa$participant)
included <- pa$participant[pa$included]
if (sum(pa$included & pa$condition == "oracle") < 2 || sum(pa$included & pa$condition == "bayesian") < 2)
    stopf("%s: need at least 2 included participants in each condition", attr(pa, "path"))

# Rows of participants.csv's participants, in its condition, with robots of that condition.
check_common <- function(d) {
    require_rows(d, !(d$participant %in% pa$participant), "participant not in participants.csv", "participant")
    require_rows(d, d$condition != condition_of[d$participant], "condition differs from participants.csv", "condition")
    ok_robot <- d$robot %in% c("fixed", "reactive") | d$robot == d$condition
    require_rows(d, !ok_robot, "robot must be fixed, reactive or the participant's condition", "robot")
    require_rows(d, !(d$colour %in% colour_names), "colour must be red, blue or yellow", "colour")
}

pr <- read_export("preferences.csv", preferences_header)
check_common(pr)
require_rows(pr, !whole(pr$block, 1, 5), "block must be 1..5", "block")
require_rows(pr, !whole(pr$trial, 0, 1e6), "trial must be a whole number", "trial")
require_rows(pr, !(pr$chosen %in% c("0", "1")), "chosen must be 0 or 1", "chosen")
q <- paste(pr$participant, pr$block)
require_rows(pr, duplicated(paste(q, pr$robot)), "a robot twice in one question", "robot")
per_q <- tapply(seq_len(nrow(pr)), q, function(k) c(n = length(k), chosen = sum(pr$chosen[k] == "1"),
                                                       trials = length(unique(pr$trial[k]))))
bad_q <- vapply(per_q, function(x) x[["n"]] != 3 || x[["chosen"]] != 1 || x[["trials"]] != 1, TRUE)
require_rows(pr, q %in% names(per_q)[bad_q], "a question needs 3 rows (one per robot) with one trial and exactly one chosen = 1", "block")

sv <- read_export("survey.csv", survey_header)
check_common(sv)
likert <- sv$scale != "forced_choice"
require_rows(sv, !(sv$scale %in% c(names(scale_items), "forced_choice")),
             sprintf("scale must be one of %s, forced_choice", paste(names(scale_items), collapse = ", ")), "scale")
n_items <- ifelse(likert, scale_items[sv$scale], NA)
require_rows(sv, likert & !whole(sv$item, 1, n_items), "item is not a number of this scale's items", "item")
want_rev <- ifelse(likert & !is.na(reversed_items[sv$scale]) & sv$item == reversed_items[sv$scale], "1", "0")
require_rows(sv, sv$reversed != want_rev, "reversed must be 1 exactly for contribution 1 and perceptiveness 2", "reversed")
require_rows(sv, likert & !whole(sv$response, 1, 7), "a Likert response must be 1..7", "response")
require_rows(sv, !likert & !(sv$item %in% c("most", "least")), "a forced_choice item must be most or least", "item")
require_rows(sv, !likert & !(sv$response %in% c("0", "1")), "a forced_choice response must be 0 or 1", "response")
require_rows(sv, duplicated(paste(sv$participant, sv$robot, sv$scale, sv$item)), "a robot's item answered twice", "item")
fc <- sv[!likert, ]
fq <- paste(fc$participant, fc$item)
bad_fc <- tapply(fc$response, fq, function(x) length(x) != 3 || sum(x == "1") != 1)
fc_rows <- which(!likert)
require_rows(sv, seq_len(nrow(sv)) %in% fc_rows[fq %in% names(bad_fc)[bad_fc]],
             "a forced-choice question needs 3 rows (one per robot) with exactly one response 1", "item")

# The same colour per robot in both files, three colours per participant.
col_key <- unique(rbind(pr[, c("participant", "robot", "colour")], sv[, c("participant", "robot", "colour")]))
dup <- duplicated(col_key[, c("participant", "robot")]) | duplicated(col_key[, c("participant", "colour")])
if (any(dup)) stopf("%s: participant %s: robots and colours do not pair one to one in preferences.csv and survey.csv",
                    opts$study, col_key$participant[which(dup)[1]])

# Included participants must have answered everything.
for (p in included) {
    b <- sort(as.integer(unique(pr$block[pr$participant == p])))
    if (!identical(b, blocks)) stopf("%s: participant %s completed but answered the preference question of blocks %s (want 1..5)",
                                     attr(pr, "path"), p, paste(b, collapse = ","))
    n <- sum(sv$participant == p & likert)
    m <- sum(sv$participant == p & !likert)
    if (n != 3 * sum(scale_items) || m != 6)
        stopf("%s: participant %s completed but has %d Likert rows (want %d) and %d forced-choice rows (want 6)",
              attr(sv, "path"), p, n, 3 * sum(scale_items), m)
}
most <- fc[fc$item == "most" & fc$response == "1", c("participant", "robot")]
least <- fc[fc$item == "least" & fc$response == "1", c("participant", "robot")]
same <- merge(most, least, by = "participant")
same <- same[same$robot.x == same$robot.y, ]
if (nrow(same) > 0) stopf("%s: participant %s chose the same robot as most and least preferred", attr(sv, "path"), same$participant[1])

# ---- the included participants' data -------------------------------------------
# The packages load only now, so that a bad export fails fast.
source(file.path(here, "common.R"))
suppressPackageStartupMessages({
    library(ggplot2)
    library(jsonlite)
})
factors <- function(d) {
    d$adaptivity <- factor(ifelse(d$robot %in% c("oracle", "bayesian"), "predictive", d$robot),
                           levels = c("fixed", "reactive", "predictive"))
    d$inference <- factor(d$condition, levels = c("oracle", "bayesian"))
    d$participant <- factor(d$participant, levels = included)
    d
}
prefs <- factors(pr[pr$participant %in% included, ])
prefs$trial <- as.numeric(prefs$trial)
prefs$chosen <- as.numeric(prefs$chosen)
sv_in <- sv[sv$participant %in% included, ]
lk <- sv_in[sv_in$scale != "forced_choice", ]
lk$value <- ifelse(lk$reversed == "1", 8 - as.numeric(lk$response), as.numeric(lk$response))
sc <- stats::aggregate(value ~ participant + condition + robot + scale, data = lk, FUN = mean)
names(sc)[names(sc) == "value"] <- "response"
sc <- factors(sc)
sc$measure <- factor(sc$scale, levels = names(scale_items))
fc_in <- factors(sv_in[sv_in$scale == "forced_choice", ])
rk <- fc_in[fc_in$item == "most", c("participant", "condition", "robot", "adaptivity", "inference")]
is_most <- paste(rk$participant, rk$robot) %in% paste(most$participant, most$robot)
is_least <- paste(rk$participant, rk$robot) %in% paste(least$participant, least$robot)
rk$score <- ifelse(is_most, 1, ifelse(is_least, 2, 1.5))
rk$badness <- as.integer(!is_most) + as.integer(is_least)   # 2 (score - 1)

# ---- the paper's numbers (its Results, H3 and H4) ----------------------------------
paper_study <- list(
    participants = list(recruited = 234, excluded_attention = 32, excluded_error = 6, included = 196),
    preferences = list(
        wald = list(adaptivity = list(df = 2, chisq = 16.7184, p = "<0.001"),
                    trial = list(df = 1, chisq = 5.1104, p = "<0.05"),
                    `adaptivity:trial` = list(df = 1, chisq = 9.2493, p = "<0.01"),
                    inference = list(df = 1, chisq = 1.457, p = "0.23"),
                    `inference:adaptivity` = list(df = 2, chisq = 7.7208, p = "<0.05")),
        coefficients = list(trial = list(estimate = -0.022, se = 0.0095, z = -2.261, p = "<0.05"),
                            `trial:predictive` = list(estimate = 0.036, se = 0.0120, z = 3.017, p = "<0.01")),
        contrasts = list(`fixed-reactive` = list(z = -5.23, p = "<0.001"),
                         `oracle-reactive` = list(z = 11.86, p = "<0.001"),
                         `bayesian-reactive` = list(z = 6.95, p = "<0.001"),
                         `fixed:oracle-bayesian` = list(z = 0.40, p = "0.998"),
                         `reactive:oracle-bayesian` = list(z = -2.93, p = "<0.05"),
                         `predictive:oracle-bayesian` = list(z = 2.52, p = "0.098"))),
    rankings = list(
        wald = list(adaptivity = list(df = 2, chisq = 52.352, p = "<0.001"),
                    inference = list(df = 1, chisq = 1.149, p = "0.28"),
                    `inference:adaptivity` = list(df = 2, chisq = 3.582, p = "0.17")),
        contrasts = list(`reactive-fixed` = list(z = 5.092, p = "<0.001"),
                         `predictive-reactive` = list(z = 5.634, p = "<0.001"))),
    survey = list(
        anova = list(adaptivity = list(numdf = 2, dendf = 2730, F = 543.18, p = "<0.001"),
                     measure = list(numdf = 4, dendf = 2730, F = 5.28, p = "<0.001"),
                     inference = list(numdf = 2, dendf = 195, F = 0.08, p = "0.78"),
                     `adaptivity:inference` = list(numdf = 2, dendf = 2730, F = 17.17, p = "<0.001"),
                     `inference:measure` = list(numdf = 4, dendf = 2730, F = 0.14, p = "0.97"),
                     `adaptivity:measure` = list(numdf = 8, dendf = 2730, F = 0.38, p = "0.93"),
                     `adaptivity:inference:measure` = list(numdf = 8, dendf = 2730, F = 0.14, p = "0.997")),
        contrasts = list(`reactive-fixed` = list(estimate = 0.72, se = 0.058, df = 2730, t = 12.415, p = "<0.001"),
                         `oracle-reactive` = list(estimate = 1.44, se = 0.082, df = 2730, t = 17.568, p = "<0.001"),
                         `bayesian-reactive` = list(estimate = 0.91, se = 0.083, df = 2730, t = 11.064, p = "<0.001"),
                         `oracle-bayesian` = list(estimate = 0.36, se = 0.112, df = 470.31, t = 3.267, p = "<0.05"))))

# ---- shared pieces --------------------------------------------------------------
# Wald chi-square test of each term's coefficients (all of them zero), in the
# model's own (treatment) coding: car::Anova(type = 3)'s test. The paper's trial
# test is the square of its trial coefficient's z (2.261^2 = 5.11), which is
# this test, not type II.
wald_type3 <- function(beta, V, assign, labels, names = labels) {
    out <- lapply(seq_along(labels), function(t) {
        k <- which(assign == t)
        b <- beta[k]
        chisq <- as.numeric(t(b) %*% solve(V[k, k, drop = FALSE], b))
        list(df = length(k), chisq = chisq, p = stats::pchisq(chisq, length(k), lower.tail = FALSE))
    })
    stats::setNames(out, names)
}
glmer_wald <- function(m, names = NULL) {
    X <- lme4::getME(m, "X")
    labels <- attr(stats::terms(m, fixed.only = TRUE), "term.labels")
    wald_type3(lme4::fixef(m), as.matrix(stats::vcov(m)), attr(X, "assign"), labels, if (is.null(names)) labels else names)
}
quiet <- function(expr) withCallingHandlers(expr, message = function(m) if (grepl("singular", conditionMessage(m))) invokeRestart("muffleMessage"))

# Contrast rows from emmeans: estimate, se, df (Inf for z tests), statistic, p
# (adjusted within its family), unadjusted 95% CI.
contrast_rows <- function(ct, names, family, adjust) {
    set.seed(seed)
    s <- as.data.frame(summary(ct, infer = c(FALSE, TRUE), adjust = adjust))
    stat <- if ("z.ratio" %in% names(s)) s$z.ratio else s$t.ratio
    df <- if ("df" %in% names(s)) s$df else rep(Inf, nrow(s))
    q <- stats::qt(0.975, df)
    data.frame(contrast = names, estimate = s$estimate, se = s$SE, df = df, statistic = stat, p = s$p.value,
               lower = s$estimate - q * s$SE, upper = s$estimate + q * s$SE,
               family = family, adjust = adjust, source = names, row.names = NULL, stringsAsFactors = FALSE)
}
# The 6 adaptivity x inference cells (adaptivity fastest) and the two
# families the H1/H2 contrasts use (common.R): the 3 pairwise adaptivity
# contrasts averaged over inference type, and all 15 pairwise cell contrasts.
cell_labels <- c("fixed:oracle", "reactive:oracle", "predictive:oracle", "fixed:bayesian", "reactive:bayesian", "predictive:bayesian")
families <- function(emm_cells, adjust = "mvt") {
    emm_a <- suppressMessages(emmeans::emmeans(emm_cells, ~adaptivity))
    cell <- function(i, j) { v <- numeric(6); v[i] <- 1; v[j] <- -1; v }
    pairs6 <- utils::combn(6, 2)
    fam15 <- lapply(seq_len(ncol(pairs6)), function(k) cell(pairs6[1, k], pairs6[2, k]))
    names(fam15) <- paste(cell_labels[pairs6[1, ]], cell_labels[pairs6[2, ]], sep = " - ")
    fam3 <- list(`fixed - reactive` = c(1, -1, 0), `fixed - predictive` = c(1, 0, -1), `reactive - predictive` = c(0, 1, -1))
    rbind(contrast_rows(emmeans::contrast(emm_a, fam3), names(fam3), "adaptivity (3 pairwise)", adjust),
          contrast_rows(emmeans::contrast(emm_cells, fam15), names(fam15), "cells (15 pairwise)", adjust))
}
# One row of a family under a new name, sign-flipped when sign < 0.
pick <- function(frame, name, new, sign = 1) {
    r <- frame[frame$contrast == name, ]
    stopifnot(nrow(r) == 1)
    if (sign < 0) {
        r$estimate <- -r$estimate; r$statistic <- -r$statistic
        lo <- r$lower; r$lower <- -r$upper; r$upper <- -lo
    }
    r$source <- r$contrast
    r$contrast <- new
    r
}
# A reference grid of the 6 cells from a model's coefficients and cell rows of
# its design matrix (for models emmeans cannot rebuild itself).
cells_grid <- function(beta, V, X) {
    emmeans::emmobj(beta, V, levels = list(adaptivity = c("fixed", "reactive", "predictive"),
                                           inference = c("oracle", "bayesian")), linfct = X, df = Inf)
}
cells_frame <- function() {
    g <- expand.grid(adaptivity = factor(c("fixed", "reactive", "predictive"), levels = c("fixed", "reactive", "predictive")),
                     inference = factor(c("oracle", "bayesian"), levels = c("oracle", "bayesian")))
    g
}

# ---- H3: preferences over time ------------------------------------------------------
# The paper's adaptivity x trial interaction has 1 df and a coefficient "of
# trial and the predictive robot": trial interacts with the predictive robot
# only (the fixed and reactive robots share the trial slope).
prefs$trial_predictive <- prefs$trial * (prefs$adaptivity == "predictive")
m_pref <- quiet(lme4::glmer(chosen ~ inference * adaptivity + trial + trial_predictive + (1 | participant),
                            data = prefs, family = stats::binomial,
                            control = lme4::glmerControl(optimizer = "bobyqa")))
stopifnot(identical(attr(stats::terms(m_pref, fixed.only = TRUE), "term.labels"),
                    c("inference", "adaptivity", "trial", "trial_predictive", "inference:adaptivity")))
pref_wald <- glmer_wald(m_pref, c("inference", "adaptivity", "trial", "adaptivity:trial", "inference:adaptivity"))
co <- summary(m_pref)$coefficients
pref_coef <- lapply(c(trial = "trial", `trial:predictive` = "trial_predictive"), function(k)
    list(estimate = co[k, "Estimate"], se = co[k, "Std. Error"], z = co[k, "z value"], p = co[k, "Pr(>|z|)"]))
g <- cells_frame()
g$trial <- mean(prefs$trial)
g$trial_predictive <- g$trial * (g$adaptivity == "predictive")
Xg <- stats::model.matrix(~ inference * adaptivity + trial + trial_predictive, g)
stopifnot(identical(colnames(Xg), names(lme4::fixef(m_pref))))
fam_pref <- families(cells_grid(lme4::fixef(m_pref), as.matrix(stats::vcov(m_pref)), Xg))
pref_contrasts <- rbind(
    pick(fam_pref, "fixed - reactive", "fixed-reactive"),
    pick(fam_pref, "reactive:oracle - predictive:oracle", "oracle-reactive", -1),
    pick(fam_pref, "reactive:bayesian - predictive:bayesian", "bayesian-reactive", -1),
    pick(fam_pref, "fixed:oracle - fixed:bayesian", "fixed:oracle-bayesian"),
    pick(fam_pref, "reactive:oracle - reactive:bayesian", "reactive:oracle-bayesian"),
    pick(fam_pref, "predictive:oracle - predictive:bayesian", "predictive:oracle-bayesian"))

# ---- H3: final rankings ------------------------------------------------------------
# The paper's model: a logistic model of the score. 2 (score - 1) counts two
# events (not chosen most, chosen least), so it is a binomial of 2 trials.
m_rank <- quiet(lme4::glmer(cbind(badness, 2 - badness) ~ inference * adaptivity + (1 | participant),
                            data = rk, family = stats::binomial, control = lme4::glmerControl(optimizer = "bobyqa")))
rank_wald <- glmer_wald(m_rank)
set.seed(seed)
emm_rank <- suppressMessages(emmeans::emmeans(m_rank, ~adaptivity))
# Tukey's HSD over the one set of pairwise comparisons (emmeans' pairs); the
# rows are renamed so that a positive estimate means the first robot named is
# preferred (a lower score).
tukey_pairs <- function(emm, sign) {
    fam <- contrast_rows(pairs(emm), c("fixed - reactive", "fixed - predictive", "reactive - predictive"),
                         "adaptivity (3 pairwise)", "tukey")
    rbind(pick(fam, "fixed - reactive", "reactive-fixed", sign),
          pick(fam, "reactive - predictive", "predictive-reactive", sign),
          pick(fam, "fixed - predictive", "predictive-fixed", sign))
}
rank_contrasts <- tukey_pairs(emm_rank, +1)

# The rank-ordered (exploded) logit: the most preferred robot is chosen from
# the three with probability softmax(u), then the better of the other two
# with softmax over those; fitted as the equivalent Poisson model with one
# intercept per choice set. u = adaptivity + adaptivity x inference; an
# inference main effect cannot change a ranking within a participant.
stage <- function(k, set) {
    x <- rk[k, ]
    x$y <- as.integer(if (set == 1) x$score == 1 else x$score == 1.5)
    x$set <- paste(x$participant, set)
    x
}
ro <- do.call(rbind, c(lapply(split(seq_len(nrow(rk)), rk$participant), function(k) stage(k, 1)),
                       lapply(split(seq_len(nrow(rk)), rk$participant), function(k) stage(k[rk$score[k] > 1], 2))))
ro$reactive <- as.numeric(ro$adaptivity == "reactive")
ro$predictive <- as.numeric(ro$adaptivity == "predictive")
ro$bayes <- as.numeric(ro$inference == "bayesian")
m_rol <- stats::glm(y ~ 0 + factor(set) + reactive + predictive + reactive:bayes + predictive:bayes,
                    family = stats::poisson, data = ro)
ub <- stats::coef(m_rol)[c("reactive", "predictive", "reactive:bayes", "predictive:bayes")]
uV <- stats::vcov(m_rol)[names(ub), names(ub)]
rol_wald <- wald_type3(ub, uV, c(1, 1, 2, 2), c("adaptivity", "inference:adaptivity"))
gX <- with(cells_frame(), cbind(reactive = adaptivity == "reactive", predictive = adaptivity == "predictive",
                                 `reactive:bayes` = (adaptivity == "reactive") * (inference == "bayesian"),
                                 `predictive:bayes` = (adaptivity == "predictive") * (inference == "bayesian")) * 1)
rol_grid <- cells_grid(ub, uV, gX)
emm_rol <- suppressMessages(emmeans::emmeans(rol_grid, ~adaptivity))
rol_contrasts <- rbind(
    tukey_pairs(emm_rol, -1),
    contrast_rows(emmeans::contrast(rol_grid, list(`oracle-bayesian` = c(0, 0, 1, 0, 0, -1))), "oracle-bayesian",
                  "predictive robots between conditions", "none"))

# ---- H4: the survey scales ------------------------------------------------------------
m_sv <- quiet(lmerTest::lmer(response ~ adaptivity * inference * measure + (1 | participant), data = sc, REML = TRUE))
sv_anova <- anova_table(m_sv)
emm_sv <- suppressMessages(emmeans::emmeans(m_sv, ~ adaptivity * inference, lmer.df = "satterthwaite"))
fam_sv <- families(emm_sv)
sv_contrasts <- rbind(
    pick(fam_sv, "fixed - reactive", "reactive-fixed", -1),
    pick(fam_sv, "reactive:oracle - predictive:oracle", "oracle-reactive", -1),
    pick(fam_sv, "reactive:bayesian - predictive:bayesian", "bayesian-reactive", -1),
    pick(fam_sv, "predictive:oracle - predictive:bayesian", "oracle-bayesian"))

# ---- study.json --------------------------------------------------------------------
rows_json <- function(ct, paper_ct) {
    out <- lapply(seq_len(nrow(ct)), function(k) {
        r <- ct[k, ]
        list(estimate = r$estimate, se = r$se, df = if (is.finite(r$df)) r$df else NULL, statistic = r$statistic,
             p = r$p, ci95_unadjusted = c(r$lower, r$upper), p_adjust = sprintf("%s over %s", r$adjust, r$family),
             emmeans_contrast = r$source, paper = paper_ct[[r$contrast]])
    })
    stats::setNames(out, ct$contrast)
}
with_paper <- function(x, pp) stats::setNames(lapply(names(x), function(n) c(x[[n]], list(paper = pp[[n]]))), names(x))
variance_components_glmer <- function(m) {
    v <- as.data.frame(lme4::VarCorr(m))
    list(participant_sd = v$sdcor[v$grp == "participant"], singular = lme4::isSingular(m))
}
reasons <- list(
    failed_colour_check = pa$participant[pa$attention_colours_ok != "1"],
    failed_final_check = pa$participant[pa$attention_final != "1"],
    not_completed = pa$participant[pa$completed != "1"])
participants_json <- list(
    listed = nrow(pa), included = length(included),
    included_oracle = sum(pa$included & pa$condition == "oracle"),
    included_bayesian = sum(pa$included & pa$condition == "bayesian"),
    excluded = pa$participant[!pa$included], excluded_because = reasons,
    paper = paper_study$participants)
study <- list(
    study = opts$study, analysis_seed = seed, participants = participants_json,
    preferences = list(
        model = "glmer(chosen ~ inference * adaptivity + trial + trial:predictive + (1 | participant), binomial); Wald chi-square (type III, treatment coding); contrasts at the mean trial, logit scale, mvt",
        rows = nrow(prefs), mean_trial = mean(prefs$trial), variance = variance_components_glmer(m_pref),
        wald = with_paper(pref_wald, paper_study$preferences$wald),
        coefficients = with_paper(pref_coef, paper_study$preferences$coefficients),
        contrasts = rows_json(pref_contrasts, paper_study$preferences$contrasts),
        proportions = lapply(split(prefs, list(prefs$inference, prefs$adaptivity, prefs$trial), drop = TRUE),
                             function(x) mean(x$chosen))),
    rankings = list(
        paper_model = list(
            model = "glmer(cbind(2 (score - 1), 2 - 2 (score - 1)) ~ inference * adaptivity + (1 | participant), binomial); Wald chi-square (type III); Tukey over the 3 adaptivity contrasts (positive: the first robot is preferred)",
            variance = variance_components_glmer(m_rank),
            wald = with_paper(rank_wald, paper_study$rankings$wald),
            contrasts = rows_json(rank_contrasts, paper_study$rankings$contrasts)),
        rank_ordered_logit = list(
            model = "rank-ordered logit (most preferred of 3, then the better of 2), utility ~ adaptivity + adaptivity:inference; Wald chi-square; Tukey over the 3 adaptivity contrasts of utility averaged over conditions",
            wald = rol_wald, contrasts = rows_json(rol_contrasts, list())),
        mean_score = lapply(split(rk$score, list(rk$inference, rk$adaptivity)), mean)),
    survey = list(
        model = "lmer(response ~ adaptivity * inference * measure + (1 | participant)), response = the mean of a scale's items (reversed: 8 - x); lmerTest anova (type III, Satterthwaite); emmeans contrasts averaged over measures, mvt",
        rows = nrow(sc), variance = variance_components(m_sv),
        anova = with_paper(sv_anova, paper_study$survey$anova),
        contrasts = rows_json(sv_contrasts, paper_study$survey$contrasts),
        means = lapply(split(sc$response, list(sc$inference, sc$adaptivity, sc$measure)), mean)),
    paper = paper_study)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)
writeLines(jsonlite::toJSON(study, auto_unbox = TRUE, pretty = TRUE, digits = I(6), na = "null", null = "null"),
           file.path(opts$out, "study.json"))

# ---- study.md: named blocks --------------------------------------------------------
f <- function(x, d = 2) ifelse(is.null(x) | is.na(x), "-", formatC(x, format = "f", digits = d))
fd <- function(x) ifelse(!is.finite(x), "-", ifelse(abs(x - round(x)) < 0.05, sprintf("%d", as.integer(round(x))), formatC(x, format = "f", digits = 1)))
fp <- function(p) ifelse(is.na(p), "-", ifelse(p < 0.001, "< 0.001", paste("=", formatC(p, format = "f", digits = 3))))
paper_p <- function(p) if (grepl("^<", p)) sub("^<", "< ", p) else paste("=", p)
block <- function(name, body) c(sprintf("<!-- begin generated %s -->", name), body, sprintf("<!-- end generated %s -->", name), "")
label <- if (is.null(opts$label)) basename(normalizePath(opts$study)) else opts$label
head2 <- function(what) c(sprintf("| %s | paper | this study (%s) |", what, label), "| --- | --- | --- |")
stat_cell <- function(r, z = TRUE) {
    if (z) sprintf("%s +/- %s, z = %s, p %s", f(r$estimate), f(r$se, 3), f(r$statistic), fp(r$p))
    else sprintf("%s +/- %s, t(%s) = %s, p %s", f(r$estimate), f(r$se, 3), fd(r$df), f(r$statistic), fp(r$p))
}
wald_rows <- function(w, pp) {
    out <- head2("Wald test")
    for (n in names(w)) {
        p0 <- pp[[n]]
        out <- c(out, sprintf("| %s | %s | chi2(%d) = %s, p %s |", n,
                              if (is.null(p0)) "-" else sprintf("chi2(%d) = %s, p %s", p0$df, f(p0$chisq), paper_p(p0$p)),
                              w[[n]]$df, f(w[[n]]$chisq), fp(w[[n]]$p)))
    }
    out
}
z_rows <- function(ct, pp, what) {
    out <- head2(what)
    for (k in seq_len(nrow(ct))) {
        p0 <- pp[[ct$contrast[k]]]
        out <- c(out, sprintf("| %s | %s | %s |", ct$contrast[k],
                              if (is.null(p0)) "-" else sprintf("z = %s, p %s", f(p0$z), paper_p(p0$p)), stat_cell(ct[k, ])))
    }
    out
}
excl <- vapply(names(reasons), function(n) sprintf("%s %d", gsub("_", " ", n), length(reasons[[n]])), "")
part_lines <- c(
    "| | paper | this study |", "| --- | --- | --- |",
    sprintf("| participants | 234 recruited | %d in participants.csv |", nrow(pa)),
    sprintf("| excluded | 32 failed the attention checks, 6 experimental error | %d (%s; a participant can fail more than one) |",
            sum(!pa$included), paste(excl, collapse = ", ")),
    sprintf("| analysed (oracle / bayesian) | 196 | %d (%d / %d) |", length(included),
            participants_json$included_oracle, participants_json$included_bayesian))
coef_lines <- c(head2("coefficient [log-odds per trial]"),
                vapply(names(pref_coef), function(n) {
                    p0 <- paper_study$preferences$coefficients[[n]]
                    r <- pref_coef[[n]]
                    sprintf("| %s | %s +/- %s, z = %s, p %s | %s +/- %s, z = %s, p %s |", n, f(p0$estimate, 3), f(p0$se, 4), f(p0$z, 3),
                            paper_p(p0$p), f(r$estimate, 3), f(r$se, 4), f(r$z, 3), fp(r$p))
                }, ""))
sv_rows <- c(head2("contrast [Likert points]"),
             vapply(seq_len(nrow(sv_contrasts)), function(k) {
                 r <- sv_contrasts[k, ]
                 p0 <- paper_study$survey$contrasts[[r$contrast]]
                 sprintf("| %s | %s +/- %s, t(%s) = %s, p %s | %s |", r$contrast, f(p0$estimate), f(p0$se, 3), fd(p0$df), f(p0$t),
                         paper_p(p0$p), stat_cell(r, z = FALSE))
             }, ""))
an_rows <- c(head2("F test"),
             vapply(names(sv_anova), function(n) {
                 p0 <- paper_study$survey$anova[[n]]
                 r <- sv_anova[[n]]
                 sprintf("| %s | %s | F(%d, %s) = %s, p %s |", n,
                         if (is.null(p0)) "-" else sprintf("F(%d, %d) = %s, p %s", p0$numdf, p0$dendf, f(p0$F), paper_p(p0$p)),
                         r$numdf, fd(r$dendf), f(r$F), fp(r$p))
             }, ""))
rol_rows <- c("| rank-ordered logit | this study |", "| --- | --- |",
              vapply(names(rol_wald), function(n) sprintf("| %s | chi2(%d) = %s, p %s |", n, rol_wald[[n]]$df, f(rol_wald[[n]]$chisq), fp(rol_wald[[n]]$p)), ""),
              vapply(seq_len(nrow(rol_contrasts)), function(k) sprintf("| %s [utility] | %s |", rol_contrasts$contrast[k], stat_cell(rol_contrasts[k, ])), ""))
lines <- c("<!-- written by scripts/analysis/study.R; do not edit. Blocks for fill_doc.R -->", "",
           block("study-participants", part_lines),
           block("study-preferences", c(wald_rows(pref_wald, paper_study$preferences$wald), "", coef_lines, "",
                                        z_rows(pref_contrasts, paper_study$preferences$contrasts, "contrast [log-odds at the mean trial]"))),
           block("study-rankings", c(wald_rows(rank_wald, paper_study$rankings$wald), "",
                                     z_rows(rank_contrasts, paper_study$rankings$contrasts, "contrast [log-odds of a worse score, Tukey]"), "",
                                     rol_rows)),
           block("study-survey", c(sv_rows, "", an_rows)))
writeLines(lines, file.path(opts$out, "study.md"))

# ---- figures -----------------------------------------------------------------------
theme_set(theme_bw(base_size = 12) + theme(legend.position = "top", plot.subtitle = element_text(size = 9.5, colour = "grey25")))
pp <- stats::aggregate(chosen ~ inference + adaptivity + trial, data = prefs, FUN = mean)
pp$n <- stats::aggregate(chosen ~ inference + adaptivity + trial, data = prefs, FUN = length)$chosen
pp$se <- sqrt(pp$chosen * (1 - pp$chosen) / pp$n)
pp$condition <- factor(paste(pp$inference, "condition"), levels = c("oracle condition", "bayesian condition"))
p1 <- ggplot(pp, aes(trial, chosen, colour = adaptivity)) +
    geom_line() + geom_point() +
    geom_errorbar(aes(ymin = chosen - 1.96 * se, ymax = chosen + 1.96 * se), width = 1.2) +
    facet_wrap(~condition) + scale_x_continuous(breaks = sort(unique(pp$trial))) +
    labs(x = "trials completed when asked", y = "proportion choosing the robot", colour = NULL,
         title = sprintf("Preferred robot as a function of trial (%s)", label),
         subtitle = sprintf("%d participants; error bars: +/- 1.96 binomial SE", length(included)))
ggsave(file.path(opts$out, "preferences.png"), p1, width = 8, height = 4.4, dpi = 110)
sm <- stats::aggregate(response ~ inference + adaptivity + measure, data = sc, FUN = mean)
sm$se <- stats::aggregate(response ~ inference + adaptivity + measure, data = sc, FUN = function(x) stats::sd(x) / sqrt(length(x)))$response
sm$condition <- factor(paste(sm$inference, "condition"), levels = c("oracle condition", "bayesian condition"))
dodge <- position_dodge(width = 0.8)
p2 <- ggplot(sm, aes(measure, response, fill = adaptivity)) +
    geom_col(position = dodge, width = 0.75) +
    geom_errorbar(aes(ymin = response - 1.96 * se, ymax = response + 1.96 * se), position = dodge, width = 0.25) +
    facet_wrap(~condition) + coord_cartesian(ylim = c(1, 7)) +
    labs(x = NULL, y = "mean rating (1-7)", fill = NULL, title = sprintf("Survey scales per robot (%s)", label),
         subtitle = "per participant the mean of a scale's items (reversed items as 8 - x); error bars: +/- 1.96 SE")
ggsave(file.path(opts$out, "survey.png"), p2, width = 10.5, height = 4.4, dpi = 110)

# ---- the included participants' trials (for analyze.R) ---------------------------------
if (!is.null(opts$`trials-out`)) {
    path <- file.path(opts$study, "trials.csv")
    if (!file.exists(path)) stopf("%s: no such file", path)
    lines_t <- readLines(path, warn = FALSE)
    td <- utils::read.csv(path, colClasses = "character")
    attr(td, "path") <- path
    if (!all(c("participant", "condition") %in% names(td))) stopf("%s: no participant and condition columns", path)
    require_rows(td, !(td$participant %in% pa$participant), "participant not in participants.csv", "participant")
    require_rows(td, td$condition != condition_of[td$participant], "condition differs from participants.csv", "condition")
    missing <- setdiff(included, td$participant)
    if (length(missing) > 0) stopf("%s: included participant %s has no trials", path, missing[1])
    # The file's own lines, so that the kept rows are byte for byte the export's.
    writeLines(c(lines_t[1], lines_t[-1][td$participant %in% included]), opts$`trials-out`)
}
cat(sprintf("study.R: %d participants analysed, %d excluded; wrote %s/{study.json,study.md,preferences.png,survey.png}\n",
            length(included), sum(!pa$included), opts$out), file = stderr())
