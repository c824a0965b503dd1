#include "emitters/emitter.h"

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <numbers>
#include <set>
#include <string>
#include <vector>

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
        ASSERT_EQ(emitterOfId(births.id[i]), 5u);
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
                            part.cg[i] == whole.cg[w] && part.cb[i] == whole.cb[w])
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

// Moving emitters (emitter.h): births where the emitter was at their birth times.

std::string emitterError(const std::string& text)
{
    try {
        PresetDocument doc(text, "e.toml");
        parseEmitterDef(doc.root());
    } catch (const InputError& e) {
        return std::string(e.what());
    }
    return std::string("(no error)");
}

// Every birth of `def` from 0 to `end` in steps of `dt`.
Births birthsInSteps(const EmitterDef& def, double end, double dt)
{
    Emitter emitter(def, 0, 17);
    Births births;
    for (int step = 0; step * dt < end - 1e-12; ++step) emitter.emit(step * dt, std::min(end, (step + 1) * dt), births);
    return births;
}

// A point moving along x at V = 3 m/s between its inner keys: Catmull–Rom tangents through evenly
// spaced keys on a line are V, so the path is exactly x = 3t on [1, 2] (the ends ease in and out).
constexpr const char* kMovingPoint =
    "shape = \"point\"\ncenter = [0, 0, 1]\nrate = 24000\n"
    "center_keys = [[0, [0, 0, 1]], [1, [3, 0, 1]], [2, [6, 0, 1]], [3, [9, 0, 1]]]\n";

TEST(MovingEmitter, BirthsLieOnThePathAtTheirBirthTimes)
{
    PresetDocument doc(kMovingPoint, "m.toml");
    const EmitterDef def = parseEmitterDef(doc.root());
    ASSERT_TRUE(def.motion.moves());
    const Births coarse = birthsInSteps(def, 3.0, 1.0 / 24), fine = birthsInSteps(def, 3.0, 1.0 / 240);
    ASSERT_EQ(coarse.size(), 72000u);
    ASSERT_EQ(fine.size(), coarse.size());
    double offPath = 0.0, offFine = 0.0;  // m, the worst of each
    for (std::size_t i = 0; i < coarse.size(); ++i) {
        const Vec3d c = def.motion.at(coarse.birthTime[i]).centre;
        offPath = std::max(offPath, length(Vec3d{coarse.px[i], coarse.py[i], coarse.pz[i]} - c));
        // The step schedule does not show: the same births from steps ten times finer.
        offFine = std::max(offFine, double(std::abs(coarse.px[i] - fine.px[i])));
    }
    EXPECT_LT(offPath, 1e-5) << "births away from the path at their birth times";
    EXPECT_LT(offFine, 1e-5) << "births that depend on the steps";
    // No step pattern along the path: births at steps of 1/24 s, counted in bins of 1/96 s of
    // path (four per step) over the part where the emitter moves at constant speed. The births
    // come at even times (every 1/24000 s), so each bin holds its share to within a birth or two;
    // births bunched at any one time of the step would fill one bin of four and empty the rest.
    constexpr int kBins = 96;
    std::vector<int> count(kBins, 0);
    for (std::size_t i = 0; i < coarse.size(); ++i) {
        const double along = (coarse.px[i] - 3.0) / 3.0;  // 0 to 1 over the constant-speed part
        if (along >= 0.0 && along < 1.0) ++count[static_cast<int>(along * kBins)];
    }
    const double share = 24000.0 / kBins;
    double worstBin = 0.0;
    for (int b = 0; b < kBins; ++b) worstBin = std::max(worstBin, std::abs(count[b] - share));
    EXPECT_LE(worstBin, 2.0) << "a bin of " << share << " births holds " << worstBin << " more or fewer";
}

