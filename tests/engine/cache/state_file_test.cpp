#include "engine/cache/state_file.h"

#include <gtest/gtest.h>

#include <unistd.h>
#include <bit>
#include <functional>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <type_traits>

#include "core/digest.h"
#include "core/errors.h"
#include "engine/scene/scene.h"

namespace windfx {
namespace {

namespace fs = std::filesystem;

// The storm preset has all three kinds: smoke (rk2), dust (staggered, Brownian) and leaves.
SceneDef smallStorm()
{
    SceneDef scene = loadScene("storm");
    scaleParticleCount(scene, 0.05);
    return scene;
}

template <class T>
bool sameBits(const T& a, const T& b)
{
    return a.size() == b.size() &&
           (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(typename T::value_type)) == 0);
}

// Each column's raw bytes, in forEachColumn order.
std::vector<std::string> columnBytes(const ParticleSet& p)
{
    std::vector<std::string> out;
    p.forEachColumn([&](const auto& column) {
        out.push_back(column.empty() ? std::string()
                                     : std::string(reinterpret_cast<const char*>(column.data()),
                                                   column.size() * sizeof(column[0])));
    });
    return out;
}

// Every column of every population, every counter: bit for bit.
void expectSameState(const SimulationState& a, const SimulationState& b)
{
    EXPECT_EQ(a.frame, b.frame);
    EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof a.time), 0);
    EXPECT_EQ(a.collisions, b.collisions);
    EXPECT_EQ(a.deaths.age, b.deaths.age);
    EXPECT_EQ(a.deaths.outside, b.deaths.outside);
    EXPECT_EQ(a.deaths.nonFinite, b.deaths.nonFinite);
    EXPECT_EQ(a.deaths.collision, b.deaths.collision);
    EXPECT_EQ(a.deaths.dropped, b.deaths.dropped);
    EXPECT_EQ(a.cohorts, b.cohorts);
    EXPECT_EQ(a.shard.rank, b.shard.rank);
    EXPECT_EQ(a.shard.count, b.shard.count);
    ASSERT_EQ(a.populations.size(), b.populations.size());
    for (std::size_t i = 0; i < a.populations.size(); ++i) {
        const PopulationState &p = a.populations[i], &q = b.populations[i];
        EXPECT_EQ(p.kind, q.kind);
        ASSERT_EQ(p.cohorts.size(), q.cohorts.size());
        for (std::size_t c = 0; c < p.cohorts.size(); ++c) {
            EXPECT_EQ(p.cohorts[c].cohort, q.cohorts[c].cohort);
            EXPECT_EQ(p.cohorts[c].count, q.cohorts[c].count);
            EXPECT_EQ(p.cohorts[c].born, q.cohorts[c].born);
            EXPECT_EQ(std::memcmp(&p.cohorts[c].previousStep, &q.cohorts[c].previousStep, sizeof(double)), 0);
            EXPECT_EQ(p.cohorts[c].integrator, q.cohorts[c].integrator);
        }
        ASSERT_EQ(p.particles.size(), q.particles.size()) << "population " << i;
        EXPECT_EQ(p.particles.tracksDrift(), q.particles.tracksDrift());
        EXPECT_EQ(p.particles.tracksRotation(), q.particles.tracksRotation());
        const std::vector<std::string> columnsA = columnBytes(p.particles), columnsB = columnBytes(q.particles);
        ASSERT_EQ(columnsA.size(), columnsB.size());
        for (std::size_t k = 0; k < columnsA.size(); ++k)
            EXPECT_TRUE(columnsA[k] == columnsB[k]) << "population " << i << " column " << k;
        // v: columns, or the wind at P (a state read from a file knows its wind once restored).
        EXPECT_EQ(p.particles.keepsVelocity(), q.particles.keepsVelocity());
        auto moves = [](const ParticleSet& s) { return s.keepsVelocity() || s.windVelocity().wind != nullptr; };
        if (moves(p.particles) && moves(q.particles)) {
            std::size_t differ = 0;
            for (std::size_t k = 0; k < p.particles.size(); ++k) {
                const Vec3f x = p.particles.velocityAt(k), y = q.particles.velocityAt(k);
                differ += std::memcmp(&x, &y, sizeof x) != 0;
            }
            EXPECT_EQ(differ, 0u) << "population " << i << ": v";
        }
        // pscale and Cd: columns, or found from the ids (a state read from a file finds them once
        // restored into its simulation).
        EXPECT_EQ(p.particles.keepsAppearance(), q.particles.keepsAppearance());
        auto readable = [](const ParticleSet& s) { return s.keepsAppearance() || s.appearance() != nullptr; };
        if (!readable(p.particles) || !readable(q.particles)) continue;
        std::size_t differ = 0;
        for (std::size_t k = 0; k < p.particles.size(); ++k) {
            const Vec3f x = p.particles.colourAt(k), y = q.particles.colourAt(k);
            differ += p.particles.pscaleAt(k) != q.particles.pscaleAt(k) || x.x != y.x || x.y != y.y || x.z != y.z;
        }
        EXPECT_EQ(differ, 0u) << "population " << i << ": pscale or Cd";
    }
}

