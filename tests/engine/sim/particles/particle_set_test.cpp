#include "engine/sim/particles/particle_set.h"

#include <gtest/gtest.h>

namespace windfx {
namespace {

TEST(ParticleSet, RemoveIfFillsHolesWithTheLastSurvivorsInEveryColumn)
{
    ParticleSet set;
    set.resize(6);
    for (std::size_t i = 0; i < 6; ++i) {
        set.px[i] = float(i), set.vz[i] = float(10 * i), set.id[i] = particleId(std::uint32_t(i), 100 + i);
        set.life[i] = float(i);
    }
    const std::vector<std::uint8_t> dead = {1, 0, 0, 1, 0, 1};
    EXPECT_EQ(set.removeIf(dead), 3u);
    ASSERT_EQ(set.size(), 3u);
    const std::uint32_t kept[] = {4, 1, 2};  // the front hole takes the last survivor
    for (std::size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(set.id[i], particleId(kept[i], 100 + kept[i]));
        EXPECT_EQ(set.px[i], float(kept[i]));
        EXPECT_EQ(set.vz[i], float(10 * kept[i]));
        EXPECT_EQ(set.emitterAt(i), kept[i]);
        EXPECT_EQ(set.pz.size(), 3u);
    }
}

// The hit columns are columns like the others: newborns have no hit, removal, gather and scatter
// carry each particle's own, and a set that stops keeping them frees them.
TEST(ParticleSet, HitColumnsFollowTheirParticlesAndStartWithNoHit)
{
    ParticleSet set(false, false, /*tracksHits=*/true);
    set.resize(4);
    for (std::size_t i = 0; i < 4; ++i) {
        EXPECT_EQ(set.hittime[i], ParticleSet::kNoHit);
        EXPECT_EQ(set.hitpx[i], 0.0f);
        set.id[i] = std::int64_t(i), set.hittime[i] = float(i), set.hitnz[i] = float(10 * i);
    }
    set.resize(5);
    EXPECT_EQ(set.hittime[4], ParticleSet::kNoHit) << "a newborn";
    EXPECT_EQ(set.hittime[3], 3.0f);
    set.id[4] = 4;
    EXPECT_EQ(set.removeIf({1, 0, 0, 0, 0}), 1u);
    ASSERT_EQ(set.hittime.size(), 4u);
    EXPECT_EQ(set.id[0], 4);
    EXPECT_EQ(set.hittime[0], ParticleSet::kNoHit);
    EXPECT_EQ(set.hitnz[1], 10.0f);

    ParticleSet other(false, false, true);
    other.resize(1);
    other.id[0] = 9, other.hittime[0] = 0.5f, other.hitvx[0] = 2.0f;
    ParticleSet all = ParticleSet::gather({&set, &other});
    ASSERT_TRUE(all.tracksHits());
    ASSERT_EQ(all.hittime.size(), 5u);
    EXPECT_EQ(all.hittime[4], 0.5f);
    EXPECT_EQ(all.hitvx[4], 2.0f);
    all.scatter({&set, &other}, {4, 1});
    EXPECT_EQ(other.hitvx.at(0), 2.0f);
    EXPECT_EQ(set.hitnz.at(2), 20.0f);

    set.clearHits();
    for (std::size_t i = 0; i < set.size(); ++i) {
        EXPECT_EQ(set.hittime[i], ParticleSet::kNoHit);
        EXPECT_EQ(set.hitnz[i], 0.0f);
    }
    set.setTracksHits(false);
    EXPECT_TRUE(set.hittime.empty() && set.hitpx.empty());
    std::size_t columns = 0;
    set.forEachColumn([&](const auto&) { ++columns; });
    EXPECT_EQ(columns, 13u);
    set.setTracksHits(true);
    ASSERT_EQ(set.hittime.size(), set.size());
    EXPECT_EQ(set.hittime[0], ParticleSet::kNoHit);
    columns = 0;
    set.forEachColumn([&](const auto&) { ++columns; });
    EXPECT_EQ(columns, 23u);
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
