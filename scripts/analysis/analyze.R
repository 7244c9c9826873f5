# The paper's objective analysis of one or more `hrc experiment --design
# paper` runs, each beside the paper.
#   Rscript scripts/analysis/analyze.R --trials [NAME=]trials.csv [--trials NAME=other.csv ...]
#           --out DIR [--optimal optimal.csv] [--seed S] [--boot B] [--paper-stimuli yes|no]
# --trials: a run to analyse, repeatable; NAME labels it in the tables (default
# "default"); the first is the main result, the others sensitivity runs. A
# run's FILE.meta.json, when there, says how it was made (its human model).
# --optimal: CSV layout,optimal (each stimulus's optimal makespan, from
# `hrc allocate` with the search allocator); its mean is the completion-time figure's
# axis floor. Writes DIR/summary.json, DIR/tables.md (blocks that
# fill_doc.R pastes into docs/results.md), DIR/completion_time.png,
# DIR/robot_tasks.png, DIR/error_rate.png and DIR/sessionInfo.txt.

args <- commandArgs(trailingOnly = FALSE)
here <- dirname(normalizePath(sub("^--file=", "", args[grep("^--file=", args)][1])))
source(file.path(here, "common.R"))
suppressPackageStartupMessages({
    library(ggplot2)
    library(jsonlite)
})

opts <- list(out = NULL, optimal = NULL, seed = 20160509L, boot = 1000L, `paper-stimuli` = "yes")
runs <- list()
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (!(k %in% c("trials", names(opts))) || i == length(a)) stopf("analyze.R: bad argument %s", a[i])
    if (k == "trials") {
        v <- a[i + 1]
        name <- if (grepl("^[A-Za-z][A-Za-z0-9_-]*=", v)) sub("=.*$", "", v) else "default"
        file <- if (grepl("^[A-Za-z][A-Za-z0-9_-]*=", v)) sub("^[^=]*=", "", v) else v
        if (!is.null(runs[[name]])) stopf("analyze.R: two runs named %s", name)
        runs[[name]] <- file
    } else {
        opts[[k]] <- a[i + 1]
    }
    i <- i + 2
}
if (length(runs) == 0 || is.null(opts$out)) stopf("analyze.R: --trials and --out are required")
seed <- as.integer(opts$seed)
B <- as.integer(opts$boot)
run_names <- names(runs)
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)

# ---- each run: the models, contrasts, rates and bootstrapped cell means ----
# A run's settings, from the meta.json hrc experiment writes beside its CSV.
run_settings <- function(file) {
    meta <- paste0(file, ".meta.json")
    if (!file.exists(meta)) return(NULL)
    s <- jsonlite::fromJSON(meta, simplifyVector = FALSE)$settings
    s$layouts <- NULL
    s
}
describe <- function(s) {
    if (is.null(s)) return("trials file")
    h <- s$human
    out <- paste0("human ", h$model, ", beta_choice ", h$beta_choice)
    if (!is.null(s$participant_spread))
        out <- paste0(out, ", spread ", s$participant_spread$beta_choice,
                      if (isTRUE(s$participant_spread$bezier_b > 0)) paste0(", b spread ", s$participant_spread$bezier_b) else "")
    if (identical(h$model, "sees-robot") && !is.null(h$avoid_penalty)) out <- paste0(out, ", avoid penalty ", h$avoid_penalty)
    if (isTRUE(s$common_random_numbers)) out <- paste0(out, ", common random numbers")
    out
}
cell_statistics <- function(pm) {
    cells <- expand.grid(adaptivity = levels(pm$adaptivity), inference = levels(pm$inference),
                         stringsAsFactors = FALSE)
    set.seed(seed)
    do.call(rbind, lapply(seq_len(nrow(cells)), function(k) {
        x <- pm[pm$adaptivity == cells$adaptivity[k] & pm$inference == cells$inference[k], ]
        row <- data.frame(adaptivity = cells$adaptivity[k], inference = cells$inference[k],
                          robot = as.character(x$robot[1]), n = nrow(x), stringsAsFactors = FALSE)
        for (v in measures) {
            ci <- boot_ci(x[[v]], B)
            row[[v]] <- mean(x[[v]])
            row[[paste0(v, "_lower")]] <- ci[1]
            row[[paste0(v, "_upper")]] <- ci[2]
        }
        row
    }))
}

