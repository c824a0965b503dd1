#include "fields/time_window.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/errors.h"
#include "core/preset_table.h"

namespace windfx {
namespace {

TEST(TimeWindow, WeightRisesOverTheFadeAndFallsBeforeTheEnd)
{
    const TimeWindow w{1.0, 5.0, 1.0};
    EXPECT_EQ(w.weight(0.5), 0.0);
    EXPECT_EQ(w.weight(1.0), 0.0);
    EXPECT_NEAR(w.weight(1.5), 0.5, 1e-12);
    EXPECT_EQ(w.weight(3.0), 1.0);
    EXPECT_NEAR(w.weight(4.5), 0.5, 1e-12);
    EXPECT_EQ(w.weight(5.5), 0.0);
    // C¹: the one-sided slopes at the ends of the fade vanish.
    EXPECT_NEAR((w.weight(1.0 + 1e-4) - w.weight(1.0)) / 1e-4, 0.0, 1e-5);
    EXPECT_NEAR((w.weight(2.0) - w.weight(2.0 - 1e-4)) / 1e-4, 0.0, 1e-5);
    EXPECT_EQ(TimeWindow{}.weight(-1e9), 1.0);
    EXPECT_TRUE(TimeWindow{}.isAlways());
}

TEST(TimeWindow, ParsesAndRejectsAnEndBeforeTheStart)
{
    PresetDocument good("start = 2\nend = 4\nfade = 0.5\n", "t.toml");
    const TimeWindow w = parseTimeWindow(good.root());
    EXPECT_EQ(w.start, 2.0);
    EXPECT_EQ(w.end, 4.0);
    EXPECT_EQ(w.fade, 0.5);
    PresetDocument bad("start = 4\nend = 2\n", "t.toml");
    EXPECT_THROW(parseTimeWindow(bad.root()), InputError);
}

}  // namespace
}  // namespace windfx
