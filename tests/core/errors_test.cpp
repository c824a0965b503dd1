// The CLI's errors are one line, whatever a value brings into the message.
#include "core/errors.h"

#include <gtest/gtest.h>

namespace windfx {
namespace {

TEST(OneLine, ControlCharactersAreShownEscaped)
{
    EXPECT_EQ(oneLine("a\nb\rc\td"), "a\\nb\\rc\\td");
    EXPECT_EQ(oneLine("\x1b[2J\x7f\x01"), "\\x1b[2J\\x7f\\x01");
    EXPECT_EQ(oneLine(std::string("nul\0x", 5)), "nul\\x00x");
}

TEST(OneLine, PrintableTextAndUtf8AreKept)
{
    const std::string text = "fuzz.toml:3:7: scene.fps: expected a number in (0, 1000], got −3 (10⁶ m³)";
    EXPECT_EQ(oneLine(text), text);
}

TEST(OneLine, InputAndRuntimeErrorsAreOneLine)
{
    EXPECT_STREQ(InputError("p.toml:2:8: scene.name: got \"a\nb\"").what(), "p.toml:2:8: scene.name: got \"a\\nb\"");
    EXPECT_STREQ(RuntimeError("cache/\x1b]0;x.vdb: cannot write").what(), "cache/\\x1b]0;x.vdb: cannot write");
}

}  // namespace
}  // namespace windfx