results <- list()
layouts <- NULL
singles_per_participant <- NULL
for (name in run_names) {
    d <- read_trials(runs[[name]])
    res <- analyze_trials(d, seed)
    res$cells <- cell_statistics(res$pm)
    res$settings <- run_settings(runs[[name]])
    res$description <- describe(res$settings)
    res$file <- runs[[name]]
    l <- sort(unique(d$layout))
    sp <- sum(tapply(d$singles, d$layout, function(x) x[1]))
    if (is.null(layouts)) {
        layouts <- l
        singles_per_participant <- sp
    } else if (!identical(l, layouts)) {
        stopf("%s: its layouts are not those of %s", runs[[name]], runs[[1]])
    }
    results[[name]] <- res
}

optimal <- NULL
if (!is.null(opts$optimal)) {
    optimal <- utils::read.csv(opts$optimal, colClasses = c(layout = "character"))
    if (!identical(names(optimal), c("layout", "optimal"))) stopf("%s: header is not layout,optimal", opts$optimal)
    if (!setequal(optimal$layout, layouts)) stopf("%s: its layouts are not the trials' layouts", opts$optimal)
}

# Does a contrast reproduce? The paper's p is a string ("<0.001", "0.61").
paper_significant <- function(p) if (is.null(p)) NA else grepl("^<", p) || suppressWarnings(as.numeric(p)) < 0.05
verdict <- function(est, p, pp) {
    if (is.null(pp) || is.na(est)) return(NA_character_)
    sig <- paper_significant(pp$p)
    ours_sig <- is.finite(p) && p < 0.05
    if (!isTRUE(sig)) return(if (ours_sig) "significant, paper n.s." else "agrees (n.s.)")
    same <- is.finite(pp$t) && sign(est) == sign(pp$t)
    if (same && ours_sig) {
        if (is.na(pp$estimate)) "agrees" else sprintf("agrees, %s x paper", formatC(est / pp$estimate, format = "f", digits = 1))
    } else if (same) "same sign, n.s." else if (ours_sig) "reversed" else "opposite sign, n.s."
}

# ---- summary.json ---------------------------------------------------------
contrast_json <- function(res, measure) {
    ct <- res[[measure]]$contrasts
    out <- lapply(seq_len(nrow(ct)), function(k) {
        r <- ct[k, ]
        pp <- paper[[measure]]$contrasts[[r$contrast]]
        list(estimate = r$estimate, se = r$se, df = r$df, t = r$t, p = r$p,
             ci95_unadjusted = c(r$lower, r$upper), p_adjust = paste("mvt over", r$family),
             emmeans_contrast = r$source, verdict = verdict(r$estimate, r$p, pp), paper = pp)
    })
    names(out) <- ct$contrast
    out
}
anova_json <- function(res, measure) {
    an <- res[[measure]]$anova
    out <- lapply(names(an), function(n) c(an[[n]], list(paper = paper[[measure]]$anova[[n]])))
    names(out) <- names(an)
    out
}
means_json <- function(cs, v) {
    out <- lapply(seq_len(nrow(cs)), function(k) {
        r <- cs[k, ]
        list(robot = r$robot, condition = r$inference, participants = r$n, mean = r[[v]],
             boot_lower = r[[paste0(v, "_lower")]], boot_upper = r[[paste0(v, "_upper")]])
    })
    names(out) <- paste(cs$adaptivity, cs$inference, sep = ":")
    out
}
units <- c(completion_time = "s, per-participant mean over stimuli",
           robot_uncontested = "the paper's H2 measure: one-agent tasks the robot completed while the human was not moving toward them, per participant, summed over stimuli",
           robot_single = "sensitivity: every one-agent task the robot completed (contested ones included), per participant, summed over stimuli")
