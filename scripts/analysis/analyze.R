# The paper's objective analysis of an `hrc experiment --design paper` run.
#   Rscript scripts/analysis/analyze.R --trials trials.csv --out DIR
#           [--optimal optimal.csv] [--contested contested.csv] [--seed S] [--boot B]
#           [--paper-stimuli yes|no]
# --optimal: CSV layout,optimal (each stimulus's optimal makespan, from
# `hrc allocate --allocator search`); its mean is the completion-time figure's
# axis floor. --contested: contested.R's replay (who wins the contested
# tasks), reported beside the sensitivity of the robot's task count. Writes DIR/summary.json, DIR/tables.md, DIR/completion_time.png,
# DIR/robot_single.png, DIR/error_rate.png and DIR/sessionInfo.txt.

args <- commandArgs(trailingOnly = FALSE)
here <- dirname(normalizePath(sub("^--file=", "", args[grep("^--file=", args)][1])))
source(file.path(here, "common.R"))
suppressPackageStartupMessages({
    library(ggplot2)
    library(jsonlite)
})

opts <- list(trials = NULL, out = NULL, optimal = NULL, contested = NULL, seed = 20160509L, boot = 1000L,
             `paper-stimuli` = "yes")
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (!(k %in% names(opts)) || i == length(a)) stopf("analyze.R: bad argument %s", a[i])
    opts[[k]] <- a[i + 1]
    i <- i + 2
}
if (is.null(opts$trials) || is.null(opts$out)) stopf("analyze.R: --trials and --out are required")
seed <- as.integer(opts$seed)
B <- as.integer(opts$boot)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)

d <- read_trials(opts$trials)
res <- analyze_trials(d, seed)
pm <- res$pm
layouts <- sort(unique(d$layout))
singles_per_participant <- sum(tapply(d$singles, d$layout, function(x) x[1]))

optimal <- NULL
if (!is.null(opts$optimal)) {
    optimal <- utils::read.csv(opts$optimal, colClasses = c(layout = "character"))
    if (!identical(names(optimal), c("layout", "optimal"))) stopf("%s: header is not layout,optimal", opts$optimal)
    if (!setequal(optimal$layout, layouts)) stopf("%s: its layouts are not the trials' layouts", opts$optimal)
}

winners <- NULL
if (!is.null(opts$contested)) {
    winners <- utils::read.csv(opts$contested, colClasses = c(robot = "character"))
    if (!identical(names(winners), c("robot", "trials", "contested", "won_by_robot", "won_by_human")))
        stopf("%s: header is not robot,trials,contested,won_by_robot,won_by_human", opts$contested)
}

# ---- per-robot means with bootstrapped CIs (participants resampled) -------
cells <- expand.grid(adaptivity = levels(pm$adaptivity), inference = levels(pm$inference),
                     stringsAsFactors = FALSE)
set.seed(seed)
cell_stats <- do.call(rbind, lapply(seq_len(nrow(cells)), function(k) {
    x <- pm[pm$adaptivity == cells$adaptivity[k] & pm$inference == cells$inference[k], ]
    ci_t <- boot_ci(x$completion_time, B)
    ci_s <- boot_ci(x$robot_single, B)
    data.frame(adaptivity = cells$adaptivity[k], inference = cells$inference[k],
               robot = as.character(x$robot[1]), n = nrow(x),
               completion_time = mean(x$completion_time), ct_lower = ci_t[1], ct_upper = ci_t[2],
               robot_single = mean(x$robot_single), rs_lower = ci_s[1], rs_upper = ci_s[2],
               stringsAsFactors = FALSE)
}))

