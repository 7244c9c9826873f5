# The analysis of a keys study (hrc serve --control keys; docs/study-analysis.md
# "A keys study"), from the files `hrc study export` writes: participants.csv,
# trials.csv, trajectories.csv.
#   Rscript scripts/analysis/keys.R --study DIR --out OUT --hrc HRC --layouts DIR
#           [--seed S] [--simulated N]
# Participants who failed an attention check or did not complete are
# excluded, as in study.R. Writes OUT/keys.json, OUT/keys.md, OUT/keys.png.
#
#  - H1 and H2 for the three robots (fixed, reactive, bayesian; all within
#    participants): per participant and robot the mean completion time over
#    stimuli, and the sums of one-agent tasks the robot did (the paper's
#    uncontested count and the raw count); lmer(y ~ robot + (1 | participant)),
#    anova() (Satterthwaite), the three pairwise contrasts (emmeans, mvt).
#  - The bayesian robot's error rate on the participants' own motion (both
#    readings, docs/model.md §7.1, the target the next task reached, §3.10),
#    beside the same robot's against hrc's Bezier avatar and its steering
#    human on the same stimuli (hrc experiment --design all, N simulated
#    participants, --simulated, default 40): the mean of the participants'
#    means, with a bootstrap 95% CI.
#  - How early the MAP goal settles on the true target: every bayesian trial
#    replayed from its trajectory with hrc simulate --trace (exactly the
#    live trial), and for each movement (from one task reached to the next,
#    the human not waiting) the share of the movement's observations before
#    the MAP goal is the target from then on (0: from the first observation;
#    1: not even at the last one); the same for the Bezier avatar and the
#    steering human (one simulated trial per stimulus and seed 1..4).

args <- commandArgs(trailingOnly = FALSE)
here <- dirname(normalizePath(sub("^--file=", "", args[grep("^--file=", args)][1])))
source(file.path(here, "common.R"))
suppressPackageStartupMessages({
    library(ggplot2)
    library(jsonlite)
})

opts <- list(study = NULL, out = NULL, hrc = NULL, layouts = NULL, seed = "20160509", simulated = "40")
a <- commandArgs(trailingOnly = TRUE)
i <- 1
while (i <= length(a)) {
    k <- sub("^--", "", a[i])
    if (!(k %in% names(opts)) || i == length(a)) stopf("keys.R: bad argument %s", a[i])
    opts[[k]] <- a[i + 1]
    i <- i + 2
}
for (k in c("study", "out", "hrc", "layouts")) if (is.null(opts[[k]])) stopf("keys.R: --%s is required", k)
set.seed(as.integer(opts$seed))
dir.create(opts$out, showWarnings = FALSE, recursive = TRUE)
tmp <- tempfile("hrc-keys-")
dir.create(tmp)
on.exit(unlink(tmp, recursive = TRUE), add = TRUE)

# ---- the export ---------------------------------------------------------------------
pa <- utils::read.csv(file.path(opts$study, "participants.csv"), colClasses = "character", na.strings = character())
for (v in c("participant", "condition", "attention_colours_ok", "attention_final", "completed"))
    if (!(v %in% names(pa))) stopf("%s/participants.csv: no column %s", opts$study, v)
if (any(pa$condition != "bayesian"))
    stopf("%s/participants.csv: a keys study's participants are all in the bayesian condition, found %s",
          opts$study, pa$condition[pa$condition != "bayesian"][1])
included <- pa$participant[pa$attention_colours_ok == "1" & pa$attention_final == "1" & pa$completed == "1"]
if (length(included) < 2) stopf("%s: need at least 2 included participants, found %d", opts$study, length(included))

d <- read_trials(file.path(opts$study, "trials.csv"))
if (any(d$robot == "oracle")) stopf("%s/trials.csv: an oracle trial: not a keys study", opts$study)
d <- d[as.character(d$participant) %in% included, ]
d$participant <- droplevels(d$participant)
d$robot <- factor(as.character(d$robot), levels = c("fixed", "reactive", "bayesian"))
tr <- utils::read.csv(file.path(opts$study, "trajectories.csv"),
                      colClasses = c(participant = "character", trial = "integer", layout = "character",
                                     robot = "character", seed = "character", t = "numeric", x = "numeric",
                                     y = "numeric"))
if (nrow(tr) == 0) stopf("%s/trajectories.csv: no samples: not a keys study (hrc serve --control keys)", opts$study)
d$trial <- stats::ave(seq_len(nrow(d)), d$participant, FUN = seq_along)  # the export's order: main trials from 1

