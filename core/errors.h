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

}  // namespace windfx