class StateFile : public ::testing::Test {
protected:
    void SetUp() override
    {
        mDir = fs::temp_directory_path() / ("windfx_state_file_test_" + std::to_string(::getpid()) + "_" +
                                            ::testing::UnitTest::GetInstance()->current_test_info()->name());
        fs::remove_all(mDir);
        fs::create_directories(mDir);
    }
    void TearDown() override { fs::remove_all(mDir); }
    fs::path mDir;
};

TEST_F(StateFile, RoundTripsEveryColumnAndCounterBitForBit)
{
    Simulation sim(smallStorm().simulation);
    for (int f = 0; f < 30; ++f) sim.advanceFrame();
    const SimulationState state = sim.captureState();
    ASSERT_EQ(state.populations.size(), 3u);
    for (const PopulationState& p : state.populations) EXPECT_GT(p.particles.size(), 10u);
    EXPECT_TRUE(state.populations[1].particles.tracksDrift());
    EXPECT_TRUE(state.populations[2].particles.tracksRotation());

    const fs::path path = mDir / ".s.####.vdb.state";
    writeStateFile(path, state, 12, 42);
    const SavedRun saved = readStateFile(path, 42);
    EXPECT_EQ(saved.firstFrame, 12);
    expectSameState(saved.state, state);
    for (const auto& e : fs::directory_iterator(mDir)) EXPECT_EQ(e.path(), path) << "only the state is left";
}

// A lent state (--low-memory: the cohorts' own sets, no copy) writes the copy's bytes, and reads
// back as the copy: every kind's columns cohort after cohort.
TEST_F(StateFile, ALentStateWritesTheCopysBytes)
{
    Simulation sim(smallStorm().simulation);
    for (int f = 0; f < 30; ++f) sim.advanceFrame();
    const SimulationState copy = sim.captureState();
    SimulationState lent = sim.lendState();
    ASSERT_GT(lent.populations.front().lent.size(), 1u) << "the storm has cohorts";
    const fs::path a = mDir / "copy.state", b = mDir / "lent.state";
    writeStateFile(a, copy, 1, 42);
    writeStateFile(b, lent, 1, 42);
    sim.takeBackState(std::move(lent));
    auto bytes = [](const fs::path& path) {
        std::ifstream in(path, std::ios::binary);
        return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    };
    const std::string written = bytes(a);
    ASSERT_GT(written.size(), 10000u);
    EXPECT_TRUE(written == bytes(b)) << "the lent state's file differs from the copy's";
    expectSameState(readStateFile(b, 42).state, copy);
}

