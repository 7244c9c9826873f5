#pragma once
// The one exception family of hrc. Broken preconditions and bad input throw a
// subclass of hrc::Error whose message names the culprit (file, key, value);
// expected outcomes such as "infeasible" or "time limit" are values in results.

#include <stdexcept>
#include <string>

namespace hrc {

/// Base of every exception hrc throws.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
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

}  // namespace hrc
