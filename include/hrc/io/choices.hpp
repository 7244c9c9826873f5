#pragma once
// The choices CSV (docs/fitting.md): one row per decision of the human, what
// `hrc experiment --choices` and `hrc simulate --choices` write and `hrc fit`
// reads. The same format is what a study with real participants would record:
// where the human stood, which tasks were left, where the robot was visibly
// going, and which task the human chose.

#include "hrc/choice_record.hpp"
#include "hrc/error.hpp"
#include "hrc/layout.hpp"

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

namespace hrc {

/// Writes the header line (with '\n').
void write_choices_header(std::ostream& out);

/// Writes one row (with '\n'): strings quoted as RFC 4180 needs, numbers as
/// format_number (shortest round trip), `remaining` joined by ';'. Throws
/// InputError for an id that contains ';' or is empty, no remaining task, or
/// a non-finite t or position.
void write_choice_row(std::ostream& out, const ChoiceRecord& record);

/// Reads a choices CSV (RFC 4180: quoted fields, "" escapes, LF or CRLF line
/// ends, an optional UTF-8 BOM; blank lines are skipped). The header must be
/// exactly the columns above. Every field is validated; an error throws
/// InputError "SOURCE:LINE: column N (NAME): ..." naming the line and the
/// column (1-based field number and header name). Records keep their line in `line`.
std::vector<ChoiceRecord> read_choices(std::istream& in, const std::string& source_name);

/// read_choices of a file, named by its path in errors ("PATH: cannot open the
/// choices file"), which must hold at least one decision.
std::vector<ChoiceRecord> read_choices_file(const std::filesystem::path& path);

/// The layouts of a folder, each named by its file stem: a choices CSV names a
/// layout so (docs/model.md §7.8), as the experiment CSV does; the "name" in
/// the file is only a label.
std::vector<Layout> load_choice_layouts(const std::filesystem::path& dir);

}  // namespace hrc