TEST_F(StateFile, CorruptTruncatedForeignAndOtherCommandsAreRejected)
{
    Simulation sim(smallStorm().simulation);
    for (int f = 0; f < 5; ++f) sim.advanceFrame();
    const fs::path path = mDir / "state";
    writeStateFile(path, sim.captureState(), 1, 7);
    std::string bytes;
    {
        std::ifstream in(path, std::ios::binary);
        bytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    auto rewrite = [&](const std::string& content) { std::ofstream(path, std::ios::binary) << content; };
    auto expectRejected = [&](const std::string& fragment, std::uint64_t fingerprint = 7) {
        try {
            readStateFile(path, fingerprint);
            ADD_FAILURE() << "accepted; expected an error with \"" << fragment << "\"";
        } catch (const InputError& e) {
            EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(fragment), std::string::npos) << e.what();
        }
    };
    expectRejected("different command", 8);
    std::string flipped = bytes;
    flipped[bytes.size() / 2] ^= 0x10;
    rewrite(flipped);
    expectRejected("corrupt");
    rewrite(bytes.substr(0, bytes.size() - 100));
    expectRejected("corrupt");
    rewrite("not a state at all");
    expectRejected("not a windfx resume state");
    fs::remove(path);
    expectRejected("cannot read");
}

TEST(StateFilePath, IsHiddenNextToTheFirstFrameFolder)
{
    EXPECT_EQ(stateFilePath("cache/smoke.####.vdb"), fs::path("cache/.smoke.####.vdb.state"));
    EXPECT_EQ(stateFilePath("smoke.####.vdb"), fs::path(".smoke.####.vdb.state"));
    EXPECT_EQ(stateFilePath("shot/####/smoke.vdb"), fs::path("shot/.####_smoke.vdb.state"));
    EXPECT_EQ(stateFilePath("cache/s_####/a/p.vdb"), fs::path("cache/.s_####_a_p.vdb.state"));
    EXPECT_NE(stateFilePath("shot/####/smoke.vdb"), stateFilePath("shot/####/dust.vdb"))
        << "two runs in the same frame folders keep their own states";
}

// Run A straight to frame 36; run B to frame 13, save, read back into a fresh simulation C and go on
// to frame 36: C must equal A bit for bit, for every kind of particle.
TEST(SimulationResume, ContinuesBitForBitFromASavedState)
{
    const fs::path path = fs::temp_directory_path() / ("windfx_resume_" + std::to_string(::getpid()));
    for (const char* preset : {"smoke", "dust", "leaves", "storm"}) {
        SCOPED_TRACE(preset);
        SceneDef scene = loadScene(preset);
        scaleParticleCount(scene, 0.25);
        Simulation straight(scene.simulation), interrupted(scene.simulation), resumed(scene.simulation);
        for (int f = 0; f < 36; ++f) straight.advanceFrame();
        for (int f = 0; f < 13; ++f) interrupted.advanceFrame();
        writeStateFile(path, interrupted.captureState(), 1, 1);
        resumed.restoreState(readStateFile(path, 1).state);
        EXPECT_EQ(resumed.frame(), 13);
        while (resumed.frame() < 36) resumed.advanceFrame();
        const SimulationState a = straight.captureState(), c = resumed.captureState();
        EXPECT_GT(a.particleCount(), 50u);
        expectSameState(c, a);
    }
    fs::remove(path);
}

