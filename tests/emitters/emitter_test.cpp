#include "emitters/emitter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>

#include "core/errors.h"
#include "core/preset_table.h"

namespace windfx {
namespace {

EmitterDef testDef()
{
    EmitterDef def;
    def.shape = SphereShape{{1.0, -2.0, 3.0}, 0.5, false};
    def.rate = 1234.5;
    def.lifetime = 2.0;
    def.lifetimeSpread = 0.25;
    def.pscale = 0.1;
    def.pscaleSpread = 0.5;
    return def;
}

TEST(Emitter, EmitsRateTimesTimeWithinOneParticleWhateverTheSteps)
{
    // Uneven steps: the fractional remainder must carry from one step to the next.
    for (const double dt : {1.0 / 24, 1.0 / 96, 0.0137, 0.5}) {
        Emitter emitter(testDef(), 0, 1);
        Births births;
        double t = 0;
        while (t < 3.0 - 1e-12) {
            const double next = std::min(3.0, t + dt);
            emitter.emit(t, next, births);
            t = next;
        }
        const double expected = 1234.5 * 3.0;
        EXPECT_LE(std::abs(static_cast<double>(births.size()) - expected), 1.0) << "dt=" << dt;
        EXPECT_EQ(emitter.state().born, births.size());
    }
}

TEST(Emitter, BirthsAreIdenticalUnderAnyStepSchedule)
{
    Emitter coarse(testDef(), 2, 99), fine(testDef(), 2, 99);
    Births a, b;
    coarse.emit(0.0, 1.0, a);
    for (int i = 0; i < 10; ++i) fine.emit(i * 0.1, (i + 1) * 0.1, b);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        ASSERT_EQ(a.px[i], b.px[i]);
        ASSERT_EQ(a.life[i], b.life[i]);
        ASSERT_NEAR(a.birthTime[i], b.birthTime[i], 1e-12) << "particle " << i;
    }
}

TEST(Emitter, BirthsLieInTheBallWithinTheirSpreads)
{
    const EmitterDef def = testDef();
    const SphereShape ball = std::get<SphereShape>(def.shape);
    Emitter emitter(def, 5, 3);
    Births births;
    emitter.emit(0.0, 4.0, births);
    ASSERT_GT(births.size(), 4000u);
    std::size_t inner = 0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d p{births.px[i] - ball.center.x, births.py[i] - ball.center.y, births.pz[i] - ball.center.z};
        const double r = length(p);
        ASSERT_LE(r, ball.radius * (1 + 1e-6)) << "particle " << i;
        inner += r < 0.5 * ball.radius;
        ASSERT_GE(births.life[i], def.lifetime * 0.75 * (1 - 1e-6));
        ASSERT_LE(births.life[i], def.lifetime * 1.25 * (1 + 1e-6));
        ASSERT_GE(births.pscale[i], def.pscale * 0.5 * (1 - 1e-6));
        ASSERT_LE(births.pscale[i], def.pscale * 1.5 * (1 + 1e-6));
        ASSERT_EQ(births.id[i], particleId(5, i));
        ASSERT_EQ(births.emitter[i], 5);
    }
    // Uniform in volume: the inner half-radius ball holds 1/8 of the births.
    const double fraction = static_cast<double>(inner) / births.size();
    EXPECT_NEAR(fraction, 0.125, 0.02);
}

TEST(Emitter, BirthTimesAreSpreadThroughTheStepAtTheRate)
{
    EmitterDef def = testDef();
    def.rate = 100.0;
    Emitter emitter(def, 0, 1);
    Births births;
    emitter.emit(0.0, 0.5, births);
    ASSERT_EQ(births.size(), 50u);
    for (std::size_t k = 0; k < births.size(); ++k) {
        EXPECT_NEAR(births.birthTime[k], (k + 1) / 100.0, 1e-12) << k;
    }
}

// Every birth of `def` (emitter `index`) over 2 s in steps of 1/24 s, made by one shard; `born`
// gets the emitter's count of birth indices passed.
Births shardBirths(const EmitterDef& def, std::uint32_t index, Shard shard, std::uint64_t* born = nullptr)
{
    Emitter emitter(def, index, 7, shard);
    Births births;
    for (int step = 0; step < 48; ++step) emitter.emit(step / 24.0, (step + 1) / 24.0, births);
    if (born) *born = emitter.state().born;
    return births;
}