# ---- summary.json ---------------------------------------------------------
num <- function(x) if (is.null(x) || length(x) == 0 || is.na(x)) NA else unname(x)
contrast_json <- function(measure) {
    ct <- res[[measure]]$contrasts
    ref <- if (measure == "robot_single_uncontested") "robot_single" else measure
    out <- lapply(seq_len(nrow(ct)), function(k) {
        r <- ct[k, ]
        list(estimate = r$estimate, se = r$se, df = r$df, t = r$t, p = r$p,
             ci95_unadjusted = c(r$lower, r$upper), p_adjust = paste("mvt over", r$family),
             emmeans_contrast = r$source, paper = paper[[ref]]$contrasts[[r$contrast]])
    })
    names(out) <- ct$contrast
    out
}
anova_json <- function(measure) {
    an <- res[[measure]]$anova
    out <- lapply(names(an), function(n) c(an[[n]], list(paper = paper[[measure]]$anova[[n]])))
    names(out) <- names(an)
    out
}
means_json <- function(col, lo, hi) {
    out <- lapply(seq_len(nrow(cell_stats)), function(k) {
        r <- cell_stats[k, ]
        list(robot = r$robot, condition = r$inference, participants = r$n,
             mean = r[[col]], boot_lower = r[[lo]], boot_upper = r[[hi]])
    })
    names(out) <- paste(cell_stats$adaptivity, cell_stats$inference, sep = ":")
    out
}
er <- res$error_rate
comp <- res$competition
summary <- list(
    design = list(participants = res$participants, trials = res$trials, failed_trials = res$failed,
                  layouts = length(layouts), paper_stimuli = opts$`paper-stimuli` == "yes",
                  single_tasks_per_participant = singles_per_participant,
                  paper_single_tasks_per_participant = paper$single_tasks,
                  analysis_seed = seed, bootstrap_samples = B,
                  model = "lmer(y ~ inference * adaptivity + (1 | participant)), lmerTest Satterthwaite df; emmeans contrasts, adjust = mvt"),
    completion_time = list(
        unit = "s, per-participant mean over stimuli",
        contrasts = contrast_json("completion_time"),
        anova = anova_json("completion_time"),
        variance = res$completion_time$variance,
        means = means_json("completion_time", "ct_lower", "ct_upper"),
        optimal_mean = if (is.null(optimal)) NA else mean(optimal$optimal),
        optimal = if (is.null(optimal)) NA else stats::setNames(as.list(optimal$optimal), optimal$layout)),
    robot_single = list(
        unit = "one-agent tasks done by the robot per participant, summed over stimuli",
        contrasts = contrast_json("robot_single"),
        anova = anova_json("robot_single"),
        variance = res$robot_single$variance,
        means = means_json("robot_single", "rs_lower", "rs_upper")),
    robot_single_uncontested = list(
        unit = "sensitivity: robot_single minus contested tasks, per participant, summed over stimuli (docs/results.md)",
        contrasts = contrast_json("robot_single_uncontested"),
        variance = res$robot_single_uncontested$variance),
    contested_winners = if (is.null(winners)) NA else
        stats::setNames(lapply(seq_len(nrow(winners)), function(k) as.list(winners[k, -1])), winners$robot),
    competition_rate = lapply(stats::setNames(robots, robots), function(r)
        c(comp[[r]], list(paper = paper$competition_rate[[r]]))),
    error_rate = list(
        mean = er$mean, se = er$se, df = er$df, t = er$t, p = er$p,
        min = er$min, min_se = er$min_se, min_layout = er$min_layout,
        max = er$max, max_se = er$max_se, max_layout = er$max_layout,
        raw_mean = er$raw_mean, trials = er$trials, variance = er$variance,
        model = "mean: lmer(error_rate ~ 1 + (1|participant) + (1|layout)); min/max: lmer(error_rate ~ 0 + layout + (1|participant))",
        per_layout = stats::setNames(lapply(seq_len(nrow(er$per_layout)), function(k)
            list(estimate = er$per_layout$estimate[k], se = er$per_layout$se[k],
                 raw_mean = er$per_layout$raw_mean[k])), er$per_layout$layout),
        paper = paper$error_rate))
writeLines(jsonlite::toJSON(summary, auto_unbox = TRUE, pretty = TRUE, digits = I(6), na = "null"),
           file.path(opts$out, "summary.json"))