// Runs smallStorm 24 frames straight, and 10 frames, its state (changed by `alter`) through a
// state file and 14 more frames, and expects the same state at the end. `restored` looks at the
// resumed simulation right after its restore; `keepSmokeVelocity` runs both as the default mode.
void expectTheSameRunAfterAResume(const std::string& name, const std::function<void(SimulationState&)>& alter,
                                  const std::function<void(const SimulationState&)>& restored,
                                  bool keepSmokeVelocity = false)
{
    const fs::path path = fs::temp_directory_path() / ("windfx_resume_" + name + "_" + std::to_string(::getpid()));
    SceneDef scene = smallStorm();
    Simulation straight(scene.simulation), interrupted(scene.simulation), resumed(scene.simulation);
    if (keepSmokeVelocity) straight.keepSmokeVelocity(), resumed.keepSmokeVelocity();
    for (int f = 0; f < 24; ++f) straight.advanceFrame();
    for (int f = 0; f < 10; ++f) interrupted.advanceFrame();
    SimulationState state = interrupted.captureState();
    alter(state);
    writeStateFile(path, state, 1, 1);
    SimulationState read = readStateFile(path, 1).state;
    ASSERT_EQ(read.populations.size(), state.populations.size());
    for (std::size_t k = 0; k < read.populations.size(); ++k) {
        EXPECT_EQ(read.populations[k].keepsAppearance(), state.populations[k].keepsAppearance());
        EXPECT_EQ(read.populations[k].keepsVelocity(), state.populations[k].keepsVelocity());
    }
    resumed.restoreState(std::move(read));
    SimulationState lent = resumed.lendState();
    restored(lent);
    resumed.takeBackState(std::move(lent));
    while (resumed.frame() < 24) resumed.advanceFrame();
    const SimulationState a = straight.captureState(), c = resumed.captureState();
    EXPECT_GT(a.particleCount(), 50u);
    expectSameState(c, a);
    fs::remove(path);
}

// A state that keeps the pscale and colour columns, as every state did before the simulation
// found them from the ids, resumes the same run: the columns it stores are what the emitters drew.
TEST(SimulationResume, AStateWithPscaleAndColourColumnsResumesTheSameRun)
{
    auto keepColumns = [](SimulationState& state) {
        for (PopulationState& p : state.populations) {
            const ParticleSet& derived = p.particles;
            ASSERT_FALSE(derived.keepsAppearance());
            ParticleSet kept(derived.tracksDrift(), derived.tracksRotation(), derived.tracksHits(), true);
            if (!derived.keepsVelocity()) kept.findVelocityFromWind(derived.windVelocity());
            kept.resize(derived.size());
            ParticleSet::forEachColumnMember(derived.columns(), [&](auto member) { kept.*member = derived.*member; });
            for (std::size_t i = 0; i < derived.size(); ++i) {
                const Vec3f c = derived.colourAt(i);
                kept.pscale[i] = derived.pscaleAt(i), kept.cr[i] = c.x, kept.cg[i] = c.y, kept.cb[i] = c.z;
            }
            p.particles = std::move(kept);
        }
    };
    // The stored columns went to no one: the cohorts find them from the ids.
    auto noColumns = [](const SimulationState& lent) {
        for (const ParticleSet* set : lent.particleSets())
            EXPECT_TRUE(set->pscale.empty() && set->cr.empty() && set->cg.empty() && set->cb.empty());
    };
    expectTheSameRunAfterAResume("appearance", keepColumns, noColumns);
}

// A state written before smoke kept no v between frames holds its velocity columns (and its
// integrator says v is current): the restore drops them, and the run samples the wind again, the
// same bits, so it goes on as if never stopped.
TEST(SimulationResume, AStateWithSmokeVelocityColumnsResumesTheSameRun)
{
    auto keepVelocity = [](SimulationState& state) {
        bool hadSmoke = false;
        for (PopulationState& p : state.populations) {
            if (p.kind != ParticleKind::Smoke) continue;
            hadSmoke = p.particles.size() > 50;
            ASSERT_FALSE(p.particles.keepsVelocity());
            p.particles.keepVelocityOfTheWind();
            // The old smoke integrator's words: v current at this frame's time.
            for (CohortState& c : p.cohorts)
                c.integrator.at(3) = 1, c.integrator.at(4) = std::bit_cast<std::uint64_t>(state.time);
        }
        ASSERT_TRUE(hadSmoke);
    };
    auto noVelocity = [](const SimulationState& lent) {
        for (const PopulationState& p : lent.populations) {
            if (p.kind != ParticleKind::Smoke) continue;
            for (const ParticleSet* set : p.sets())
                EXPECT_TRUE(!set->keepsVelocity() && set->vx.empty()) << "the stored velocities went to no one";
        }
    };
    expectTheSameRunAfterAResume("velocity", keepVelocity, noVelocity);
}