TEST(MovingEmitter, RotationKeysTurnTheShapeAndItsDirections)
{
    // A disc facing +z turned to 90° about +x by t = 1 (held after): it faces −y, and so do its
    // "normal" births; before then each birth goes along the normal turned by R(birth time).
    PresetDocument doc(
        "shape = \"disc\"\ncenter = [1, 2, 3]\nradius = 0.5\nrate = 4000\ndirection = \"normal\"\nspeed = 2\n"
        "rotation_keys = [[0, [1, 0, 0], 0], [1, [1, 0, 0], 90]]\n",
        "r.toml");
    const EmitterDef def = parseEmitterDef(doc.root());
    const Births births = birthsInSteps(def, 2.0, 1.0 / 24);
    ASSERT_EQ(births.size(), 8000u);
    std::size_t turned = 0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d p{births.px[i], births.py[i], births.pz[i]}, v{births.vx[i], births.vy[i], births.vz[i]};
        const RigidState s = def.motion.at(births.birthTime[i]);
        const Vec3d normal = s.turn({0.0, 0.0, 1.0});
        ASSERT_LT(length(v - 2.0 * normal), 1e-5) << "birth " << i;
        ASSERT_NEAR(dot(p - Vec3d{1.0, 2.0, 3.0}, normal), 0.0, 1e-5) << "in the turned disc's plane";
        ASSERT_LE(length(p - Vec3d{1.0, 2.0, 3.0}), 0.5 + 1e-5);
        if (births.birthTime[i] > 1.0) {
            ++turned;
            ASSERT_NEAR(births.vy[i], -2.0f, 1e-5f) << "birth " << i;
            ASSERT_NEAR(births.py[i], 2.0f, 1e-5f) << "the disc stands in the plane y = 2";
        }
    }
    EXPECT_EQ(turned, 4000u);

    // A fixed direction and its cone turn too: the cone about +x, turned 90° about +z, is about +y.
    PresetDocument cone(
        "shape = \"point\"\nrate = 2000\ndirection = [1, 0, 0]\ncone_angle = 15\nspeed = 1\n"
        "rotation_keys = [[0, [0, 0, 1], 90]]\n",
        "c.toml");
    const Births b = birthsInSteps(parseEmitterDef(cone.root()), 1.0, 1.0 / 24);
    ASSERT_EQ(b.size(), 2000u);
    for (std::size_t i = 0; i < b.size(); ++i)
        ASSERT_GE(b.vy[i], std::cos(15.0 * std::numbers::pi / 180.0) - 1e-5) << "birth " << i;
}

TEST(MovingEmitter, InheritVelocityAddsThatFractionOfTheEmittersVelocity)
{
    // Born at 1 m/s up from a point moving at V = (3, 0, 0) (on [1, 2], where the path has
    // constant speed): with inherit_velocity = 0.4 each is born at (1.2, 0, 1).
    PresetDocument doc(std::string(kMovingPoint) + "direction = [0, 0, 1]\nspeed = 1\ninherit_velocity = 0.4\n",
                       "v.toml");
    const EmitterDef def = parseEmitterDef(doc.root());
    EXPECT_EQ(def.inheritVelocity, 0.4);
    const Births births = birthsInSteps(def, 3.0, 1.0 / 24);
    std::size_t checked = 0;
    for (std::size_t i = 0; i < births.size(); ++i) {
        const Vec3d v{births.vx[i], births.vy[i], births.vz[i]};
        const double t = births.birthTime[i];
        if (t > 1.0 && t < 2.0) {
            ++checked;
            ASSERT_LT(length(v - Vec3d{1.2, 0.0, 1.0}), 1e-5) << "birth " << i << " at t = " << t;
        }
        // Everywhere: the speed along the axis plus the fraction of the path's velocity.
        ASSERT_LT(length(v - Vec3d{0.0, 0.0, 1.0} - 0.4 * def.motion.at(t).velocity), 1e-5) << "birth " << i;
    }
    EXPECT_GT(checked, 23000u);

    // A spinning ball: each birth inherits the body velocity where it is born, ω × (x − c) about
    // the centre (the ball turns a quarter turn a second about +z mid-track).
    PresetDocument spin(
        "shape = \"sphere\"\ncenter = [0, 0, 1]\nradius = 1\nsurface = true\nrate = 1000\ninherit_velocity = 1\n"
        "rotation_keys = [[0, [0, 0, 1], 0], [1, [0, 0, 1], 90], [2, [0, 0, 1], 180], [3, [0, 0, 1], 270]]\n",
        "s.toml");
    const EmitterDef ball = parseEmitterDef(spin.root());
    const Births b = birthsInSteps(ball, 3.0, 1.0 / 24);
    const double h = 1e-5;
    for (std::size_t i = 0; i < b.size(); ++i) {
        const double t = b.birthTime[i];
        if (!(t > 1.25 && t < 1.75)) continue;
        // The rest point this birth came from, moved a little either side of its birth time.
        const Vec3d p{b.px[i], b.py[i], b.pz[i]};
        const Vec3d rest = ball.motion.at(t).toRest(p, ball.motion.restCentre());
        const Vec3d moved = (1.0 / (2 * h)) * (ball.motion.at(t + h).place(rest, ball.motion.restCentre()) -
                                               ball.motion.at(t - h).place(rest, ball.motion.restCentre()));
        ASSERT_LT(length(Vec3d{b.vx[i], b.vy[i], b.vz[i]} - moved), 1e-4) << "birth " << i;
        ASSERT_GE(length(moved), 0.5 * std::hypot(p.x, p.y)) << "spinning at about π/2 rad/s";
    }
}