# ---- tables.md --------------------------------------------------------------
f <- function(x, d = 2) ifelse(is.na(x), "-", formatC(x, format = "f", digits = d))
fp <- function(p) ifelse(is.na(p), "-", ifelse(p < 0.001, "<0.001", formatC(p, format = "f", digits = 3)))
pv <- function(x, k) { v <- x[[k]]; if (is.null(v) || (length(v) == 1 && is.na(v))) NA else v }
lines <- c("<!-- written by scripts/analysis/analyze.R; do not edit -->", "")
lines <- c(lines, sprintf("%d simulated participants (%d oracle, %d bayesian), %d layouts, %d trials (%d failed)%s.",
                          res$participants, sum(pm$adaptivity == "fixed" & pm$inference == "oracle"),
                          sum(pm$adaptivity == "fixed" & pm$inference == "bayesian"),
                          length(layouts), res$trials, res$failed,
                          if (opts$`paper-stimuli` == "yes") "" else " -- NOT the paper stimuli"), "")
contrast_table <- function(measure, title, unit, ref = measure, anova = TRUE) {
    ct <- res[[measure]]$contrasts
    out <- c(sprintf("### %s", title), "",
             sprintf("| contrast | ours: estimate +/- SE [%s] | t (df) | p (mvt) | paper: estimate +/- SE | t (df) | p |", unit),
             "| --- | --- | --- | --- | --- | --- | --- |")
    for (k in seq_len(nrow(ct))) {
        r <- ct[k, ]
        pp <- paper[[ref]]$contrasts[[r$contrast]]
        out <- c(out, sprintf("| %s | %s +/- %s | %s (%s) | %s | %s +/- %s | %s (%s) | %s |",
                              r$contrast, f(r$estimate), f(r$se, 3), f(r$t), f(r$df, 1), fp(r$p),
                              f(pv(pp, "estimate")), f(pv(pp, "se"), 3), f(pv(pp, "t"), 2), f(pv(pp, "df"), 1), pp$p))
    }
    vc <- res[[measure]]$variance
    out <- c(out, "", sprintf("Random effects: participant SD %s, residual SD %s%s.", f(vc$participant_sd, 3),
                              f(vc$residual_sd, 3), if (isTRUE(vc$singular)) " (singular fit: no between-participant variance)" else ""))
    if (!anova) return(c(out, ""))
    an <- res[[measure]]$anova
    out <- c(out, "", sprintf("F tests (anova of the lmer fit, Satterthwaite df), %s:", title), "",
             "| term | ours: F (df1, df2) | p | paper: F (df1, df2) | p |", "| --- | --- | --- | --- | --- |")
    for (n in names(an)) {
        pp <- paper[[measure]]$anova[[n]]
        out <- c(out, sprintf("| %s | %s (%d, %s) | %s | %s (%d, %d) | %s |", n, f(an[[n]]$F), an[[n]]$numdf,
                              f(an[[n]]$dendf, 1), fp(an[[n]]$p), f(pp$F), pp$numdf, pp$dendf, pp$p))
    }
    c(out, "")
}
lines <- c(lines, contrast_table("completion_time", "Completion time", "s"),
           "Paper's sign convention: completion time is first minus second (positive = the second robot is faster); one-agent tasks are first minus second (positive = the first robot does more). `fixed:bayesian-oracle` and `reactive:bayesian-oracle` are the between-participant comparisons of the same robot, reported in the paper by t and p only.", "",
           contrast_table("robot_single", "One-agent tasks done by the robot (per participant, whole experiment)", "tasks"),
           contrast_table("robot_single_uncontested", "Sensitivity: one-agent tasks done by the robot, contested ones not credited", "tasks",
                          ref = "robot_single", anova = FALSE),
           "The sensitivity subtracts every contested task from the robot's count: a contested task the human won is subtracted too, so it is exact only as far as the robot wins the contested tasks (table below; docs/results.md).", "")