// The other way: a state of a simulation that finds smoke's v from the wind (--low-memory) resumed
// by one that keeps it (the default mode): v sampled again at the restore, the same run.
TEST(SimulationResume, AStateWithoutSmokeVelocityResumesASimulationThatKeepsIt)
{
    auto keepsVelocity = [](const SimulationState& lent) {
        for (const ParticleSet* set : lent.particleSets()) EXPECT_TRUE(set->keepsVelocity());
    };
    expectTheSameRunAfterAResume(
        "keeps", [](SimulationState&) {}, keepsVelocity, /*keepSmokeVelocity=*/true);
}

// The bytes of `state`'s file as windfx wrote them before the ids named the emitters: every
// population's column flags without bit 2, and a column of each particle's emitter after `id`
// (`emitter(set, i)` gives it). Walks the file with the state in hand.
std::string withEmitterColumns(const std::string& file, const SimulationState& state,
                               const std::function<std::uint16_t(const ParticleSet&, std::size_t)>& emitter)
{
    std::size_t at = 8 + 4 + 4 + 8 + 8 + 8 + 8 + 8;  // magic … collisions
    at += 4 + 8 * state.hitsPerObstacle.size() + 5 * 8 + 4 + 4 + 4 + 4;
    std::string out = file.substr(0, at);
    for (const PopulationState& p : state.populations) {
        std::size_t flags = at + 4 + 1 + 1;
        out += file.substr(at, flags - at);
        std::uint16_t bits;
        std::memcpy(&bits, file.data() + flags, 2);
        EXPECT_EQ(bits & 4, 4) << "a state written now says it has no emitter column";
        bits = std::uint16_t(bits & ~4);
        out.append(reinterpret_cast<const char*>(&bits), 2);
        std::size_t next = flags + 2 + 8;
        for (const CohortState& c : p.cohorts) next += 4 + 8 + 8 + 8 * c.born.size() + 8 + 8 + 8 * c.integrator.size();
        next += 8;
        const std::vector<const ParticleSet*> sets = p.sets();
        ParticleSet::Columns columns = sets.front()->columns();
        columns.hits = false;
        std::size_t throughId = 0, rest = 0;
        bool pastId = false;
        ParticleSet::forEachColumnMember(columns, [&](auto member) {
            std::size_t bytes = 0;
            for (const ParticleSet* set : sets) bytes += (set->*member).size() * sizeof((set->*member)[0]);
            (pastId ? rest : throughId) += bytes;
            if constexpr (std::is_same_v<std::decay_t<decltype(sets.front()->*member)>, Column<std::int64_t>>)
                pastId = true;
        });
        out += file.substr(flags + 2, next + throughId - (flags + 2));
        for (const ParticleSet* set : sets)
            for (std::size_t i = 0; i < set->size(); ++i) {
                const std::uint16_t e = emitter(*set, i);
                out.append(reinterpret_cast<const char*>(&e), 2);
            }
        out += file.substr(next + throughId, rest);
        at = next + throughId + rest;
    }
    EXPECT_EQ(at + 8, file.size()) << "walked the whole state";
    const std::uint64_t digest = Digest().add(out.data(), out.size()).value();
    out.append(reinterpret_cast<const char*>(&digest), 8);
    return out;
}

