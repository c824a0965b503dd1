#pragma once
// The contract every preset, however malformed, must keep: parseScene either accepts it or
// throws InputError with one line that says where ("fuzz.toml:3:7: …" or "--set …: …"). The
// libFuzzer target (preset_fuzzer.cpp) aborts when an input breaks it; the corpus test
// (preset_corpus_test.cpp) replays every input the fuzzer kept and requires the same.
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace windfx::fuzz {

/// The file name the checked presets are parsed under, which every message must start with.
inline constexpr const char* kFuzzPresetFile = "fuzz.toml";

/// A fuzz input is preset text; each line starting with "#set " (a TOML comment, so the text
/// stays a preset) also gives a `--set` assignment, so the fuzzer reaches the override parser.
std::vector<std::string> setAssignments(std::string_view input);

/// Why `message`, thrown as InputError for a preset parsed as kFuzzPresetFile, is not a proper
/// one-line located error; nothing when it is.
std::optional<std::string> messageViolation(const std::string& message);

struct PresetInputOutcome {
    bool accepted = false;                 // parseScene returned a scene
    std::optional<std::string> violation;  // what broke the contract (another exception, a bad message)
};

/// Parses `input` as a preset with its "#set " assignments and checks the contract.
PresetInputOutcome checkPresetInput(std::string_view input);

}  // namespace windfx::fuzz