if (!is.null(winners)) {
    lines <- c(lines, "Who completed the contested one-agent tasks (`hrc simulate --trace` replays of the first participants' trials, every count checked against the trials file):", "",
               "| robot | trials replayed | contested | won by the robot | won by the human |", "| --- | --- | --- | --- | --- |")
    for (k in seq_len(nrow(winners)))
        lines <- c(lines, sprintf("| %s | %d | %d | %d | %d |", winners$robot[k], winners$trials[k], winners$contested[k],
                                  winners$won_by_robot[k], winners$won_by_human[k]))
    lines <- c(lines, "")
}
lines <- c(lines, "### Mean per robot (bootstrapped 95% CI over participants)", "",
           "| robot | condition | completion time [s] | robot one-agent tasks |", "| --- | --- | --- | --- |")
for (k in seq_len(nrow(cell_stats))) {
    r <- cell_stats[k, ]
    lines <- c(lines, sprintf("| %s | %s | %s [%s, %s] | %s [%s, %s] |", r$robot, r$inference,
                              f(r$completion_time), f(r$ct_lower), f(r$ct_upper),
                              f(r$robot_single, 1), f(r$rs_lower, 1), f(r$rs_upper, 1)))
}
if (!is.null(optimal))
    lines <- c(lines, "", sprintf("Optimal completion time, mean over the %d stimuli: %s s.", nrow(optimal), f(mean(optimal$optimal))))
lines <- c(lines, "", sprintf("One-agent tasks per participant over the experiment (each robot): %d (paper: %d).",
                              singles_per_participant, paper$single_tasks), "")
lines <- c(lines, "### Competition for the same one-agent task (contested / one-agent tasks)", "",
           "| robot | ours | contested / tasks | paper |", "| --- | --- | --- | --- |")
for (r in c("oracle", "bayesian", "reactive", "fixed"))
    lines <- c(lines, sprintf("| %s | %s%% | %d / %d | %s%% |", r, f(100 * comp[[r]]$rate, 1),
                              as.integer(comp[[r]]$contested), as.integer(comp[[r]]$single_tasks),
                              f(100 * paper$competition_rate[[r]], 1)))
lines <- c(lines, "", "### Error rate of the bayesian robot", "",
           "| | ours | paper |", "| --- | --- | --- |",
           sprintf("| mean (intercept, participants and stimuli random) | %s%% +/- %s%% (t(%s) = %s) | 27%% +/- 2.1%% (t(14.04) = 12.83) |",
                   f(100 * er$mean, 1), f(100 * er$se, 2), f(er$df, 2), f(er$t)),
           sprintf("| lowest stimulus (stimuli fixed) | %s%% +/- %s%% (%s) | 15.0%% +/- 1.18%% |", f(100 * er$min, 1), f(100 * er$min_se, 2), er$min_layout),
           sprintf("| highest stimulus | %s%% +/- %s%% (%s) | 41.0%% +/- 1.18%% |", f(100 * er$max, 1), f(100 * er$max_se, 2), er$max_layout),
           sprintf("| raw mean over trials | %s%% | - |", f(100 * er$raw_mean, 1)), "")
writeLines(lines, file.path(opts$out, "tables.md"))

# ---- figures -------------------------------------------------------------------
cs <- cell_stats
cs$adaptivity <- factor(cs$adaptivity, levels = c("fixed", "reactive", "predictive"))
cs$condition <- factor(paste(cs$inference, "condition"), levels = c("oracle condition", "bayesian condition"))
cs$label <- ifelse(cs$adaptivity == "predictive", paste0(cs$inference, "-\npredictive"), as.character(cs$adaptivity))
fill <- c(`oracle condition` = "#4C72B0", `bayesian condition` = "#DD8452")
dodge <- position_dodge(width = 0.8)
theme_set(theme_bw(base_size = 12) +
          theme(legend.position = "top", panel.grid.major.x = element_blank(),
                plot.subtitle = element_text(size = 9.5, colour = "grey25")))