TEST(Emitter, ShardsTogetherMakeEveryBirthOfTheWholeRunBitForBit)
{
    EmitterDef def = testDef();
    def.speed = 2.0, def.speedSpread = 0.5, def.coneAngle = 30.0, def.colorSpread = 0.2;
    def.bursts = {{0.5, 101}};
    std::uint64_t wholeBorn = 0;
    const Births whole = shardBirths(def, 3, {}, &wholeBorn);
    EXPECT_EQ(wholeBorn, whole.size());
    std::map<std::int64_t, std::size_t> wholeAt;
    for (std::size_t i = 0; i < whole.size(); ++i) wholeAt[whole.id[i]] = i;
    ASSERT_GT(whole.size(), 2000u);
    for (const std::uint32_t count : {2u, 3u, 7u}) {
        std::map<std::int64_t, std::uint32_t> owner;
        for (std::uint32_t rank = 0; rank < count; ++rank) {
            std::uint64_t born = 0;
            const Births part = shardBirths(def, 3, {rank, count}, &born);
            EXPECT_EQ(born, wholeBorn) << "a shard's state counts every birth index, so a resume means the same";
            for (std::size_t i = 0; i < part.size(); ++i) {
                ASSERT_TRUE(owner.emplace(part.id[i], rank).second) << "id " << part.id[i] << " in two shards";
                const std::size_t w = wholeAt.at(part.id[i]);
                EXPECT_TRUE(part.px[i] == whole.px[w] && part.py[i] == whole.py[w] && part.pz[i] == whole.pz[w] &&
                            part.vx[i] == whole.vx[w] && part.vy[i] == whole.vy[w] && part.vz[i] == whole.vz[w] &&
                            part.birthTime[i] == whole.birthTime[w] && part.life[i] == whole.life[w] &&
                            part.pscale[i] == whole.pscale[w] && part.cr[i] == whole.cr[w] &&
                            part.cg[i] == whole.cg[w] && part.cb[i] == whole.cb[w] &&
                            part.emitter[i] == whole.emitter[w])
                    << "id " << part.id[i] << " differs in shard " << rank << " of " << count;
            }
        }
        EXPECT_EQ(owner.size(), whole.size()) << count << " shards";
    }
}

TEST(Emitter, ShardsAreBalancedAndKeepPartnersTogether)
{
    const EmitterDef def = testDef();
    const std::uint64_t mask = (std::uint64_t(1) << 40) - 1;
    for (const std::uint32_t emitter : {0u, 5u}) {
        const std::size_t whole = shardBirths(def, emitter, {}).size();
        for (const std::uint32_t count : {2u, 3u, 7u}) {
            for (std::uint32_t rank = 0; rank < count; ++rank) {
                const Births part = shardBirths(def, emitter, {rank, count});
                // Within one pair of an equal share.
                EXPECT_LE(std::abs(static_cast<double>(part.size()) - static_cast<double>(whole) / count), 2.0)
                    << "shard " << rank << " of " << count;
                // ownedBirths counts them without emitting, for every number of births so far.
                EXPECT_EQ(ownedBirths({rank, count}, emitter, whole), part.size());
                std::size_t owned = 0;
                for (std::uint64_t born = 0; born <= whole; ++born) {
                    ASSERT_EQ(ownedBirths({rank, count}, emitter, born), owned) << born << " births";
                    std::uint64_t next = born;
                    while (!ownsBirth({rank, count}, emitter, next)) ++next;
                    ASSERT_EQ(nextOwnedBirth({rank, count}, emitter, born), next) << "after " << born;
                    owned += born < whole && ownsBirth({rank, count}, emitter, born);
                }
                std::set<std::uint64_t> indices;
                for (const std::int64_t id : part.id) indices.insert(static_cast<std::uint64_t>(id) & mask);
                for (const std::uint64_t k : indices) {
                    const std::uint64_t partner = k ^ 1;  // births 2j and 2j + 1
                    if (partner < whole) {
                        EXPECT_TRUE(indices.count(partner)) << "birth " << k << " without its partner";
                    }
                }
            }
        }
    }
}