std::string fileBytes(const fs::path& path)
{
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A state written while every particle kept a column of its emitter resumes the same run; one
// whose emitter column contradicts its ids is refused as damaged, in one line.
TEST(SimulationResume, AStateWithAnEmitterColumnResumesTheSameRun)
{
    const fs::path path = fs::temp_directory_path() / ("windfx_resume_emitters_" + std::to_string(::getpid()));
    SceneDef scene = loadScene("storm");  // several kinds and emitters
    scaleParticleCount(scene, 0.05);
    Simulation straight(scene.simulation), interrupted(scene.simulation), resumed(scene.simulation);
    for (int f = 0; f < 24; ++f) straight.advanceFrame();
    for (int f = 0; f < 10; ++f) interrupted.advanceFrame();
    const SimulationState state = interrupted.captureState();
    writeStateFile(path, state, 1, 1);
    const std::string now = fileBytes(path);
    auto ofId = [](const ParticleSet& s, std::size_t i) { return std::uint16_t(s.emitterAt(i)); };
    const std::string old = withEmitterColumns(now, state, ofId);
    EXPECT_EQ(old.size(), now.size() + 2 * state.particleCount());
    std::set<std::uint16_t> emitters;
    for (const ParticleSet* set : state.particleSets())
        for (std::size_t i = 0; i < set->size(); ++i) emitters.insert(ofId(*set, i));
    EXPECT_GE(emitters.size(), 2u) << "particles of two emitters at frame 10, so the column says something";
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(old.data(), std::streamsize(old.size()));
    resumed.restoreState(readStateFile(path, 1).state);
    while (resumed.frame() < 24) resumed.advanceFrame();
    expectSameState(resumed.captureState(), straight.captureState());

    const std::string damaged = withEmitterColumns(
        now, state, [&](const ParticleSet& s, std::size_t i) { return std::uint16_t(ofId(s, i) + (i == 7 ? 1 : 0)); });
    std::ofstream(path, std::ios::binary | std::ios::trunc).write(damaged.data(), std::streamsize(damaged.size()));
    try {
        readStateFile(path, 1);
        ADD_FAILURE() << "a state whose emitters contradict its ids was read";
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  path.string() + ": not a usable windfx resume state (an emitter column that does not match its ids)");
    }
    fs::remove(path);
}

// The comparison above has teeth: losing one counter (the dust's Brownian step number, which keys
// its random kicks) changes the continuation.
TEST(SimulationResume, ARestoreWithoutTheIntegratorCountersDiverges)
{
    SceneDef scene = loadScene("dust");
    scaleParticleCount(scene, 0.05);
    Simulation straight(scene.simulation), interrupted(scene.simulation), resumed(scene.simulation);
    for (int f = 0; f < 12; ++f) straight.advanceFrame();
    for (int f = 0; f < 6; ++f) interrupted.advanceFrame();
    SimulationState state = interrupted.captureState();
    ASSERT_EQ(state.populations.size(), 1u);
    // Every cohort's counter is lost: solve counts, then the step number.
    for (CohortState& c : state.populations[0].cohorts) {
        ASSERT_EQ(c.integrator.size(), 4u);
        EXPECT_GT(c.integrator[3], 0u);
        c.integrator[3] = 0;
    }
    resumed.restoreState(std::move(state));
    while (resumed.frame() < 12) resumed.advanceFrame();
    const ParticleSet &a = straight.particles(ParticleKind::Dust), &c = resumed.particles(ParticleKind::Dust);
    ASSERT_EQ(a.size(), c.size());
    EXPECT_FALSE(sameBits(a.px, c.px)) << "the Brownian kicks must depend on the restored step number";
}

TEST(SimulationResume, AStateOfAnotherSceneIsRejected)
{
    SceneDef dust = loadScene("dust"), storm = loadScene("storm");
    scaleParticleCount(dust, 0.05), scaleParticleCount(storm, 0.05);
    Simulation a(dust.simulation), b(storm.simulation);
    a.advanceFrame();
    EXPECT_THROW(b.restoreState(a.captureState()), InputError);
}

}  // namespace
}  // namespace windfx