# One reading of the error rate (docs/model.md §7.1), as error_rate_models gives it.
error_json <- function(er, column) {
    if (is.null(er)) return(NULL)
    list(
        mean = er$mean, se = er$se, df = er$df, t = er$t, p = er$p,
        min = er$min, min_se = er$min_se, min_layout = er$min_layout,
        max = er$max, max_se = er$max_se, max_layout = er$max_layout,
        raw_mean = er$raw_mean, trials = er$trials, variance = er$variance,
        model = sprintf("mean: lmer(%s ~ 1 + (1|participant) + (1|layout)); min/max: lmer(%s ~ 0 + layout + (1|participant))", column, column),
        per_layout = stats::setNames(lapply(seq_len(nrow(er$per_layout)), function(k)
            list(estimate = er$per_layout$estimate[k], se = er$per_layout$se[k],
                 raw_mean = er$per_layout$raw_mean[k])), er$per_layout$layout),
        paper = paper$error_rate)
}
run_json <- function(res) {
    out <- list(trials_file = res$file, description = res$description, settings = res$settings,
                participants = res$participants, trials = res$trials, failed_trials = res$failed,
                participant_params = res$participant_params)
    for (m in measures)
        out[[m]] <- list(unit = units[[m]], contrasts = contrast_json(res, m), anova = anova_json(res, m),
                         variance = c(res[[m]]$variance, list(paper_implied = paper[[m]]$variance)),
                         means = means_json(res$cells, m))
    out$competition_rate <- lapply(stats::setNames(robots, robots), function(r)
        c(res$competition[[r]], list(paper = paper$competition_rate[[r]])))
    out$error_rate <- error_json(res$error_rate, "error_rate")
    out$error_rate_belief <- error_json(res$error_rate_belief, "error_rate_belief")
    out
}
summary <- list(
    design = list(runs = run_names, main_run = run_names[1], layouts = length(layouts),
                  paper_stimuli = opts$`paper-stimuli` == "yes",
                  single_tasks_per_participant = singles_per_participant,
                  paper_single_tasks_per_participant = paper$single_tasks,
                  analysis_seed = seed, bootstrap_samples = B,
                  model = "lmer(y ~ inference * adaptivity + (1 | participant)), lmerTest Satterthwaite df; emmeans contrasts, adjust = mvt",
                  optimal_mean = if (is.null(optimal)) NA else mean(optimal$optimal),
                  optimal = if (is.null(optimal)) NA else stats::setNames(as.list(optimal$optimal), optimal$layout)),
    runs = lapply(results, run_json),
    paper = paper)
writeLines(jsonlite::toJSON(summary, auto_unbox = TRUE, pretty = TRUE, digits = I(6), na = "null"),
           file.path(opts$out, "summary.json"))

# ---- tables.md: named blocks, each pasted into docs/results.md by fill_doc.R ----
f <- function(x, d = 2) ifelse(is.null(x) | is.na(x), "-", formatC(x, format = "f", digits = d))
# df: whole numbers without decimals (the paper's 388, a balanced design's 236).
fd <- function(x) ifelse(is.na(x), "-", ifelse(abs(x - round(x)) < 0.05, sprintf("%d", as.integer(round(x))), formatC(x, format = "f", digits = 1)))
fp <- function(p) ifelse(is.na(p), "-", ifelse(p < 0.001, "< 0.001", paste("=", formatC(p, format = "f", digits = 3))))
pv <- function(x, k) { v <- x[[k]]; if (is.null(v) || (length(v) == 1 && is.na(v))) NA else v }
paper_p <- function(p) if (grepl("^<", p)) sub("^<", "< ", p) else paste("=", p)
heading <- function(extra = NULL) {
    labels <- vapply(run_names, function(n) sprintf("%s (%s)", n, results[[n]]$description), "")
    c(sprintf("| %s | paper | %s |", paste(c("", extra), collapse = ""), paste(labels, collapse = " | ")),
      paste0("|", strrep(" --- |", 2 + length(run_names))))
}
row <- function(label, paper_cell, cells) sprintf("| %s | %s | %s |", label, paper_cell, paste(cells, collapse = " | "))
block <- function(name, body) c(sprintf("<!-- begin generated %s -->", name), body, sprintf("<!-- end generated %s -->", name), "")

