#pragma once
// The one exception family of hrc. Broken preconditions and bad input throw a
// subclass of hrc::Error whose message names the culprit (file, key, value);
// expected outcomes such as "infeasible" or "time limit" are values in results.

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace hrc {

/// Base of every exception hrc throws. When the message starts with the name
/// of the parameter or input that is wrong (`parameter()`, e.g. "beta_choice"),
/// a front end can say it in its own terms: the CLI puts its option there
/// ("--beta-choice"), so that the check itself lives in the library only.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
    /// `message` starts with `parameter`.
    Error(std::string parameter, const std::string& message)
        : std::runtime_error(message), parameter_(std::move(parameter)) {}
    /// The name the message starts with; empty when the message names none.
    const std::string& parameter() const noexcept { return parameter_; }

private:
    std::string parameter_;
};

/// Malformed or invalid input data: a layout file, a CSV trajectory, a config.
class InputError : public Error {
public:
    using Error::Error;
};

/// A parameter outside its valid range (gamma not in (0,1), K < 3, ...).
class ParameterError : public Error {
public:
    using Error::Error;
};

/// An allocation problem that is malformed (bad task index, bad forced task).
class ProblemError : public Error {
public:
    using Error::Error;
};

/// A solver failed in a way that is not an expected outcome (GLPK internal error).
class SolverError : public Error {
public:
    using Error::Error;
};

/// A branch hrc's own invariants rule out was reached: a bug in hrc, never bad input.
class LogicError : public Error {
public:
    using Error::Error;
};

/// A long call's caller asked it to stop (a stop flag it was given, e.g. at
/// Ctrl-C): not a failure, and the call returns nothing of its work.
class Stopped : public Error {
public:
    using Error::Error;
};

/// The OS's reason for the last failed file operation (errno), for messages
/// such as "out.csv: cannot open for writing (Permission denied)".
inline std::string os_reason(int err = errno) { return err != 0 ? std::strerror(err) : "unknown reason"; }

/// `text` as it may appear in a one-line message: in double quotes, at most
/// `max` bytes of it (then "..."), and every byte that is not printable
/// ASCII (a binary file's bytes, a line break, UTF-8) as \xHH, so that no
/// message echoes control bytes to a terminal.
inline std::string quoted_excerpt(std::string_view text, std::size_t max = 60) {
    static constexpr char hex[] = "0123456789abcdef";
    std::string out = "\"";
    for (std::size_t i = 0; i < text.size() && i < max; ++i) {
        const auto c = static_cast<unsigned char>(text[i]);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c >= 0x20 && c < 0x7f) {
            out += static_cast<char>(c);
        } else {
            out += "\\x";
            out += hex[c >> 4];
            out += hex[c & 15];
        }
    }
    if (text.size() > max) out += "...";
    return out + "\"";
}

}  // namespace hrc
