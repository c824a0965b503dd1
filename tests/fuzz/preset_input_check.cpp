#include "tests/fuzz/preset_input_check.h"

#include <exception>
#include <filesystem>

#include "core/errors.h"
#include "engine/scene/scene.h"

namespace windfx::fuzz {

std::vector<std::string> setAssignments(std::string_view input)
{
    constexpr std::string_view prefix = "#set ";
    std::vector<std::string> assignments;
    std::size_t begin = 0;
    while (begin < input.size()) {
        std::size_t end = input.find('\n', begin);
        if (end == std::string_view::npos) end = input.size();
        const std::string_view line = input.substr(begin, end - begin);
        if (line.substr(0, prefix.size()) == prefix) assignments.emplace_back(line.substr(prefix.size()));
        begin = end + 1;
    }
    return assignments;
}

std::optional<std::string> messageViolation(const std::string& message)
{
    if (message.empty()) return "an empty message";
    for (char c : message) {
        if (c == '\n' || c == '\r') return "a message of more than one line: " + message;
    }
    const std::string file = kFuzzPresetFile;
    if (message.rfind(file, 0) != 0 && message.rfind("--set ", 0) != 0) {
        return "a message that names neither " + file + " nor the --set option: " + message;
    }
    return std::nullopt;
}

PresetInputOutcome checkPresetInput(std::string_view input)
{
    // Relative level-set paths resolve in a folder that does not exist, so no input reads a
    // project file by a relative name.
    const std::string noFolder = (std::filesystem::temp_directory_path() / "windfx-fuzz-no-such-folder").string();
    try {
        const SceneDef scene = parseScene(input, kFuzzPresetFile, "fuzz", noFolder, setAssignments(input));
        if (scene.name.empty()) return {true, "an accepted preset with no name"};
        return {true, std::nullopt};
    } catch (const InputError& e) {
        return {false, messageViolation(e.what())};
    } catch (const std::exception& e) {
        return {false, std::string("an exception that is not InputError: ") + e.what()};
    } catch (...) {
        return {false, "an exception that is not a std::exception"};
    }
}

}  // namespace windfx::fuzz
