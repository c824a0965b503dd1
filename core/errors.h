#pragma once
// The two kinds of failure the CLI maps to exit codes: bad input or usage (2) and a runtime
// failure (1). Library code throws these; only the CLI turns them into exit codes.
#include <stdexcept>
#include <string>

namespace windfx {

/// The user's input is wrong: a preset key, a value, a flag, a path. Exit code 2.
class InputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Something failed while working on valid input: a disk error, a failed write. Exit code 1.
class RuntimeError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The run was stopped on request (SIGINT, SIGTERM) with its output whole; exits with the
/// shell's convention for the signal, 128 + its number.
class Interrupted : public std::runtime_error {
public:
    Interrupted(const std::string& message, int exitCode) : std::runtime_error(message), mExitCode(exitCode) {}
    int exitCode() const { return mExitCode; }

private:
    int mExitCode;
};

}  // namespace windfx
