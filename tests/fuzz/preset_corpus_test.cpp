// Replays the preset fuzzer's kept corpus (tests/fuzz/corpus/presets, grown by
// scripts/fuzz-presets.sh) under the ordinary build: every input must keep the contract of
// preset_input_check.h.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "tests/fuzz/preset_input_check.h"

namespace windfx::fuzz {
namespace {

std::string readFile(const std::filesystem::path& path)
{
    std::ifstream in(path, std::ios::binary);
    std::ostringstream text;
    text << in.rdbuf();
    return text.str();
}

TEST(PresetFuzzContract, AcceptsOneLocatedLine)
{
    EXPECT_EQ(messageViolation("fuzz.toml:3:7: scene.fps: expected a number in (0, 1000], got -3"), std::nullopt);
    EXPECT_EQ(messageViolation("--set scene.fps=-3: scene.fps: expected a number in (0, 1000], got -3"), std::nullopt);
}

TEST(PresetFuzzContract, RejectsEmptyMultiLineAndUnlocatedMessages)
{
    EXPECT_NE(messageViolation(""), std::nullopt);
    EXPECT_NE(messageViolation("fuzz.toml:1:1: scene.name: got \"a\nb\""), std::nullopt);
    EXPECT_NE(messageViolation("fuzz.toml:1:1: a\r"), std::nullopt);
    EXPECT_NE(messageViolation("expected a number"), std::nullopt);
}

TEST(PresetFuzzContract, SetLinesBecomeAssignments)
{
    const std::vector<std::string> expected{"scene.fps=30", "emitter[0].rate=5"};
    EXPECT_EQ(setAssignments("#set scene.fps=30\n[scene]\n# set no\n#set emitter[0].rate=5"), expected);
    EXPECT_TRUE(setAssignments("#setx=1\n #set y=2\n").empty());
}

TEST(PresetFuzzContract, AnAssignmentIsCheckedLikeTheFile)
{
    const PresetInputOutcome bad = checkPresetInput("#set scene.fps=-3\n[scene]\nfps = 30\n");
    EXPECT_FALSE(bad.accepted);
    EXPECT_EQ(bad.violation, std::nullopt);
    const PresetInputOutcome good = checkPresetInput("#set scene.fps=30\n[scene]\nfps = 24\n");
    EXPECT_TRUE(good.accepted);
    EXPECT_EQ(good.violation, std::nullopt);
}

// Every kept input keeps the contract; the corpus holds both accepted presets and rejected ones,
// so the replay reaches the validators and not only the TOML parser.
TEST(PresetFuzzCorpus, EveryKeptInputKeepsTheContract)
{
    std::size_t inputs = 0, accepted = 0;
    for (const auto& entry : std::filesystem::directory_iterator(WINDFX_PRESET_CORPUS_DIR)) {
        if (!entry.is_regular_file()) continue;
        const PresetInputOutcome outcome = checkPresetInput(readFile(entry.path()));
        EXPECT_EQ(outcome.violation, std::nullopt) << entry.path().filename();
        ++inputs;
        if (outcome.accepted) ++accepted;
    }
    EXPECT_GE(inputs, 100u);
    EXPECT_GE(accepted, 10u);
    EXPECT_GE(inputs - accepted, 50u);
}

}  // namespace
}  // namespace windfx::fuzz
