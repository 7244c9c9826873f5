#pragma once
// Merging the shard files of an experiment run (hrc merge) into the file an
// unsharded run writes, byte for byte. Part of hrc::io.

#include "hrc/io/settings_file.hpp"

#include <filesystem>
#include <iosfwd>
#include <vector>

namespace hrc {

/// Checks that shard files form one complete run (same settings, shards 1..N
/// each once, every trial once) and writes the merged CSV. Returns the merged
/// run's meta (shard 1/1). Throws InputError naming the file at fault.
RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out);

/// merge_shards into the file `out` (through a temporary file: the shards are
/// read before anything is replaced) and its .meta.json. Returns the meta.
RunMeta merge_shard_files(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out);

}  // namespace hrc