contrast_rows <- function(measure, unit) {
    out <- heading(sprintf("contrast [%s]", unit))
    ct1 <- results[[1]][[measure]]$contrasts
    for (k in seq_len(nrow(ct1))) {
        name <- ct1$contrast[k]
        pp <- paper[[measure]]$contrasts[[name]]
        pcell <- if (is.null(pp)) "-" else if (is.na(pv(pp, "estimate"))) sprintf("t(%s) = %s, p %s", fd(pp$df), f(pp$t), paper_p(pp$p))
                 else sprintf("%s +/- %s, t(%s) = %s, p %s", f(pp$estimate), f(pp$se, 3), fd(pp$df), f(pp$t), paper_p(pp$p))
        cells <- vapply(run_names, function(n) {
            r <- results[[n]][[measure]]$contrasts
            r <- r[r$contrast == name, ]
            v <- verdict(r$estimate, r$p, pp)
            sprintf("%s +/- %s, t(%s) = %s, p %s%s", f(r$estimate), f(r$se, 3), fd(r$df), f(r$t), fp(r$p),
                    if (is.na(v)) "" else sprintf(": **%s**", v))
        }, "")
        out <- c(out, row(name, pcell, cells))
    }
    out
}
anova_rows <- function(measure) {
    out <- heading("F test")
    for (term in names(results[[1]][[measure]]$anova)) {
        pp <- paper[[measure]]$anova[[term]]
        cells <- vapply(run_names, function(n) {
            an <- results[[n]][[measure]]$anova[[term]]
            sprintf("F(%d, %s) = %s, p %s", an$numdf, fd(an$dendf), f(an$F), fp(an$p))
        }, "")
        out <- c(out, row(term, sprintf("F(%d, %d) = %s, p %s", pp$numdf, pp$dendf, f(pp$F), paper_p(pp$p)), cells))
    }
    out
}
design_lines <- function() {
    out <- c("| run | made with | participants (oracle / bayesian) | trials (failed) | participants' beta_choice: median [min, max] |",
             "| --- | --- | --- | --- | --- |")
    for (n in run_names) {
        r <- results[[n]]
        pm <- r$pm
        bc <- r$participant_params$beta_choice
        out <- c(out, sprintf("| %s | %s | %d (%d / %d) | %d (%d) | %s |", n, r$description, r$participants,
                              sum(pm$adaptivity == "fixed" & pm$inference == "oracle"),
                              sum(pm$adaptivity == "fixed" & pm$inference == "bayesian"), r$trials, r$failed,
                              if (isTRUE(bc$n > 0)) sprintf("%s [%s, %s]", f(bc$median, 2), f(bc$min, 2), f(bc$max, 2)) else "-"))
    }
    c(out, "", sprintf("%d layouts%s, %d one-agent tasks per participant with each robot (paper: %d)%s.",
                       length(layouts), if (opts$`paper-stimuli` == "yes") " (the shipped paper stimuli)" else " -- NOT the paper stimuli",
                       singles_per_participant, paper$single_tasks,
                       if (is.null(optimal)) "" else sprintf("; mean optimal completion time %s s", f(mean(optimal$optimal)))))
}
lines <- c("<!-- written by scripts/analysis/analyze.R; do not edit. Each block is pasted into docs/results.md by scripts/analysis/fill_doc.R -->", "",
           block("design", design_lines()),
           block("completion-time", c(contrast_rows("completion_time", "s"), "", anova_rows("completion_time"))),
           block("robot-tasks", c(contrast_rows("robot_uncontested", "tasks"), "", anova_rows("robot_uncontested"))),
           block("robot-tasks-raw", c(contrast_rows("robot_single", "tasks"), "", anova_rows("robot_single"))))

means_rows <- function() {
    out <- heading("robot (condition)")
    cs1 <- results[[1]]$cells
    for (k in seq_len(nrow(cs1))) {
        cells <- vapply(run_names, function(n) {
            r <- results[[n]]$cells[k, ]
            sprintf("%s s [%s, %s]; %s tasks [%s, %s] (raw %s)", f(r$completion_time), f(r$completion_time_lower),
                    f(r$completion_time_upper), f(r$robot_uncontested, 1), f(r$robot_uncontested_lower, 1),
                    f(r$robot_uncontested_upper, 1), f(r$robot_single, 1))
        }, "")
        out <- c(out, row(sprintf("%s (%s)", cs1$robot[k], cs1$inference[k]), "-", cells))
    }
    out
}
lines <- c(lines, block("means", means_rows()))