floor_t <- if (is.null(optimal)) NA else mean(optimal$optimal)
top <- max(cs$ct_upper)
low <- if (is.na(floor_t)) min(cs$ct_lower) - 0.1 * (top - min(cs$ct_lower)) else floor_t
p1 <- ggplot(cs, aes(adaptivity, completion_time, fill = condition)) +
    geom_col(position = dodge, width = 0.75) +
    geom_errorbar(aes(ymin = ct_lower, ymax = ct_upper), position = dodge, width = 0.25) +
    geom_text(aes(y = ct_upper, label = sprintf("%.2f", completion_time)), position = dodge, vjust = -0.5, size = 3.4) +
    scale_fill_manual(values = fill, name = NULL) +
    coord_cartesian(ylim = c(low, top + 0.08 * (top - low)), expand = FALSE) +
    labs(x = "robot (predictive = oracle or bayesian, by condition)", y = "completion time [s]",
         title = "Completion time per robot",
         subtitle = paste0("mean of the per-participant means over stimuli\nerror bars: bootstrapped 95% CI (", B, " samples)",
                           if (is.na(floor_t)) "" else sprintf("\nthe y axis starts at the mean optimal time over stimuli, %.2f s", floor_t)))
if (!is.na(floor_t))
    p1 <- p1 + scale_y_continuous(breaks = function(lim) {
        b <- pretty(lim)
        sort(c(floor_t, b[b > floor_t + 0.04 * diff(lim)]))
    }, labels = function(b) ifelse(abs(b - floor_t) < 1e-9, sprintf("optimal %.2f", b), sprintf("%g", b)))
ggsave(file.path(opts$out, "completion_time.png"), p1, width = 6.5, height = 4.8, dpi = 120)

half <- singles_per_participant / 2
p2 <- ggplot(cs, aes(adaptivity, robot_single, fill = condition)) +
    geom_col(position = dodge, width = 0.75) +
    geom_errorbar(aes(ymin = rs_lower, ymax = rs_upper), position = dodge, width = 0.25) +
    geom_text(aes(y = rs_upper, label = sprintf("%.1f", robot_single)), position = dodge, vjust = -0.5, size = 3.4) +
    geom_hline(yintercept = half, linetype = "dotted") +
    scale_fill_manual(values = fill, name = NULL) +
    scale_y_continuous(expand = expansion(mult = c(0, 0.08)), limits = c(0, max(half, max(cs$rs_upper)) * 1.08)) +
    labs(x = "robot (predictive = oracle or bayesian, by condition)",
         y = "one-agent tasks done by the robot",
         title = "One-agent tasks done by the robot, per participant",
         subtitle = sprintf("summed over the %d stimuli (%d one-agent tasks in all)\nerror bars: bootstrapped 95%% CI (%d samples); dotted: half of the tasks",
                            length(layouts), singles_per_participant, B))
ggsave(file.path(opts$out, "robot_single.png"), p2, width = 6.5, height = 4.6, dpi = 120)

pl <- er$per_layout
pl <- pl[order(pl$estimate), ]
pl$layout <- factor(pl$layout, levels = pl$layout)
p3 <- ggplot(pl, aes(layout, 100 * estimate)) +
    annotate("rect", xmin = -Inf, xmax = Inf, ymin = 15, ymax = 41, alpha = 0.12, fill = "#DD8452") +
    geom_hline(yintercept = 27, linetype = "dotted", colour = "#B35806") +
    geom_hline(yintercept = 100 * er$mean, linetype = "dashed") +
    geom_pointrange(aes(ymin = 100 * (estimate - 1.96 * se), ymax = 100 * (estimate + 1.96 * se)),
                    colour = "#DD8452", size = 0.4) +
    scale_y_continuous(limits = c(0, max(45, 100 * max(pl$estimate + 2 * pl$se)))) +
    labs(x = "stimulus", y = "error rate [% of steps]",
         title = "Error rate of the bayesian robot per stimulus",
         subtitle = sprintf("estimate +/- 1.96 SE (stimuli fixed, participants random); dashed: our mean, %.1f%%\nshaded: the paper's range across stimuli, 15%%-41%%; dotted: the paper's mean, 27%%", 100 * er$mean)) +
    theme(axis.text.x = element_text(angle = 45, hjust = 1))
ggsave(file.path(opts$out, "error_rate.png"), p3, width = 6.5, height = 4.6, dpi = 120)

writeLines(utils::capture.output(utils::sessionInfo()), file.path(opts$out, "sessionInfo.txt"))
invisible(TRUE)
