#pragma once
// Small pieces the CLI's subcommands share.

#include "hrc/allocation.hpp"
#include "hrc/allocator_factory.hpp"
#include "hrc/error.hpp"
#include "hrc/random.hpp"
#include "hrc/trial_setup.hpp"

#include <CLI/CLI.hpp>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace hrc::cli {

/// A wrong command line (a bad option value, options that do not go
/// together, a task id the layout does not have): exit 2, like CLI11's own
/// usage errors. Bad input files and failures stay hrc::Error: exit 1.
class UsageError : public Error {
public:
    using Error::Error;
};

/// A library parameter (Error::parameter) and the option that sets it, for
/// the commands' own parameters; the trial's are hrc/trial_setup.hpp's table.
struct OptionName {
    std::string_view parameter, option;
};

/// The message of `e`, with the option that sets its parameter in the
/// parameter's place ("beta_choice -1 must be ..." -> "--beta-choice -1 must be
/// ..."): one of `names`, else the trial's table's option.
inline std::string in_option_terms(const Error& e, std::span<const OptionName> names = {}) {
    const std::string message = e.what();
    for (const OptionName& n : names)
        if (e.parameter() == n.parameter && message.starts_with(n.parameter))
            return std::string(n.option) + message.substr(n.parameter.size());
    return spelled_message(e, Spelling::cli);
}

/// Runs `f` (the library's validation of what the options set) and turns its
/// ParameterError into a UsageError, in the options' terms (`names`).
template <class F>
void as_usage(F&& f, std::span<const OptionName> names = {}) {
    try {
        f();
    } catch (const ParameterError& e) {
        throw UsageError(in_option_terms(e, names));
    }
}

/// A seed: decimal digits, at most 2^53 - 1 (so that it survives tools that
/// read numbers as doubles); "-1" is not silently 2^64 - 1.
inline const CLI::Validator seed_value(
    [](std::string& text) -> std::string {
        std::uint64_t v = 0;
        const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
        if (text.empty() || text.find_first_not_of("0123456789") != std::string::npos ||
            ptr != text.data() + text.size())
            return text + " is not a seed (a whole number from 0 to 2^53 - 1 = " + std::to_string(max_seed) + ")";
        if (ec == std::errc::result_out_of_range || v > max_seed)
            return text + " is above the largest seed, 2^53 - 1 = " + std::to_string(max_seed);
        return "";
    },
    "SEED", "seed");

/// A whole number ("2.5" is not one, rather than "out of range").
inline const CLI::Validator integer_value(
    [](std::string& text) -> std::string {
        long long v = 0;
        const char* first = text.data() + (text.starts_with('+') ? 1 : 0);
        const auto [ptr, ec] = std::from_chars(first, text.data() + text.size(), v);
        if (text.empty() || ptr != text.data() + text.size() ||
            (ec != std::errc() && ec != std::errc::result_out_of_range))
            return text + " is not a whole number";
        return "";
    },
    "INT", "integer");

/// `old` as a hidden, deprecated spelling of the option `current` (same
/// variable): still works, with one line on stderr.
template <class T>
CLI::Option* deprecated_alias(CLI::App& cmd, const std::string& old, CLI::Option* current, T& variable) {
    const std::string now = current->get_name();
    CLI::Option* alias = cmd.add_option(old, variable, "deprecated: use " + now)->group("");
    // Checked once the whole command line is parsed, so the order of the two does not matter.
    alias->check(CLI::Validator(
        [old, now, current](std::string&) -> std::string {
            if (current->count() > 0) return "give " + now + " only (" + old + " is its deprecated spelling)";
            std::cerr << "hrc: " << old << " is deprecated, use " << now << "\n";
            return "";
        },
        "", ""));
    return alias;
}

/// Refuses to replace an existing output without --force (exit 1, naming the file).
inline void refuse_overwrite(const std::filesystem::path& path, bool force, std::string_view hint = "") {
    std::error_code ec;
    if (force || !std::filesystem::exists(path, ec)) return;
    throw InputError(path.string() + ": exists; add --force to replace it" + std::string(hint));
}

/// The folder of the shipped paper stimuli, for `command` (hrc experiment, hrc
/// fit) run without --layouts. A binary in its build tree finds the source
/// tree's data/layouts/paper; any other (installed, or copied elsewhere) finds
/// <dir of the binary>/../share/hrc/layouts/paper. Throws InputError naming
/// where it looked when neither is there.
std::filesystem::path default_stimuli(std::string_view command);

/// "X,Y" -> a finite point (each coordinate as std::from_chars reads it, with
/// an optional leading "+"); throws UsageError naming the option and the value.
inline Vec2 parse_point(const std::string& text, const std::string& option) {
    const auto bad = [&](const std::string& why) {
        return UsageError(option + ": " + quoted_excerpt(text) + " is not a point X,Y (" + why + ")");
    };
    const auto comma = text.find(',');
    if (comma == std::string::npos) throw bad("no comma");
    double xy[2] = {0, 0};
    const std::string parts[2] = {text.substr(0, comma), text.substr(comma + 1)};
    for (int i = 0; i < 2; ++i) {
        const std::string& part = parts[i];
        const char* first = part.data();
        const char* end = part.data() + part.size();
        if (part.size() > 1 && part[0] == '+' && part[1] != '-' && part[1] != '+') ++first;
        const auto [ptr, ec] = std::from_chars(first, end, xy[i]);
        if (ec == std::errc::result_out_of_range && ptr == end) throw bad(quoted_excerpt(part) + " is out of range");
        if (part.empty() || ec != std::errc() || ptr != end) throw bad(quoted_excerpt(part) + " is not a number");
        if (!std::isfinite(xy[i])) throw bad(quoted_excerpt(part) + " is not finite");
    }
    return {xy[0], xy[1]};
}

/// Was the option given on the command line?
inline bool given(const CLI::Option* option) { return option != nullptr && option->count() > 0; }

/// The allocator of `kind` (make_allocator), its errors in the options'
/// terms: bad options a usage error, a kind this build lacks an input error.
inline std::unique_ptr<Allocator> cli_allocator(AllocatorKind kind, AllocatorOptions options) {
    try {
        return make_allocator(kind, options);
    } catch (const ParameterError& e) {
        throw UsageError(in_option_terms(e));
    } catch (const InputError& e) {
        throw InputError(in_option_terms(e));
    }
}

/// The allocators of `kind` for a batch's workers, one made here first so
/// that a kind this build lacks is refused before any work.
inline std::function<std::unique_ptr<Allocator>()> allocator_factory(AllocatorKind kind, AllocatorOptions options) {
    (void)cli_allocator(kind, options);
    return [kind, options] { return make_allocator(kind, options); };
}

}  // namespace hrc::cli
