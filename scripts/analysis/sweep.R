# The robustness sweep: the paper's contrasts for several experiments that
# each change one modelling choice.
#   Rscript scripts/analysis/sweep.R --manifest runs.csv --out DIR [--seed S]
# runs.csv: parameter,value,default,trials (default: yes for the run with the
# default value; values are labels, shown in the manifest's order). Writes
# DIR/sweep.csv (one row per run and estimate), DIR/sweep.md (a block
# "sweep" for docs/results.md, see fill_doc.R) and DIR/sweep.png (the
# completion-time contrasts, the robot's one-agent-task contrasts and the
# bayesian error rate against each parameter).

args <- commandArgs(trailingOnly = FALSE)
here <- dirname(normalizePath(sub("^--file=", "", args[grep("^--file=", args)][1])))
source(file.path(here, "common.R"))
suppressPackageStartupMessages(library(ggplot2))

opts <- list(manifest = NULL, out = NULL, seed = 20160509L)
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (!(k %in% names(opts)) || i == length(a)) stopf("sweep.R: bad argument %s", a[i])
    opts[[k]] <- a[i + 1]
    i <- i + 2
}
if (is.null(opts$manifest) || is.null(opts$out)) stopf("sweep.R: --manifest and --out are required")
seed <- as.integer(opts$seed)
runs <- utils::read.csv(opts$manifest, colClasses = "character")
if (!identical(names(runs), c("parameter", "value", "default", "trials")))
    stopf("%s: header is not parameter,value,default,trials", opts$manifest)

rows <- list()
add <- function(run, measure, contrast, estimate, se, df, lower, upper, p = NA) {
    rows[[length(rows) + 1]] <<- data.frame(
        parameter = run$parameter, value = run$value, default = run$default == "yes",
        measure = measure, contrast = contrast, estimate = estimate, se = se, df = df,
        lower = lower, upper = upper, p = p, stringsAsFactors = FALSE)
}
cache <- list()
for (k in seq_len(nrow(runs))) {
    run <- runs[k, ]
    if (is.null(cache[[run$trials]])) {
        d <- read_trials(run$trials)
        cache[[run$trials]] <- analyze_trials(d, seed)
    }
    res <- cache[[run$trials]]
    for (measure in measures) {
        ct <- res[[measure]]$contrasts
        ct <- ct[!grepl(":", ct$contrast), ]
        for (j in seq_len(nrow(ct)))
            add(run, measure, ct$contrast[j], ct$estimate[j], ct$se[j], ct$df[j], ct$lower[j], ct$upper[j], ct$p[j])
        vc <- res[[measure]]$variance
        for (key in c("participant_sd", "residual_sd"))
            add(run, paste0(measure, "_variance"), key, vc[[key]], NA, NA, NA, NA)
    }
    for (r in robots)
        add(run, "competition_rate", r, res$competition[[r]]$rate, NA, NA, NA, NA)
    for (reading in c("error_rate", "error_rate_belief")) {  # docs/model.md §7.1
        er <- res[[reading]]
        if (is.null(er)) next
        qt975 <- stats::qt(0.975, er$df)
        add(run, reading, "mean", er$mean, er$se, er$df, er$mean - qt975 * er$se, er$mean + qt975 * er$se, er$p)
        add(run, reading, "min", er$min, er$min_se, NA, NA, NA)
        add(run, reading, "max", er$max, er$max_se, NA, NA, NA)
    }
    add(run, "failed_trials", "all", res$failed, NA, NA, NA, NA)
}
sw <- do.call(rbind, rows)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)
# 9 significant digits: lmer's optimiser can differ in the 12th digit between
# runs of the same data, and the file should not.
num_cols <- vapply(sw, is.numeric, TRUE)
out_sw <- sw
out_sw[num_cols] <- lapply(sw[num_cols], signif, digits = 9)
utils::write.csv(out_sw, file.path(opts$out, "sweep.csv"), row.names = FALSE, quote = FALSE)

# ---- sweep.md: one row per run, the headline numbers -------------------------
get <- function(p, v, measure, contrast) {
    x <- sw$estimate[sw$parameter == p & sw$value == v & sw$measure == measure & sw$contrast == contrast]
    if (length(x) == 0) NA else x[1]
}
f <- function(x, d = 2) ifelse(is.na(x), "-", formatC(x, format = "f", digits = d))
h1 <- c("fixed-reactive", "reactive-oracle", "reactive-bayesian", "bayesian-oracle")
h2 <- c("reactive-fixed", "oracle-reactive", "bayesian-reactive", "bayesian-oracle")
md <- c("<!-- begin generated sweep -->",
        paste0("| parameter | value | ", paste(paste0("H1 ", h1, " [s]"), collapse = " | "), " | ",
               paste(paste0("H2 ", h2), collapse = " | "),
               " | competition oracle / fixed | error rate: MAP / belief | completion-time participant / residual SD | H2 count participant SD | failed |"),
        paste0("|", strrep(" --- |", 2 + 4 + 4 + 5)))
