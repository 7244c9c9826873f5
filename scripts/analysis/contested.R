# Who wins the contested one-agent tasks? Replays the first PARTICIPANTS
# participants' trials of an experiment with `hrc simulate --seed S --trace`
# and, at every one-agent completion, checks whether the other agent was
# heading for that task (docs/model.md §7's "contested"); the count must equal the
# trials file's `contested` for every trial.
#   Rscript scripts/analysis/contested.R HRC_BINARY LAYOUT_DIR TRIALS.csv PARTICIPANTS > contested.csv
# Writes robot,trials,contested,won_by_robot,won_by_human. docs/results.md
# uses it for the sensitivity of the robot's task count to that definition.
# The trials must have been run with hrc's default options (no options are
# passed to hrc simulate).
a <- commandArgs(trailingOnly = TRUE)
if (length(a) != 4) stop("usage: contested.R HRC_BINARY LAYOUT_DIR TRIALS.csv PARTICIPANTS", call. = FALSE)
files <- sort(list.files(a[2], pattern = "\\.json$", full.names = TRUE))
files <- files[!basename(files) %in% c("selection.json", "generation.json")]
# The CSV's layout column is the file name without .json (not the "name" inside).
names(files) <- sub("\\.json$", "", basename(files))
d <- utils::read.csv(a[3], colClasses = c(seed = "character", layout = "character"))
d <- d[d$participant < as.integer(a[4]), ]
trace <- tempfile(fileext = ".jsonl")
n <- matrix(0, 4, 4, dimnames = list(c("fixed", "reactive", "oracle", "bayesian"),
                                     c("trials", "contested", "won_by_robot", "won_by_human")))
singles <- list()
for (k in seq_len(nrow(d))) {
    r <- d[k, ]
    f <- files[[r$layout]]
    if (is.null(singles[[f]])) {
        lay <- jsonlite::fromJSON(f)
        singles[[f]] <- lay$tasks$id[lay$tasks$type == "single"]
    }
    out <- system2(a[1], c("simulate", shQuote(f), "--robot", r$robot, "--seed", r$seed, "--trace", trace, "--force"), stdout = TRUE)
    sim <- jsonlite::fromJSON(paste(out, collapse = ""))
    if (abs(sim$completion_time - r$completion_time) > 1e-9 * max(1, r$completion_time))
        stop(sprintf("%s %s seed %s: hrc simulate does not replay the trial (completion %.17g vs %.17g)",
                     r$layout, r$robot, r$seed, sim$completion_time, r$completion_time), call. = FALSE)
    lines <- readLines(trace)
    lines <- lines[!grepl('"type":"step"', lines, fixed = TRUE)]
    events <- jsonlite::fromJSON(paste0("[", paste(lines, collapse = ","), "]"), simplifyVector = FALSE)
    target <- c(robot = "", human = "")
    mine <- 0
    for (e in events) {
        if (identical(e$type, "replan") && e$status != "infeasible" && length(e$robot) == 0) target["robot"] <- ""
        if (!identical(e$type, "event")) next
        if (e$event == "robot_target") target["robot"] <- e$task
        else if (e$event == "human_target") target["human"] <- e$task
        else if (e$event == "complete") {
            if (e$task %in% singles[[f]] && e$by %in% c("robot", "human")) {
                other <- if (e$by == "robot") "human" else "robot"
                if (target[other] == e$task) {
                    mine <- mine + 1
                    col <- paste0("won_by_", e$by)
                    n[r$robot, col] <- n[r$robot, col] + 1
                }
            }
            target[target == e$task] <- ""
        }
    }
    if (mine != r$contested)
        stop(sprintf("%s %s seed %s: %d contested in the trace, %d in the trials file", r$layout, r$robot, r$seed, mine, r$contested), call. = FALSE)
    n[r$robot, "trials"] <- n[r$robot, "trials"] + 1
    n[r$robot, "contested"] <- n[r$robot, "contested"] + r$contested
}
utils::write.csv(data.frame(robot = rownames(n), n, row.names = NULL), stdout(), row.names = FALSE, quote = FALSE)
