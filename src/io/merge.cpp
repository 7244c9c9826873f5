// Merging the shard files of a run into the file an unsharded run writes.

#include "hrc/io/merge.hpp"

#include "hrc/error.hpp"
#include "hrc/io/trial_files.hpp"
#include "hrc/io/trial_csv.hpp"

#include <cerrno>
#include <fstream>
#include <map>
#include <ostream>
#include <set>

namespace hrc {

RunMeta merge_shards(const std::vector<std::filesystem::path>& shards, std::ostream& out) {
    if (shards.empty()) throw InputError("merge: no shard files given");
    std::vector<RunMeta> metas;
    for (const auto& s : shards) {
        errno = 0;
        if (!std::ifstream(s, std::ios::binary))  // the shard itself first, then its settings
            throw InputError(s.string() + ": cannot open the shard (" + os_reason() + ")");
        metas.push_back(read_meta(s));
    }
    const RunMeta& first = metas.front();
    std::map<int, std::size_t> by_index;  // shard K -> position in `shards`
    for (std::size_t i = 0; i < shards.size(); ++i) {
        const RunMeta& m = metas[i];
        const std::string name = shards[i].string();
        if (m.settings != first.settings)
            throw InputError(name + ": its settings differ from " + shards.front().string() + "'s");
        if (m.shard.count != first.shard.count || m.total != first.total || m.timings != first.timings)
            throw InputError(name + ": shard " + std::to_string(m.shard.index) + "/" + std::to_string(m.shard.count) +
                             " is not from the same split as " + shards.front().string());
        if (!by_index.emplace(m.shard.index, i).second)
            throw InputError(name + ": shard " + std::to_string(m.shard.index) + " is given twice");
    }
    for (int k = 1; k <= first.shard.count; ++k)
        if (!by_index.count(k))
            throw InputError("merge: shard " + std::to_string(k) + "/" + std::to_string(first.shard.count) +
                             " is missing");
    std::set<std::string> seen;
    std::string header;
    std::vector<const std::vector<std::string>*> parts;
    std::vector<TrialCsv> files;
    files.reserve(shards.size());
    std::size_t expected_begin = 0;
    for (const auto& [k, i] : by_index) {
        const RunMeta& m = metas[i];
        const std::string name = shards[i].string();
        if (m.begin != expected_begin) throw InputError(name + ": its trials do not follow the previous shard's");
        expected_begin = m.end;
        files.push_back(read_trial_csv(shards[i]));
        const TrialCsv& csv = files.back();
        check_trial_header(csv.header, csv_header(m.timings), name);
        if (header.empty()) header = csv.header;
        if (csv.torn || csv.rows.size() != m.end - m.begin)
            throw InputError(name + ": has " + std::to_string(csv.rows.size()) + " complete rows, expected " +
                             std::to_string(m.end - m.begin) + " (an interrupted shard: run it again with --resume)");
        if (!checkpoint_holds(m, csv.rows))
            throw InputError(name + ": its rows were changed after hrc wrote them (their checksum differs from " +
                             meta_path(shards[i]).string() + ")");
        for (const auto& row : csv.rows) {
            const std::string key = trial_key(row);
            if (!seen.insert(key).second) throw InputError(name + ": trial " + key + " appears twice");
        }
    }
    if (expected_begin != first.total) throw InputError("merge: the shards do not cover every trial");
    out << header << '\n';
    RowsHash hash;
    for (const auto& csv : files)
        for (const auto& row : csv.rows) {
            out << row << '\n';
            hash.add(row);
        }
    RunMeta merged = first;
    merged.shard = {1, 1};
    merged.begin = 0;
    merged.end = first.total;
    merged.rows = first.total;
    merged.rows_fnv1a = hash.hex();
    return merged;
}

RunMeta merge_shard_files(const std::vector<std::filesystem::path>& shards, const std::filesystem::path& out) {
    // Into a temporary file first: the shards are read before anything is replaced.
    const std::filesystem::path tmp = out.string() + ".tmp";
    std::error_code ec;
    RunMeta merged;
    {
        errno = 0;
        std::ofstream file(tmp, std::ios::binary | std::ios::trunc);
        if (!file) throw InputError(tmp.string() + ": cannot open for writing (" + os_reason() + ")");
        try {
            merged = merge_shards(shards, file);
        } catch (...) {
            file.close();
            std::filesystem::remove(tmp, ec);
            throw;
        }
        if (!file.flush()) throw InputError(tmp.string() + ": write error (" + os_reason() + ")");
    }
    try {
        write_meta(out, merged);
    } catch (...) {
        std::filesystem::remove(tmp, ec);
        throw;
    }
    std::filesystem::rename(tmp, out, ec);
    if (ec) throw InputError(out.string() + ": cannot write (" + ec.message() + ")");
    return merged;
}

}  // namespace hrc
