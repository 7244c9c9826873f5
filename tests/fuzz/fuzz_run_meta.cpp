// Fuzz harness: the run-settings reader (parse_meta, FILE.csv.meta.json of
// hrc experiment --out) and settings_difference. Accepted settings are
// consistent (begin <= end <= total, a valid shard) and equal to themselves.

#include "harness.hpp"

#include "hrc/error.hpp"
#include "hrc/io/merge.hpp"
#include "hrc/io/settings_file.hpp"
#include "hrc/io/summary.hpp"
#include "hrc/io/trial_files.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    using hrc::fuzz::require;
    hrc::RunMeta meta;
    try {
        meta = hrc::parse_meta(hrc::fuzz::as_text(data, size), "fuzz");
    } catch (const hrc::Error&) {
        return 0;
    }
    require(meta.begin <= meta.end && meta.end <= meta.total, "begin/end/total are inconsistent");
    require(meta.shard.index >= 1 && meta.shard.index <= meta.shard.count, "the shard is invalid");
    require(meta.rows <= meta.end - meta.begin, "more checkpointed rows than trials");
    require(hrc::settings_difference(meta.settings, meta.settings).empty(), "settings differ from themselves");
    (void)hrc::settings_difference(meta.settings, R"({"design":"paper","seed":1,"layouts":[{"name":"a"}]})");
    (void)hrc::settings_difference(R"({"seed":[1,2]})", meta.settings);
    return 0;
}