for (k in seq_len(nrow(runs))) {
    p <- runs$parameter[k]
    v <- runs$value[k]
    md <- c(md, sprintf("| %s | %s%s | %s | %s | %s%% / %s%% | %s%% / %s%% | %s / %s | %s | %s |", p, v,
                        if (runs$default[k] == "yes") " (default)" else "",
                        paste(f(vapply(h1, function(cn) get(p, v, "completion_time", cn), 0)), collapse = " | "),
                        paste(f(vapply(h2, function(cn) get(p, v, "robot_uncontested", cn), 0)), collapse = " | "),
                        f(100 * get(p, v, "competition_rate", "oracle"), 1), f(100 * get(p, v, "competition_rate", "fixed"), 1),
                        f(100 * get(p, v, "error_rate", "mean"), 1), f(100 * get(p, v, "error_rate_belief", "mean"), 1),
                        f(get(p, v, "completion_time_variance", "participant_sd"), 2),
                        f(get(p, v, "completion_time_variance", "residual_sd"), 2),
                        f(get(p, v, "robot_uncontested_variance", "participant_sd"), 2),
                        f(get(p, v, "failed_trials", "all"), 0)))
}
md <- c(md, "", "H2: one-agent tasks done by the robot, the paper's count (tasks the human was moving toward excluded), per participant; its participant SD is the mixed model's (the paper's SEs imply about 3.3). Error rate: the two readings of docs/model.md §7.1, the MAP goal wrong / the target's probability below 0.5.",
        "<!-- end generated sweep -->")
writeLines(md, file.path(opts$out, "sweep.md"))

# ---- the figure: completion-time contrasts (top) and error rate (bottom) ----
labels <- c(human = "human model", avoid_penalty = "avoidance penalty", avoiders = "fraction of avoiders",
            beta_choice = "human choice beta_choice", beta_choice_spread = "spread of beta_choice",
            bezier_b = "human path deviation b", bezier_b_spread = "spread of b",
            common_random_numbers = "common random numbers",
            beta = "inference rationality beta", gamma = "inference discount gamma",
            dt = "observation step dt [s]", replan_latency = "re-plan latency [s]")
unknown <- setdiff(unique(runs$parameter), names(labels))
labels[unknown] <- unknown
sw$panel <- factor(labels[sw$parameter], levels = labels[unique(runs$parameter)])
pal <- c(`fixed-reactive` = "#4D4D4D", `reactive-oracle` = "#4C72B0",
         `reactive-bayesian` = "#DD8452", `bayesian-oracle` = "#55A868")
paper_ct <- data.frame(contrast = factor(names(pal), levels = names(pal)),
                       estimate = vapply(names(pal), function(n) paper$completion_time$contrasts[[n]]$estimate, 0))
# x: the values in the manifest's order, evenly spaced (they span decades for
# beta), the default marked; keys are unique per parameter, labels drop the prefix.
key <- function(p, v, def) paste0(p, "@", as.character(v), ifelse(def, "\n(default)", ""))
sw$x <- factor(key(sw$parameter, sw$value, sw$default), levels = unique(key(runs$parameter, runs$value, runs$default == "yes")))
unkey <- function(x) sub("^[^@]*@", "", x)
ct <- sw[sw$measure == "completion_time", ]
ct$contrast <- factor(ct$contrast, levels = c("fixed-reactive", "reactive-oracle", "reactive-bayesian", "bayesian-oracle"))
tk <- sw[sw$measure == "robot_uncontested", ]
tk$contrast <- factor(tk$contrast, levels = h2)
pal_tk <- c(`reactive-fixed` = "#4D4D4D", `oracle-reactive` = "#4C72B0",
            `bayesian-reactive` = "#DD8452", `bayesian-oracle` = "#55A868")
paper_tk <- data.frame(contrast = factor(h2, levels = h2),
                       estimate = vapply(h2, function(n) paper$robot_uncontested$contrasts[[n]]$estimate, 0))
