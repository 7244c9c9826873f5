# Each stimulus's optimal makespan (`hrc allocate LAYOUT --allocator search`),
# keyed by the layout file's stem, the `layout` column `hrc experiment` writes.
#   Rscript scripts/analysis/optimal.R HRC_BINARY LAYOUT_DIR > optimal.csv
a <- commandArgs(trailingOnly = TRUE)
if (length(a) != 2) stop("usage: optimal.R HRC_BINARY LAYOUT_DIR", call. = FALSE)
files <- sort(list.files(a[2], pattern = "\\.json$", full.names = TRUE))
files <- files[!basename(files) %in% c("selection.json", "generation.json")]
if (length(files) == 0) stop(sprintf("%s: no layouts", a[2]), call. = FALSE)
rows <- lapply(files, function(f) {
    name <- sub("\\.json$", "", basename(f))
    out <- system2(a[1], c("allocate", shQuote(f), "--allocator", "search"), stdout = TRUE)
    plan <- jsonlite::fromJSON(paste(out, collapse = ""))
    if (!identical(plan$status, "optimal")) stop(sprintf("%s: allocation status %s", f, plan$status), call. = FALSE)
    data.frame(layout = name, optimal = plan$makespan)
})
utils::write.csv(do.call(rbind, rows), stdout(), row.names = FALSE, quote = FALSE)