TEST(MovingEmitter, TheRestCentreIsTheShapesCentreOrTheLinesMidpoint)
{
    // Keys move the rest centre: a line from (0, 0, 0) to (2, 0, 0) keyed to (10, 5, 0) runs
    // from (9, 5, 0) to (11, 5, 0).
    PresetDocument doc("shape = \"line\"\nend = [2, 0, 0]\nrate = 1000\ncenter_keys = [[0, [10, 5, 0]]]\n", "l.toml");
    const EmitterDef def = parseEmitterDef(doc.root());
    EXPECT_EQ(shapeRestCentre(def.shape), (Vec3d{1.0, 0.0, 0.0}));
    const Births births = birthsInSteps(def, 1.0, 0.1);
    for (std::size_t i = 0; i < births.size(); ++i) {
        ASSERT_GE(births.px[i], 9.0f - 1e-5f);
        ASSERT_LE(births.px[i], 11.0f + 1e-5f);
        ASSERT_NEAR(births.py[i], 5.0f, 1e-6f);
    }
    EXPECT_EQ(shapeRestCentre(BoxShape{{1.0, 2.0, 3.0}, {1.0, 1.0, 1.0}}), (Vec3d{1.0, 2.0, 3.0}));
}

TEST(MovingEmitter, AStillEmitterIsUntouchedByTheMotionKeys)
{
    // No keys: the track is still and never consulted; the births are the shape's own samples.
    const EmitterDef def = testDef();
    EXPECT_FALSE(def.motion.moves());
    EmitterDef withFraction = def;
    withFraction.inheritVelocity = 1.0;  // nothing to inherit
    const Births a = birthsInSteps(def, 1.0, 1.0 / 24), b = birthsInSteps(withFraction, 1.0, 1.0 / 24);
    ASSERT_EQ(a.size(), b.size());
    for (std::size_t i = 0; i < a.size(); ++i) {
        ASSERT_TRUE(a.px[i] == b.px[i] && a.py[i] == b.py[i] && a.pz[i] == b.pz[i] && a.vx[i] == b.vx[i]) << i;
    }
}

TEST(MovingEmitter, BadKeysNameTheFileLineAndKey)
{
    EXPECT_EQ(emitterError("rate = 10\ncenter_keys = [[1, [0, 0, 0]], [0.5, [1, 0, 0]]]\n"),
              "e.toml:2:15: center_keys: element 1: time 0.5 is not after element 0's time 1 (keys must be in time "
              "order)");
    EXPECT_NE(emitterError("center_keys = [[0, [0, nan, 0]]]\n").find("e.toml:1:15: center_keys: element 0:"),
              std::string::npos);
    EXPECT_NE(emitterError("shape = \"disc\"\nrotation_keys = [[0, [0, 0, 0], 90]]\n")
                  .find("e.toml:2:17: rotation_keys: element 0: the axis must not be the zero vector"),
              std::string::npos);
    EXPECT_EQ(emitterError("inherit_velocity = 1.5\n"),
              "e.toml:1:20: inherit_velocity: expected a number in [0, 1], got 1.5");
}

}  // namespace
}  // namespace windfx
