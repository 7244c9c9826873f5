# The robustness sweep: the paper's contrasts for several experiments that
# each change one modelling choice.
#   Rscript scripts/analysis/sweep.R --manifest runs.csv --out DIR [--seed S]
# runs.csv: parameter,value,default,trials (default: yes for the run with the
# default value). Writes DIR/sweep.csv (one row per run and estimate) and
# DIR/sweep.png (the four completion-time contrasts and the bayesian error
# rate against each parameter).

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
runs <- utils::read.csv(opts$manifest, colClasses = c(parameter = "character", default = "character",
                                                      trials = "character"))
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
    for (measure in c("completion_time", "robot_single", "robot_single_uncontested")) {
        ct <- res[[measure]]$contrasts
        ct <- ct[!grepl(":", ct$contrast), ]
        for (j in seq_len(nrow(ct)))
            add(run, measure, ct$contrast[j], ct$estimate[j], ct$se[j], ct$df[j], ct$lower[j], ct$upper[j], ct$p[j])
    }
    for (r in robots)
        add(run, "competition_rate", r, res$competition[[r]]$rate, NA, NA, NA, NA)
    er <- res$error_rate
    qt975 <- stats::qt(0.975, er$df)
    add(run, "error_rate", "mean", er$mean, er$se, er$df, er$mean - qt975 * er$se, er$mean + qt975 * er$se, er$p)
    add(run, "error_rate", "min", er$min, er$min_se, NA, NA, NA)
    add(run, "error_rate", "max", er$max, er$max_se, NA, NA, NA)
    add(run, "failed_trials", "all", res$failed, NA, NA, NA, NA)
}
sw <- do.call(rbind, rows)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)
utils::write.csv(sw, file.path(opts$out, "sweep.csv"), row.names = FALSE, quote = FALSE)

# ---- the figure: completion-time contrasts (top) and error rate (bottom) ----
labels <- c(beta_choice = "human choice beta_choice", bezier_b = "human path deviation b",
            beta = "inference rationality beta", dt = "observation step dt [s]")
sw$panel <- factor(labels[sw$parameter], levels = labels[unique(runs$parameter)])
pal <- c(`fixed-reactive` = "#4D4D4D", `reactive-oracle` = "#4C72B0",
         `reactive-bayesian` = "#DD8452", `bayesian-oracle` = "#55A868")
paper_ct <- data.frame(contrast = factor(names(pal), levels = names(pal)),
                       estimate = vapply(names(pal), function(n) paper$completion_time$contrasts[[n]]$estimate, 0))
# x: the values in order, evenly spaced (they span decades for beta), the
# default marked; keys are unique per parameter, labels drop the prefix.
ord <- unique(sw[order(match(sw$parameter, unique(runs$parameter)), sw$value), c("parameter", "value", "default")])
key <- function(p, v, def) paste0(p, "@", as.character(v), ifelse(def, "\n(default)", ""))
sw$x <- factor(key(sw$parameter, sw$value, sw$default), levels = unique(key(ord$parameter, ord$value, ord$default)))
unkey <- function(x) sub("^[^@]*@", "", x)
ct <- sw[sw$measure == "completion_time", ]
ct$contrast <- factor(ct$contrast, levels = c("fixed-reactive", "reactive-oracle", "reactive-bayesian", "bayesian-oracle"))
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
         subtitle = "points: estimate with 95% CI (unadjusted); dotted lines: the paper's values; positive = the second robot is faster")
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
    theme(strip.placement = "outside", strip.background = element_blank())

png(file.path(opts$out, "sweep.png"), width = 11, height = 7.5, units = "in", res = 110)
grid::grid.newpage()
grid::pushViewport(grid::viewport(layout = grid::grid.layout(2, 1, heights = grid::unit(c(0.58, 0.42), "npc"))))
print(p_ct, vp = grid::viewport(layout.pos.row = 1, layout.pos.col = 1))
print(p_er, vp = grid::viewport(layout.pos.row = 2, layout.pos.col = 1))
invisible(grDevices::dev.off())