er <- sw[sw$measure == "error_rate", ]
er_mean <- er[er$contrast == "mean", ]
er_rng <- stats::reshape(er[er$contrast != "mean", c("panel", "x", "contrast", "estimate")],
                         idvar = c("panel", "x"), timevar = "contrast", direction = "wide")

theme_set(theme_bw(base_size = 11) + theme(legend.position = "top", plot.subtitle = element_text(size = 9, colour = "grey25")))
p_ct <- ggplot(ct, aes(x, estimate, colour = contrast, group = contrast)) +
    geom_hline(data = paper_ct, aes(yintercept = estimate, colour = contrast), linetype = "dotted", show.legend = FALSE) +
    geom_hline(yintercept = 0, colour = "grey50") +
    geom_linerange(aes(ymin = lower, ymax = upper), alpha = 0.6, position = position_dodge(width = 0.3)) +
    geom_line(position = position_dodge(width = 0.3)) + geom_point(size = 1.6, position = position_dodge(width = 0.3)) +
    facet_wrap(~panel, nrow = 1, scales = "free_x") +
    scale_x_discrete(labels = unkey) +
    scale_colour_manual(values = pal, name = NULL) +
    labs(x = NULL, y = "completion-time difference [s]",
         title = "The paper's completion-time contrasts as one modelling choice varies",
         subtitle = "points: estimate with 95% CI (unadjusted); dotted lines: the paper's values; positive = the second robot is faster") +
    theme(axis.text.x = element_text(size = 7))
p_tk <- ggplot(tk, aes(x, estimate, colour = contrast, group = contrast)) +
    geom_hline(data = paper_tk, aes(yintercept = estimate, colour = contrast), linetype = "dotted", show.legend = FALSE) +
    geom_hline(yintercept = 0, colour = "grey50") +
    geom_linerange(aes(ymin = lower, ymax = upper), alpha = 0.6, position = position_dodge(width = 0.3)) +
    geom_line(position = position_dodge(width = 0.3)) + geom_point(size = 1.6, position = position_dodge(width = 0.3)) +
    facet_wrap(~panel, nrow = 1, scales = "free_x") +
    scale_x_discrete(labels = unkey) +
    scale_colour_manual(values = pal_tk, name = NULL) +
    labs(x = NULL, y = "robot one-agent tasks, difference",
         title = "The paper's one-agent-task contrasts (tasks the human was moving toward excluded)",
         subtitle = "points: estimate with 95% CI (unadjusted); dotted lines: the paper's values; positive = the first robot does more") +
    theme(axis.text.x = element_text(size = 7))
p_er <- ggplot(er_mean, aes(x, 100 * estimate, group = 1)) +
    annotate("rect", xmin = -Inf, xmax = Inf, ymin = 15, ymax = 41, alpha = 0.12, fill = "#DD8452") +
    geom_hline(yintercept = 27, linetype = "dotted", colour = "#B35806") +
    geom_ribbon(data = er_rng, aes(x = x, ymin = 100 * estimate.min, ymax = 100 * estimate.max, group = 1), inherit.aes = FALSE,
                fill = "#DD8452", alpha = 0.3) +
    geom_linerange(aes(ymin = 100 * lower, ymax = 100 * upper), colour = "#B35806") +
    geom_line(colour = "#B35806") + geom_point(colour = "#B35806", size = 1.6) +
    facet_wrap(~panel, nrow = 1, scales = "free_x", strip.position = "bottom") +
    scale_x_discrete(labels = unkey) +
    labs(x = NULL, y = "bayesian error rate [%]",
         subtitle = "line: mean error rate (95% CI); dark band: lowest to highest stimulus; light band and dotted line: the paper's range (15-41%) and mean (27%)") +
    theme(strip.placement = "outside", strip.background = element_blank(), axis.text.x = element_text(size = 7))

panels <- length(unique(runs$parameter))
png(file.path(opts$out, "sweep.png"), width = max(11, 2.1 * panels), height = 11, units = "in", res = 100)
grid::grid.newpage()
grid::pushViewport(grid::viewport(layout = grid::grid.layout(3, 1, heights = grid::unit(c(0.36, 0.36, 0.28), "npc"))))
print(p_ct, vp = grid::viewport(layout.pos.row = 1, layout.pos.col = 1))
print(p_tk, vp = grid::viewport(layout.pos.row = 2, layout.pos.col = 1))
print(p_er, vp = grid::viewport(layout.pos.row = 3, layout.pos.col = 1))
invisible(grDevices::dev.off())