competition_rows <- function() {
    out <- heading("robot")
    for (r in c("oracle", "bayesian", "reactive", "fixed")) {
        cells <- vapply(run_names, function(n) {
            cp <- results[[n]]$competition[[r]]
            sprintf("%s%% (%d / %d; robot won %d, human %d, both %d)", f(100 * cp$rate, 1), as.integer(cp$contested),
                    as.integer(cp$single_tasks), as.integer(cp$won_by_robot), as.integer(cp$won_by_human),
                    as.integer(cp$both_single))
        }, "")
        out <- c(out, row(r, sprintf("%s%%", f(100 * paper$competition_rate[[r]], 1)), cells))
    }
    out
}
lines <- c(lines, block("competition", competition_rows()))

# Both readings (docs/model.md §7.1): "MAP" (error_rate, hrc's default) and
# "belief" (error_rate_belief); "-" for a run whose CSV has no belief reading.
error_rows <- function() {
    out <- heading()
    cell <- function(x, fmt) if (is.null(x)) "-" else fmt(x)
    for (reading in c("error_rate", "error_rate_belief")) {
        e <- lapply(results, function(r) r[[reading]])
        label <- if (reading == "error_rate") "MAP goal wrong" else "target below 0.5"
        out <- c(out,
                 row(sprintf("%s: mean (participants and stimuli random)", label), "27% +/- 2.1%, t(14.04) = 12.83",
                     vapply(e, cell, "", function(x) sprintf("%s%% +/- %s%%, t(%s) = %s", f(100 * x$mean, 1), f(100 * x$se, 2), f(x$df, 2), f(x$t)))),
                 row(sprintf("%s: lowest stimulus (stimuli fixed)", label), "15.0% +/- 1.18%",
                     vapply(e, cell, "", function(x) sprintf("%s%% +/- %s%% (%s)", f(100 * x$min, 1), f(100 * x$min_se, 2), x$min_layout))),
                 row(sprintf("%s: highest stimulus", label), "41.0% +/- 1.18%",
                     vapply(e, cell, "", function(x) sprintf("%s%% +/- %s%% (%s)", f(100 * x$max, 1), f(100 * x$max_se, 2), x$max_layout))),
                 row(sprintf("%s: raw mean over trials", label), "-", vapply(e, cell, "", function(x) sprintf("%s%%", f(100 * x$raw_mean, 1)))))
    }
    out
}
lines <- c(lines, block("error-rate", error_rows()))

variance_rows <- function() {
    out <- heading("model: random effect")
    sd_cell <- function(v, key) {
        x <- v[[key]]
        if (is.null(x)) "-" else paste0(f(x, 3), if (key == "participant_sd" && isTRUE(v$singular)) " (singular fit)" else "")
    }
    labels <- c(completion_time = "completion time [s]", robot_uncontested = "robot's one-agent tasks",
                robot_single = "robot's one-agent tasks, raw")
    for (m in measures) for (key in c("participant_sd", "residual_sd")) {
        pv_ <- paper[[m]]$variance[[key]]
        out <- c(out, row(sprintf("%s: %s", labels[[m]], sub("_sd$", " SD", key)),
                          sprintf("about %s (implied)", f(pv_, 2)),
                          vapply(results, function(r) sd_cell(r[[m]]$variance, key), "")))
    }
    for (key in c("participant_sd", "layout_sd", "residual_sd"))
        out <- c(out, row(sprintf("bayesian error rate: %s", sub("layout", "stimulus", sub("_sd$", " SD", key))), "-",
                          vapply(results, function(r) sd_cell(r$error_rate$variance, key), "")))
    c(out, "", "The paper gives no variance components; \"implied\" are those its SEs imply in a balanced design with 98 participants per condition: residual SD = SE(within-participant cell contrast) x sqrt(98 / 2), participant SD = sqrt(SE(bayesian-oracle)^2 x 98 / 2 - residual SD^2).")
}
lines <- c(lines, block("variance", variance_rows()))

