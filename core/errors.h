#pragma once
// The two kinds of failure the CLI maps to exit codes: bad input or usage (2) and a runtime
// failure (1). Library code throws these; only the CLI turns them into exit codes.
#include <cstdio>
#include <stdexcept>
#include <string>
#include <string_view>

namespace windfx {

/// A message as one line: the control characters a value brought in (a newline in a preset
/// string, a terminal escape in a file name) are shown escaped ("\n", "\x1b"), so they can
/// neither split the CLI's one-line error nor drive the terminal.
inline std::string oneLine(std::string_view message)
{
    std::string line;
    line.reserve(message.size());
    for (const char c : message) {
        const auto byte = static_cast<unsigned char>(c);
        if (c == '\n') {
            line += "\\n";
        } else if (c == '\r') {
            line += "\\r";
        } else if (c == '\t') {
            line += "\\t";
        } else if (byte < 0x20 || byte == 0x7f) {
            char escaped[5];
            std::snprintf(escaped, sizeof escaped, "\\x%02x", byte);
            line += escaped;
        } else {
            line += c;
        }
    }
    return line;
}

/// The user's input is wrong: a preset key, a value, a flag, a path. Exit code 2.
class InputError : public std::runtime_error {
public:
    explicit InputError(std::string_view message) : std::runtime_error(oneLine(message)) {}
};

/// Something failed while working on valid input: a disk error, a failed write. Exit code 1.
class RuntimeError : public std::runtime_error {
public:
    explicit RuntimeError(std::string_view message) : std::runtime_error(oneLine(message)) {}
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
