# Pastes generated blocks into a Markdown page, so that the page's numbers
# always come from a run's files (docs/results.md from docs/results/*.md).
#   Rscript scripts/analysis/fill_doc.R DOC.md SOURCE.md [SOURCE.md ...]
# A block is everything from a line "<!-- begin generated NAME -->" to the
# line "<!-- end generated NAME -->", both included. Every block of DOC is
# replaced by the block of the same NAME from the sources; a block of DOC that
# no source has is an error (the page would keep stale numbers), a source block
# the page does not show is fine. DOC is rewritten only when all is well.

stopf <- function(...) stop(sprintf(...), call. = FALSE)
a <- commandArgs(trailingOnly = TRUE)
if (length(a) < 2) stopf("usage: fill_doc.R DOC.md SOURCE.md [SOURCE.md ...]")
begin_re <- "^<!-- begin generated ([A-Za-z0-9_-]+) -->$"
end_line <- function(name) sprintf("<!-- end generated %s -->", name)

# The blocks of a file: a list NAME -> c(first line, last line).
blocks <- function(lines, path) {
    out <- list()
    i <- 1
    while (i <= length(lines)) {
        if (grepl(begin_re, lines[i])) {
            name <- sub(begin_re, "\\1", lines[i])
            j <- which(lines == end_line(name))
            j <- j[j > i]
            if (length(j) == 0) stopf("%s: line %d: block %s has no \"%s\"", path, i, name, end_line(name))
            inner <- if (j[1] > i + 1) lines[(i + 1):(j[1] - 1)] else character()
            if (any(grepl(begin_re, inner)))
                stopf("%s: line %d: block %s contains another block", path, i, name)
            if (!is.null(out[[name]])) stopf("%s: line %d: a second block %s", path, i, name)
            out[[name]] <- c(i, j[1])
            i <- j[1] + 1
        } else {
            if (grepl("^<!-- end generated ", lines[i])) stopf("%s: line %d: an end without a begin", path, i)
            i <- i + 1
        }
    }
    out
}

doc <- a[1]
if (!file.exists(doc)) stopf("%s: no such file", doc)
lines <- readLines(doc, warn = FALSE)
source_blocks <- list()
for (path in a[-1]) {
    if (!file.exists(path)) stopf("%s: no such file", path)
    src <- readLines(path, warn = FALSE)
    for (name in names(bl <- blocks(src, path))) {
        if (!is.null(source_blocks[[name]])) stopf("%s: block %s is also in another source", path, name)
        source_blocks[[name]] <- src[bl[[name]][1]:bl[[name]][2]]
    }
}
bl <- blocks(lines, doc)
missing <- setdiff(names(bl), names(source_blocks))
if (length(missing) > 0) stopf("%s: no source has the block(s) %s", doc, paste(missing, collapse = ", "))
# Replace from the last block up, so earlier line numbers stay valid.
for (name in rev(names(bl))) {
    r <- bl[[name]]
    lines <- c(if (r[1] > 1) lines[seq_len(r[1] - 1)], source_blocks[[name]],
               if (r[2] < length(lines)) lines[(r[2] + 1):length(lines)])
}
writeLines(lines, doc)
cat(sprintf("fill_doc.R: %s: %d block(s) filled (%s)\n", doc, length(bl), paste(names(bl), collapse = ", ")), file = stderr())