# ---- the fidelity scorecard: every number of the paper's objective results ----
# One row per number; per run the value, its ratio to the paper's and a
# verdict computed by fixed rules (nothing here is chosen per number):
# - a contrast: verdict() above (sign and significance, then the ratio);
# - an F test: "agrees" when both are significant at 0.05 or both are not;
# - a rate or an implied SD: "agrees (within 2x)" when the ratio is in [0.5, 2].
scorecard_rows <- function() {
    out <- heading("number")
    ratio <- function(x, p) if (is.finite(x) && is.finite(p) && p != 0) x / p else NA
    within <- function(r) if (is.na(r)) "-" else if (r >= 0.5 && r <= 2) "agrees (within 2x)" else sprintf("%s x paper", f(r, 1))
    tally <- stats::setNames(rep(0L, length(run_names)), run_names)
    total <- 0L
    add <- function(label, paper_cell, values, counted = TRUE) {
        # values: per run list(text, agrees); a row not counted is shown only
        if (counted) {
            total <<- total + 1L
            for (n in run_names) if (isTRUE(values[[n]]$agrees)) tally[[n]] <<- tally[[n]] + 1L
        }
        out <<- c(out, row(label, paper_cell, vapply(run_names, function(n) values[[n]]$text, "")))
    }
    for (m in c("completion_time", "robot_uncontested")) {
        unit <- if (m == "completion_time") "s" else "tasks"
        label_m <- if (m == "completion_time") "H1 completion time" else "H2 robot's one-agent tasks"
        for (name in names(paper[[m]]$contrasts)) {
            pp <- paper[[m]]$contrasts[[name]]
            values <- lapply(stats::setNames(run_names, run_names), function(n) {
                r <- results[[n]][[m]]$contrasts
                r <- r[r$contrast == name, ]
                if (nrow(r) == 0) return(list(text = "-", agrees = FALSE))
                v <- verdict(r$estimate, r$p, pp)
                list(text = sprintf("%s %s: %s", f(r$estimate), unit, v), agrees = grepl("^agrees", v))
            })
            pcell <- if (is.na(pv(pp, "estimate"))) sprintf("t = %s, p %s", f(pp$t), paper_p(pp$p))
                     else sprintf("%s %s, p %s", f(pp$estimate), unit, paper_p(pp$p))
            add(sprintf("%s: %s", label_m, name), pcell, values)
        }
        for (term in names(paper[[m]]$anova)) {
            pp <- paper[[m]]$anova[[term]]
            psig <- paper_significant(pp$p)
            values <- lapply(stats::setNames(run_names, run_names), function(n) {
                an <- results[[n]][[m]]$anova[[term]]
                sig <- is.finite(an$p) && an$p < 0.05
                list(text = sprintf("F = %s, p %s: %s", f(an$F), fp(an$p),
                                    if (sig == psig) "agrees" else if (sig) "significant, paper n.s." else "n.s., paper significant"),
                     agrees = sig == psig)
            })
            add(sprintf("%s: F test %s", label_m, term), sprintf("F = %s, p %s", f(pp$F), paper_p(pp$p)), values)
        }
    }
    # Both readings of the error rate (docs/model.md §7.1); the MAP one is hrc's.
    for (reading in c("error_rate", "error_rate_belief")) for (k in c("mean", "min", "max")) {
        pval <- paper$error_rate[[k]]
        values <- lapply(stats::setNames(run_names, run_names), function(n) {
            x <- results[[n]][[reading]][[k]]
            if (is.null(x)) return(list(text = "-", agrees = FALSE))
            r <- ratio(x, pval)
            list(text = sprintf("%s%%: %s", f(100 * x, 1), within(r)), agrees = !is.na(r) && r >= 0.5 && r <= 2)
        })
        add(sprintf("error rate (%s): %s", if (reading == "error_rate") "MAP goal wrong" else "target below 0.5",
                    if (k == "mean") "mean" else if (k == "min") "lowest stimulus" else "highest stimulus"),
            sprintf("%s%%", f(100 * pval, 1)), values, counted = reading == "error_rate")
    }
    for (rb in c("oracle", "bayesian", "reactive", "fixed")) {
        pval <- paper$competition_rate[[rb]]
        values <- lapply(stats::setNames(run_names, run_names), function(n) {
            x <- results[[n]]$competition[[rb]]$rate
            r <- ratio(x, pval)
            list(text = sprintf("%s%%: %s", f(100 * x, 1), within(r)), agrees = !is.na(r) && r >= 0.5 && r <= 2)
        })
        add(sprintf("competition rate: %s", rb), sprintf("%s%%", f(100 * pval, 1)), values)
    }
    for (m in c("completion_time", "robot_uncontested")) for (key in c("participant_sd", "residual_sd")) {
        pval <- paper[[m]]$variance[[key]]
        values <- lapply(stats::setNames(run_names, run_names), function(n) {
            x <- results[[n]][[m]]$variance[[key]]
            r <- if (is.null(x)) NA else ratio(x, pval)
            list(text = if (is.null(x)) "-" else sprintf("%s: %s", f(x, 2), within(r)), agrees = !is.na(r) && r >= 0.5 && r <= 2)
        })
        add(sprintf("%s: %s", if (m == "completion_time") "completion time [s]" else "robot's one-agent tasks",
                    sub("_sd$", " SD (implied by the paper's SEs)", key)), sprintf("about %s", f(pval, 2)), values)
    }
    c(out, "", sprintf("Agreeing, of %d numbers (the error rate's belief reading shown, not counted): %s.", total,
                       paste(vapply(run_names, function(n) sprintf("%s %d", n, tally[[n]]), ""), collapse = ", ")))
}
lines <- c(lines, block("scorecard", scorecard_rows()))
writeLines(lines, file.path(opts$out, "tables.md"))