# ---- H1 and H2 --------------------------------------------------------------------
pm <- participant_means(d)
pm$robot <- factor(as.character(pm$robot), levels = levels(d$robot))
model <- function(y) {
    m <- quiet_lmer(stats::as.formula(paste(y, "~ robot + (1 | participant)")), pm)
    emm <- suppressMessages(emmeans::emmeans(m, ~robot, lmer.df = "satterthwaite"))
    ct <- emmeans::contrast(emm, list(`fixed-reactive` = c(1, -1, 0), `fixed-bayesian` = c(1, 0, -1),
                                      `reactive-bayesian` = c(0, 1, -1)))
    means <- as.data.frame(summary(emm))
    list(anova = anova_table(m)$robot,
         means = stats::setNames(as.list(means$emmean), as.character(means$robot)),
         contrasts = contrast_frame(ct, c("fixed-reactive", "fixed-bayesian", "reactive-bayesian"), "robot"))
}
h1 <- model("completion_time")
h2 <- model("robot_uncontested")
h2_raw <- model("robot_single")

# ---- the error rate: people steering beside hrc's simulated humans ---------------------
jobs <- max(1L, parallel::detectCores())
simulate_experiment <- function(human) {
    f <- file.path(tmp, paste0("sim-", human, ".csv"))
    status <- system2(opts$hrc, c("experiment", "--layouts", opts$layouts, "--participants", opts$simulated,
                                  "--design", "all", "--human", human, "--jobs", jobs, "--out", f),
                      stdout = FALSE, stderr = FALSE)
    if (status != 0) stopf("keys.R: hrc experiment --human %s failed (exit %d)", human, status)
    s <- utils::read.csv(f)
    s[s$robot == "bayesian" & s$status == "ok", ]
}
rate_row <- function(who, rows) {
    per <- function(v) as.numeric(tapply(rows[[v]], rows$participant, mean))
    lit <- per("error_rate")
    bel <- per("error_rate_belief")
    list(human = who, participants = length(lit), trials = nrow(rows), error_rate = mean(lit),
         error_rate_ci = boot_ci(lit), error_rate_belief = mean(bel), error_rate_belief_ci = boot_ci(bel))
}
people_bayes <- d[d$robot == "bayesian" & d$status == "ok", ]
rates <- list(rate_row("people steering (this study)", people_bayes),
              rate_row("Bezier avatar (hrc's sees-robot human, simulated)", simulate_experiment("sees-robot")),
              rate_row("steering human (hrc's, simulated)", simulate_experiment("steering")))

# ---- how early the MAP goal settles -------------------------------------------------
# One trace's movements: for each task the human reached (it started to wait
# on it, or completed it), the observations since the reach before while the
# human did not wait, and the share of them before the MAP goal is the
# reached task from then on.
settle_of_trace <- function(path) {
    lines <- readLines(path, warn = FALSE)
    steps <- lines[grepl('^\\{"type":"step"', lines)]
    events <- lines[grepl('^\\{"type":"event"', lines)]
    if (!length(steps) || !length(events)) return(numeric())
    st <- jsonlite::stream_in(textConnection(steps), verbose = FALSE)
    ev <- jsonlite::stream_in(textConnection(events), verbose = FALSE)
    if (is.null(ev$by)) ev$by <- ""
    reach <- ev[(ev$event == "wait" & ev$by == "human") | (ev$event == "complete" & ev$by %in% c("human", "both")), ]
    reach <- reach[!duplicated(reach$task), ]  # a joint task: the wait was the reach, not its completion
    belief <- as.matrix(st$belief)
    map <- colnames(belief)[max.col(belief, ties.method = "first")]
    out <- numeric()
    start <- 0
    for (k in seq_len(nrow(reach))) {
        end <- reach$t[k]
        in_move <- st$t > start & st$t <= end & !st$human_waiting
        if (sum(in_move) >= 2) {
            right <- map[in_move] == reach$task[k]
            wrong_last <- max(c(0, which(!right)))
            out <- c(out, wrong_last / length(right))
        }
        start <- end
    }
    out
}
layout_file <- function(name) file.path(opts$layouts, paste0(name, ".json"))
trace_settle <- function(args, tag) {
    f <- file.path(tmp, paste0(tag, ".jsonl"))
    status <- system2(opts$hrc, c("simulate", args, "--robot", "bayesian", "--trace", f, "--force"),
                      stdout = FALSE, stderr = FALSE)
    if (status != 0) stopf("keys.R: hrc simulate %s failed (exit %d)", paste(args, collapse = " "), status)
    settle_of_trace(f)
}
settle <- list()
keys_bayes <- unique(tr[tr$robot == "bayesian" & tr$participant %in% included, c("participant", "trial", "layout")])
people <- numeric()
for (k in seq_len(nrow(keys_bayes))) {
    s <- tr[tr$participant == keys_bayes$participant[k] & tr$trial == keys_bayes$trial[k], c("t", "x", "y")]
    f <- file.path(tmp, "trajectory.csv")
    utils::write.csv(s, f, row.names = FALSE, quote = FALSE)
    people <- c(people, trace_settle(c(layout_file(keys_bayes$layout[k]), "--human", "trajectory", "--trajectory", f),
                                     "people"))
}
settle[["people steering (this study)"]] <- people
stimuli <- sub("\\.json$", "", list.files(opts$layouts, pattern = "\\.json$"))
stimuli <- setdiff(stimuli, c("selection", "generation"))  # not layouts (hrc experiment skips them too)
for (h in c("sees-robot", "steering")) {
    v <- numeric()
    for (l in stimuli) for (seed in 1:4)
        v <- c(v, trace_settle(c(layout_file(l), "--human", h, "--seed", seed), h))
    settle[[if (h == "steering") "steering human (hrc's, simulated)" else "Bezier avatar (hrc's sees-robot human, simulated)"]] <- v
}
settle_rows <- lapply(names(settle), function(who) {
    v <- settle[[who]]
    list(human = who, movements = length(v), median = stats::median(v), mean = mean(v),
         settled_from_start = mean(v == 0), never = mean(v == 1))
})