TEST(Emitter, ZeroRateEmitsNothing)
{
    EmitterDef def = testDef();
    def.rate = 0.0;
    Emitter emitter(def, 0, 1);
    Births births;
    emitter.emit(0.0, 10.0, births);
    EXPECT_EQ(births.size(), 0u);
}

TEST(Emitter, PresetRejectsANegativeRate)
{
    PresetDocument doc("radius = 1\nrate = -3\n", "e.toml");
    try {
        parseEmitterDef(doc.root());
        FAIL() << "expected an error";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()), "e.toml:2:8: rate: expected a number in [0, 1e+08], got -3");
    }
}

// A keyframed rate, a start and stop time and two bursts, read from a preset.
EmitterDef scheduledDef()
{
    PresetDocument doc(
        "radius = 0.2\nrate_keys = [[0.0, 0.0], [1.0, 600.0], [2.0, 100]]\nstart = 0.25\nstop = 2.5\n"
        "bursts = [[1.5, 250], [0.1, 40]]\nlifetime = 1.0\n",
        "s.toml");
    return parseEmitterDef(doc.root());
}

TEST(Emitter, KeyframedRateStartStopAndBurstsGiveTheScheduledCount)
{
    const EmitterDef def = scheduledDef();
    ASSERT_EQ(def.rateKeys.size(), 3u);
    ASSERT_EQ(def.bursts.size(), 2u);
    EXPECT_EQ(def.bursts[0].time, 0.1);  // sorted by time
    Emitter emitter(def, 0, 5);
    Births births;
    for (int i = 0; i < 72; ++i) emitter.emit(i / 24.0, (i + 1) / 24.0, births);
    // ∫ from 0.25 to 2.5 of the keyed rate, plus the bursts: 0.25..1 ramps 150..600 (281.25),
    // 1..2 falls 600..100 (350), 2..2.5 holds 100 (50), and 40 + 250.
    const double expected = 281.25 + 350.0 + 50.0 + 290.0;
    EXPECT_LE(std::abs(static_cast<double>(births.size()) - expected), 1.0) << births.size();
    std::size_t atBurst = 0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        EXPECT_GE(births.birthTime[i], 0.1);
        EXPECT_LE(births.birthTime[i], 2.5);
        if (births.birthTime[i] == 1.5) ++atBurst;
        if (i > 0) {
            EXPECT_GE(births.birthTime[i], births.birthTime[i - 1]);
        }
    }
    EXPECT_EQ(atBurst, 250u);
}

TEST(Emitter, ScheduledBirthsAreIdenticalUnderAnyStepSchedule)
{
    Emitter even(scheduledDef(), 3, 11), uneven(scheduledDef(), 3, 11);
    Births a, b;
    for (int i = 0; i < 30; ++i) even.emit(i * 0.1, (i + 1) * 0.1, a);
    double t = 0.0;
    for (int i = 0; t < 3.0; ++i) {
        const double next = std::min(3.0, t + 0.003 + 0.05 * std::abs(std::sin(1.7 * i)));
        uneven.emit(t, next, b);
        t = next;
    }
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_EQ(a.id[i], b.id[i]);
        ASSERT_EQ(a.px[i], b.px[i]);
        ASSERT_EQ(a.birthTime[i], b.birthTime[i]) << "particle " << i;
    }
}

TEST(Emitter, InitialVelocityHasItsSpeedSpreadAndCone)
{
    PresetDocument doc(
        "shape = \"disc\"\nradius = 0.3\nrate = 5000\ndirection = [1, 0, 1]\nspeed = 4\nspeed_spread = 0.25\n"
        "cone_angle = 20\n",
        "v.toml");
    const EmitterDef def = parseEmitterDef(doc.root());
    Emitter emitter(def, 0, 9);
    Births births;
    emitter.emit(0.0, 1.0, births);
    ASSERT_EQ(births.size(), 5000u);
    const Vec3d axis{std::sqrt(0.5), 0.0, std::sqrt(0.5)};
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d v{births.vx[i], births.vy[i], births.vz[i]};
        const double speed = length(v);
        ASSERT_GE(speed, 3.0 * (1 - 1e-6));
        ASSERT_LE(speed, 5.0 * (1 + 1e-6));
        ASSERT_GE(dot(v, axis) / speed, std::cos(20.0 * std::numbers::pi / 180.0) - 1e-6);
    }
    // No speed: born at rest.
    Emitter still(testDef(), 0, 9);
    Births b;
    still.emit(0.0, 0.1, b);
    for (std::size_t i = 0; i < b.size(); ++i)
        ASSERT_EQ(b.vx[i] * b.vx[i] + b.vy[i] * b.vy[i] + b.vz[i] * b.vz[i], 0.0f);
}