# ---- figures: one panel per run --------------------------------------------
run_label <- vapply(run_names, function(n) {
    h <- results[[n]]$settings$human
    if (is.null(h$model)) n
    else if (is.null(h$beta_choice)) sprintf("%s: %s human", n, h$model)
    else sprintf("%s: %s human, beta_choice %s", n, h$model, format(h$beta_choice))
}, "")
cs <- do.call(rbind, lapply(run_names, function(n) cbind(run = run_label[[n]], results[[n]]$cells, stringsAsFactors = FALSE)))
cs$run <- factor(cs$run, levels = run_label)
cs$adaptivity <- factor(cs$adaptivity, levels = c("fixed", "reactive", "predictive"))
cs$condition <- factor(paste(cs$inference, "condition"), levels = c("oracle condition", "bayesian condition"))
fill <- c(`oracle condition` = "#4C72B0", `bayesian condition` = "#DD8452")
dodge <- position_dodge(width = 0.8)
width <- 2 + 3.5 * length(run_names)
theme_set(theme_bw(base_size = 12) +
          theme(legend.position = "top", panel.grid.major.x = element_blank(),
                plot.subtitle = element_text(size = 9.5, colour = "grey25")))

floor_t <- if (is.null(optimal)) NA else mean(optimal$optimal)
top <- max(cs$completion_time_upper)
low <- if (is.na(floor_t)) min(cs$completion_time_lower) - 0.1 * (top - min(cs$completion_time_lower)) else floor_t
p1 <- ggplot(cs, aes(adaptivity, completion_time, fill = condition)) +
    geom_col(position = dodge, width = 0.75) +
    geom_errorbar(aes(ymin = completion_time_lower, ymax = completion_time_upper), position = dodge, width = 0.25) +
    geom_text(aes(y = completion_time_upper, label = sprintf("%.2f", completion_time)), position = dodge, vjust = -0.5, size = 3.2) +
    facet_wrap(~run, nrow = 1) +
    scale_fill_manual(values = fill, name = NULL) +
    coord_cartesian(ylim = c(low, top + 0.08 * (top - low)), expand = FALSE) +
    labs(x = "robot (predictive = oracle or bayesian, by condition)", y = "completion time [s]",
         title = "Completion time per robot",
         subtitle = paste0("mean of the per-participant means over stimuli; error bars: bootstrapped 95% CI (", B, " samples)",
                           if (is.na(floor_t)) "" else sprintf("\nthe y axis starts at the mean optimal time over stimuli, %.2f s", floor_t)))