# ---- the files -------------------------------------------------------------------
json <- list(study = normalizePath(opts$study), participants = nrow(pa), included = length(included),
             trials = nrow(d), h1 = h1, h2 = h2, h2_raw = h2_raw, error_rates = rates, settle = settle_rows)
writeLines(jsonlite::toJSON(json, auto_unbox = TRUE, digits = NA, pretty = TRUE, dataframe = "rows"),
           file.path(opts$out, "keys.json"))

f3 <- function(x) formatC(x, format = "f", digits = 3)
f2 <- function(x) formatC(x, format = "f", digits = 2)
pv <- function(p) if (p < 0.001) "<0.001" else f3(p)
model_md <- function(title, m, unit) {
    c(sprintf("**%s** (F(%.0f, %.1f) = %s, p = %s). Means: %s.", title, m$anova$numdf, m$anova$dendf, f2(m$anova$F),
              pv(m$anova$p), paste(sprintf("%s %s%s", names(m$means), f2(unlist(m$means)), unit), collapse = ", ")),
      "", "| contrast | estimate | SE | df | t | p (mvt) |", "|---|---|---|---|---|---|",
      sprintf("| %s | %s | %s | %s | %s | %s |", m$contrasts$contrast, f2(m$contrasts$estimate), f2(m$contrasts$se),
              formatC(m$contrasts$df, format = "f", digits = 1), f2(m$contrasts$t), vapply(m$contrasts$p, pv, "")), "")
}
md <- c("<!-- begin generated keys -->",
        sprintf("A keys study: %d participants, %d included (attention checks passed, completed), %d main trials.",
                nrow(pa), length(included), nrow(d)), "",
        model_md("H1, completion time [s]", h1, " s"),
        model_md("H2, one-agent tasks the robot did, uncontested (sum over stimuli)", h2, ""),
        model_md("H2, one-agent tasks the robot did, raw", h2_raw, ""),
        "**The bayesian robot's error rate** (the mean of participants' means, bootstrap 95% CI):", "",
        "| human | participants | trials | error_rate (literal) | error_rate_belief |", "|---|---|---|---|---|",
        vapply(rates, function(r) sprintf("| %s | %d | %d | %s [%s, %s] | %s [%s, %s] |", r$human, r$participants,
                                          r$trials, f3(r$error_rate), f3(r$error_rate_ci[1]), f3(r$error_rate_ci[2]),
                                          f3(r$error_rate_belief), f3(r$error_rate_belief_ci[1]),
                                          f3(r$error_rate_belief_ci[2])), ""), "",
        "**How early the MAP goal settles on the true target**: the share of a movement's observations before the MAP goal is the task reached next, from then on to the end (0: from the first observation; 1: not even at the last):", "",
        "| human | movements | median | mean | settled from the start | never settled |", "|---|---|---|---|---|---|",
        vapply(settle_rows, function(r) sprintf("| %s | %d | %s | %s | %s | %s |", r$human, r$movements, f3(r$median),
                                                f3(r$mean), f3(r$settled_from_start), f3(r$never)), ""),
        "<!-- end generated keys -->")
writeLines(md, file.path(opts$out, "keys.md"))

sd <- do.call(rbind, lapply(names(settle), function(who) data.frame(human = who, share = settle[[who]])))
theme_set(theme_bw(base_size = 12))
p <- ggplot(sd, aes(share, colour = human)) + stat_ecdf(geom = "step", linewidth = 0.9) +
    scale_x_continuous(limits = c(0, 1)) +
    labs(x = "share of the movement before the MAP goal settles on the task reached next",
         y = "cumulative share of movements", colour = NULL,
         title = "How early the bayesian robot knows where the human is going") +
    theme(legend.position = "bottom", legend.direction = "vertical")
ggsave(file.path(opts$out, "keys.png"), p, width = 7.5, height = 5.5, dpi = 120)
cat(md[-c(1, length(md))], sep = "\n")
