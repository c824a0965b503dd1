#include "engine/sim/particles/particle_set.h"

#include <gtest/gtest.h>

namespace windfx {
namespace {

TEST(ParticleSet, RemoveIfFillsHolesWithTheLastSurvivorsInEveryColumn)
{
    ParticleSet set;
    set.resize(6);
    for (std::size_t i = 0; i < 6; ++i) {
        set.px[i] = float(i), set.vz[i] = float(10 * i), set.id[i] = std::int64_t(100 + i), set.life[i] = float(i);
        set.emitter[i] = std::uint16_t(i);
    }
    const std::vector<std::uint8_t> dead = {1, 0, 0, 1, 0, 1};
    EXPECT_EQ(set.removeIf(dead), 3u);
    ASSERT_EQ(set.size(), 3u);
    const std::int64_t ids[] = {104, 101, 102};  // the front hole takes the last survivor
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(set.id[i], ids[i]);
        EXPECT_EQ(set.px[i], float(ids[i] - 100));
        EXPECT_EQ(set.vz[i], float(10 * (ids[i] - 100)));
        EXPECT_EQ(set.emitter[i], std::uint16_t(ids[i] - 100));
        EXPECT_EQ(set.pz.size(), 3u);
    }
}

TEST(ParticleSet, DescribesItself)
{
    ParticleSet set;
    set.resize(1);
    set.id[0] = 7;
    EXPECT_NE(set.describe().find("id=7"), std::string::npos);
}

}  // namespace
}  // namespace windfx