if (!is.na(floor_t))
    p1 <- p1 + scale_y_continuous(breaks = function(lim) {
        b <- pretty(lim)
        sort(c(floor_t, b[b > floor_t + 0.04 * diff(lim)]))
    }, labels = function(b) ifelse(abs(b - floor_t) < 1e-9, sprintf("optimal %.2f", b), sprintf("%g", b)))
ggsave(file.path(opts$out, "completion_time.png"), p1, width = width, height = 4.8, dpi = 120)

half <- singles_per_participant / 2
p2 <- ggplot(cs, aes(adaptivity, robot_uncontested, fill = condition)) +
    geom_col(position = dodge, width = 0.75) +
    geom_errorbar(aes(ymin = robot_uncontested_lower, ymax = robot_uncontested_upper), position = dodge, width = 0.25) +
    geom_point(aes(y = robot_single, group = condition), position = dodge, shape = 4, size = 2.2, show.legend = FALSE) +
    geom_text(aes(y = robot_uncontested_upper, label = sprintf("%.1f", robot_uncontested)), position = dodge, vjust = -0.5, size = 3.2) +
    geom_hline(yintercept = half, linetype = "dotted") +
    facet_wrap(~run, nrow = 1) +
    scale_fill_manual(values = fill, name = NULL) +
    scale_y_continuous(expand = expansion(mult = c(0, 0.08)), limits = c(0, max(half, cs$robot_single, cs$robot_uncontested_upper) * 1.08)) +
    labs(x = "robot (predictive = oracle or bayesian, by condition)",
         y = "one-agent tasks done by the robot",
         title = "One-agent tasks done by the robot, per participant",
         subtitle = sprintf("bars: the paper's count (tasks the human was moving toward excluded), summed over the %d stimuli (%d one-agent tasks)\nerror bars: bootstrapped 95%% CI (%d samples); crosses: the raw count; dotted: half of the tasks",
                            length(layouts), singles_per_participant, B))
ggsave(file.path(opts$out, "robot_tasks.png"), p2, width = width, height = 4.6, dpi = 120)

pl <- do.call(rbind, lapply(run_names, function(n) cbind(run = run_label[[n]], results[[n]]$error_rate$per_layout, stringsAsFactors = FALSE)))
ord <- results[[1]]$error_rate$per_layout
pl$layout <- factor(pl$layout, levels = ord$layout[order(ord$estimate)])
pl$run <- factor(pl$run, levels = run_label)
means <- data.frame(run = factor(run_label, levels = run_label),
                    mean = vapply(results, function(r) 100 * r$error_rate$mean, 0))
p3 <- ggplot(pl, aes(layout, 100 * estimate, colour = run)) +
    annotate("rect", xmin = -Inf, xmax = Inf, ymin = 15, ymax = 41, alpha = 0.12, fill = "#DD8452") +
    geom_hline(yintercept = 27, linetype = "dotted", colour = "#B35806") +
    geom_hline(data = means, aes(yintercept = mean, colour = run), linetype = "dashed") +
    geom_pointrange(aes(ymin = 100 * (estimate - 1.96 * se), ymax = 100 * (estimate + 1.96 * se)),
                    size = 0.35, position = position_dodge(width = 0.5)) +
    scale_y_continuous(limits = c(0, max(45, 100 * max(pl$estimate + 2 * pl$se)))) +
    labs(x = sprintf("stimulus (ordered by the %s run)", run_names[1]), y = "error rate [% of steps]", colour = NULL,
         title = "Error rate of the bayesian robot per stimulus",
         subtitle = "estimate +/- 1.96 SE (stimuli fixed, participants random); dashed: each run's mean\nshaded: the paper's range across stimuli, 15%-41%; dotted: the paper's mean, 27%") +
    theme(axis.text.x = element_text(angle = 45, hjust = 1)) +
    guides(colour = guide_legend(ncol = 1))  # one run a line: the labels are long
ggsave(file.path(opts$out, "error_rate.png"), p3, width = 7, height = 5.2, dpi = 120)

writeLines(utils::capture.output(utils::sessionInfo()), file.path(opts$out, "sessionInfo.txt"))
invisible(TRUE)
