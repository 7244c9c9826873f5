#pragma once
// Writing a whole text file: the one helper behind the files the CLI writes in
// one piece (layouts, SVG, the replay page), so that every failure reads the
// same and gives the OS's reason. Part of hrc::io.

#include <filesystem>
#include <string_view>

namespace hrc {

/// Writes `text` to `path` (created or truncated; bytes as they are). Without
/// `force` an existing file is refused. Throws InputError
/// "PATH: exists; add --force to replace it", "PATH: cannot open for writing
/// (OS reason)" or "PATH: write error (OS reason)".
void write_text_file(const std::filesystem::path& path, std::string_view text, bool force);

}  // namespace hrc