TEST(Emitter, ColourHasItsBrightnessSpreadAndKeepsItsHue)
{
    PresetDocument doc("rate = 2000\ncolor = [0.8, 0.4, 0.2]\ncolor_spread = 0.5\n", "c.toml");
    Emitter emitter(parseEmitterDef(doc.root()), 0, 4);
    Births births;
    emitter.emit(0.0, 1.0, births);
    float lowest = 10, highest = 0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        ASSERT_NEAR(births.cg[i], 0.5f * births.cr[i], 1e-6f);
        ASSERT_NEAR(births.cb[i], 0.25f * births.cr[i], 1e-6f);
        lowest = std::min(lowest, births.cr[i]), highest = std::max(highest, births.cr[i]);
    }
    EXPECT_GE(lowest, 0.4f - 1e-6f);
    EXPECT_LE(highest, 1.2f + 1e-6f);
    EXPECT_LT(lowest, 0.45f);  // the spread is used, not a constant
    EXPECT_GT(highest, 1.15f);
}

TEST(Emitter, ScheduleErrorsNameTheKey)
{
    auto errorOf = [](const std::string& text) {
        try {
            PresetDocument doc(text, "e.toml");
            parseEmitterDef(doc.root());
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("(no error)");
    };
    EXPECT_EQ(errorOf("rate_keys = [[1.0, 5.0], [0.5, 1.0]]\n"),
              "e.toml:1:13: rate_keys: key times must increase, got 0.500000 after 1.000000");
    EXPECT_EQ(errorOf("rate = 5\nrate_keys = [[0.0, 5.0]]\n"),
              "e.toml:2:13: rate_keys: give either rate or rate_keys, not both");
    EXPECT_EQ(errorOf("start = 2\nstop = 1\n"), "e.toml:2:8: stop: expected a number > 2, got 1");
    EXPECT_EQ(errorOf("bursts = [[1.0, 2.5]]\n"),
              "e.toml:1:10: bursts: a burst's count must be a whole number, got 2.500000");
    EXPECT_EQ(errorOf("bursts = [1.0, 2.5]\n"),
              "e.toml:1:10: bursts: expected an array of [number, number] pairs, element 0 is the number 1");
}

TEST(Emitter, DirectionNormalIsRadialOnASphereAndTheAxisOfADisc)
{
    PresetDocument sphere("shape = \"sphere\"\ncenter = [1, 2, 3]\nradius = 0.5\ndirection = \"normal\"\nspeed = 1\n",
                          "s.toml");
    Emitter ball(parseEmitterDef(sphere.root()), 0, 1);
    PresetDocument disc("shape = \"disc\"\nnormal = [0, 1, 0]\ndirection = \"normal\"\nspeed = 1\n", "d.toml");
    Emitter flat(parseEmitterDef(disc.root()), 1, 1);
    Births a, b;
    ball.emit(0.0, 1.0, a);
    flat.emit(0.0, 1.0, b);
    ASSERT_EQ(a.size(), 1000u);
    for (std::size_t i = 0; i < a.size(); ++i) {
        const Vec3d radial{a.px[i] - 1.0, a.py[i] - 2.0, a.pz[i] - 3.0}, v{a.vx[i], a.vy[i], a.vz[i]};
        ASSERT_NEAR(dot(v, radial) / length(radial), 1.0, 1e-5) << i;
        ASSERT_NEAR(b.vy[i], 1.0f, 1e-6f) << i;
    }
}

}  // namespace
}  // namespace windfx
