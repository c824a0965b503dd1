// A particle's pscale and colour found again from its id (ParticleAppearance) are the ones its
// emitter drew at birth, bit for bit, for every shape: a simulation keeps no columns of them.
#include "emitters/particle_appearance.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "emitters/appearance_kernels.h"
#include "emitters/counter_rng.h"
#include "emitters/emitter.h"

namespace windfx {
namespace {

std::vector<EmitterShape> everyAnalyticShape()
{
    return {PointShape{{0.1, 0.2, 0.3}},
            SphereShape{{1.0, -2.0, 3.0}, 0.5, false},
            SphereShape{{1.0, -2.0, 3.0}, 0.5, true},
            BoxShape{{0.0, 0.0, 1.0}, {0.5, 1.0, 2.0}},
            DiscShape{{0.0, 0.0, 0.0}, {0.0, 0.6, 0.8}, 0.7},
            LineShape{{0.0, 0.0, 0.0}, {2.0, 1.0, 0.0}}};
}

TEST(ParticleAppearance, EveryShapeDrawsTheNumbersItSays)
{
    for (const EmitterShape& shape : everyAnalyticShape()) {
        for (std::uint64_t k = 0; k < 50; ++k) {
            CounterRng rng(9, 2, k);
            sampleShapeWithNormal(shape, rng);
            ASSERT_EQ(rng.draws(), shapeDrawCount(shape)) << emitterShapeName(shape);
        }
    }
}

TEST(CounterRng, UniformAtIsTheSequencesDrawWhereverTheSequenceIs)
{
    CounterRng rng(5, 1, 77);
    const CounterRng fresh(5, 1, 77);
    for (std::uint64_t draw = 1; draw <= 20; ++draw) ASSERT_EQ(fresh.uniformAt(draw), rng.uniform()) << draw;
    EXPECT_EQ(rng.draws(), 20u);
    EXPECT_EQ(CounterRng(CounterRng::emitterKey(5, 1), 77).uniformAt(3), fresh.uniformAt(3));
}

// Every shape, each emitter a different index of one appearance, with spreads, a cone, a speed,
// moving or still: each birth's pscale and colour equal the appearance's of its id.
TEST(ParticleAppearance, FindsEveryBirthsPscaleAndColourFromItsId)
{
    const std::uint64_t seed = 31;
    std::vector<EmitterDef> defs;
    for (const EmitterShape& shape : everyAnalyticShape()) {
        EmitterDef def;
        def.shape = shape;
        def.rate = 3000.0 + 100.0 * double(defs.size());
        def.lifetime = 1.5, def.lifetimeSpread = 0.3;
        def.pscale = 0.02 * double(defs.size() + 1), def.pscaleSpread = 0.4;
        def.color = {0.9, 0.5, 0.25}, def.colorSpread = 0.3;
        def.speed = 1.0, def.speedSpread = 0.5, def.coneAngle = defs.size() % 2 ? 40.0 : 0.0;
        def.alongNormal = shapeHasNormal(shape) && defs.size() % 2 == 0;
        defs.push_back(def);
    }
    std::vector<const EmitterDef*> pointers;
    for (const EmitterDef& d : defs) pointers.push_back(&d);
    const ParticleAppearance appearance = particleAppearance(pointers, seed);
    ASSERT_EQ(appearance.emitterCount(), defs.size());
    for (std::uint32_t e = 0; e < defs.size(); ++e) {
        Emitter emitter(defs[e], e, seed);
        Births births;
        emitter.emit(0.0, 0.25, births);
        ASSERT_GT(births.size(), 500u);
        for (std::size_t i = 0; i < births.size(); ++i) {
            ASSERT_EQ(appearance.pscale(births.id[i]), births.pscale[i]) << emitterShapeName(defs[e].shape) << " " << i;
            const Vec3f c = appearance.colour(births.id[i]);
            ASSERT_TRUE(c.x == births.cr[i] && c.y == births.cg[i] && c.z == births.cb[i])
                << emitterShapeName(defs[e].shape) << " " << i;
        }
    }
}

// With no spread every particle of an emitter has its pscale and colour exactly.
TEST(ParticleAppearance, WithoutSpreadIsTheEmittersValues)
{
    EmitterDef def;
    def.pscale = 0.125, def.color = {0.5, 0.25, 1.0};
    const ParticleAppearance appearance = particleAppearance({&def}, 4);
    for (std::uint64_t k : {0ull, 1ull, 123456789ull}) {
        EXPECT_EQ(appearance.pscale(particleId(0, k)), 0.125f);
        const Vec3f c = appearance.colour(particleId(0, k));
        EXPECT_TRUE(c.x == 0.5f && c.y == 0.25f && c.z == 1.0f);
    }
}

// Every instruction set's hashes are counter_rng.h's, bit for bit.
TEST(AppearanceKernels, EveryLevelHashesAsCounterRngDraws)
{
    const AppearanceKernels* levels[3];
    const std::size_t count = availableAppearanceKernels(levels);
    ASSERT_GE(count, 1u);
    constexpr std::size_t n = 203;  // not a multiple of any vector width
    std::vector<std::uint64_t> keys(n), steps(n), bits(n);
    for (std::size_t t = 0; t < n; ++t) keys[t] = mix64(t) ^ (t << 40), steps[t] = 0x9e3779b97f4a7c15ULL * (t % 9);
    for (std::size_t l = 0; l < count; ++l) {
        levels[l]->drawBits(keys.data(), steps.data(), n, bits.data());
        for (std::size_t t = 0; t < n; ++t)
            ASSERT_EQ(bits[t], mix64(mix64(keys[t]) + steps[t]) >> 11) << levels[l]->name << " " << t;
    }
}

// A block of ids from several emitters, in any order: the same values as one id at a time.
TEST(ParticleAppearance, ABlockOfIdsGivesWhatEachIdGives)
{
    std::vector<ParticleAppearance::Look> looks(3);
    for (std::size_t e = 0; e < looks.size(); ++e) {
        looks[e].pscale = 0.01 * double(e + 1), looks[e].pscaleSpread = 0.1 * double(e);
        looks[e].color = {0.2, 0.5, 0.9}, looks[e].colorSpread = 0.3, looks[e].shapeDraws = e;
    }
    const ParticleAppearance appearance(looks, 12);
    std::vector<std::int64_t> ids;
    for (std::uint64_t k = 0; k < 300; ++k) ids.push_back(particleId(std::uint32_t(mix64(k) % 3), mix64(k + 7) >> 30));
    std::vector<float> pscales(ids.size());
    std::vector<Vec3f> colours(ids.size());
    appearance.pscales(ids.data(), ids.size(), pscales.data());
    appearance.colours(ids.data(), ids.size(), colours.data());
    for (std::size_t i = 0; i < ids.size(); ++i) {
        ASSERT_EQ(pscales[i], appearance.pscale(ids[i])) << i;
        const Vec3f c = appearance.colour(ids[i]);
        ASSERT_TRUE(c.x == colours[i].x && c.y == colours[i].y && c.z == colours[i].z) << i;
    }
}

}  // namespace
}  // namespace windfx
