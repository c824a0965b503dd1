// Issue 7's workloads, side by side in one run (a plain program: one measurement is a whole
// 24-frame run, and the comparisons are ratios of figures taken in the same session):
//
//   field    WindField::sample<float>, velocity only, on the same points, at the W1 start time,
//            split into 512-point chunks with forEachChunk as the simulation does: the bare rate
//   W1       smoke tracers, RK2, the `smoke` preset's whole time-varying wind (breeze, two
//            vortices, three octaves of curl noise, the building and the ground), through
//            Simulation::advanceFrame(): integrate, age, emit, collide, reap, the frame's wind at P
//   OpenVDB  the W1 baseline: the same points in an openvdb::points::PointDataGrid (P only, float);
//            per frame the wind (+ the smoke's buoyancy, which W1 adds too) resampled at the
//            frame's time onto a 128³ Vec3SGrid over the preset's [domain] (voxel centres,
//            WindField::sample<float> per 512-voxel leaf, in parallel), then one
//            points::advectPoints(points, velocity, order, 1/96 s, 4 steps); timed: both. Order 2
//            is the baseline, 1 and 4 are context. Points that leave the grid are not deleted by
//            OpenVDB: they stop (zero background velocity); they are counted.
//   W2       dust: the smoke preset with its chimney emitting dust instead (below), second order
//            (staggered-implicit-explicit, the default) with drag, gravity, Brownian jitter and
//            bouncing, through Simulation::advanceFrame(); rate per CPU-second and per wall second
//
// Rates are particle-steps per second: for the simulations the live particles at each frame's
// start × that frame's steps, summed over the frames; for OpenVDB points × 4 × frames.
//
// Getting 10⁶ live particles without simulating for minutes: the Simulation is built, its state
// captured, and the population's ParticleSet replaced by the points of bench/plume_points.h
// (positions and ages over the preset's plume) with plausible cold attributes (life > age drawn
// as the emitter draws lifetimes, conditioned on the age; pscale and Cd as the emitter draws them;
// unique ids), the state's clock moved on to the frame where the emitter, whose rate is scaled to
// N / mean lifetime (births ≈ deaths), has given birth to at least N particles (ids are the last N
// of those births, so newborns get fresh ids), and restored. The count then stays near N.
//
// W2's scene: loadScene("smoke") with the chimney's kind = dust and inherit_wind = 1 (born moving
// with the air), and dust.toml's [dust] block: staggered-implicit-explicit, drag 40 1/s, gravity
// (0, 0, −9.81) m/s², brownian 0.3 m/s/√s, collision = bounce (restitution 0.1, friction 0.6)
// against the building and the ground. Seeded dust moves with the wind plus its settling velocity
// g/D.
//
// The Blender reference (issue 7): about 1.1 M particle-steps per CPU-second on one core for
// this Blender 3.4 scene: one particle system emitting 10⁶ particles at once (Emission: Number
// 10⁶, Frame Start = End = 1, Lifetime past the 24 frames), Physics: Newtonian, Integration:
// Midpoint (second order), Timestep 1/24 s with Subframes 3 (Δt = 1/96 s, 4 steps a frame at 24
// fps), Field Weights: Gravity 1 (scene gravity −9.81 m/s²), and four force fields: a Wind (the
// breeze), a Vortex (the eddy), a Turbulence (size 1.5 m; its noise has a fixed depth, taken as
// the equivalent of three octaves of curl noise) and a Drag (linear). Blender's fields are forces
// (its Drag damps towards rest, not towards the wind), so the scene is the same kind of work, not
// the same motion: W2 is windfx's like-for-like, second order with gravity and drag towards a wind
// of a breeze, vortices and three octaves of noise, plus what Blender's scene lacks (obstacles in
// the wind, Brownian jitter, collisions, emission and reaping).
//
//   workloads_bench [PARTICLES] [FRAMES] [REPEATS] [THREADS] [WHICH] [SCENE]
//   defaults:        1000000     24       3         1,2       all     still
// SCENE: still; moving — the smoke preset's building driven along its keys (kMovingBuilding),
// the same scene with one moving obstacle (issue 22: within 15 % of the still one); or parked —
// the building held still where the moving one is halfway through the measured second (t = 4.5 s),
// the control for `moving`: the same geometry, nothing moving.
// WHICH: all; main (without the OpenVDB orders 1 and 4); or one of field, w1, openvdb, w2 (a
// profile of one workload).
// Each repetition runs every workload at every thread count, interleaved; medians are printed.
// Setup (points, grids, states, copies) is outside the timing.
#include <openvdb/openvdb.h>
#include <openvdb/points/PointAdvect.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/tree/LeafManager.h>
#include <sys/resource.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/plume_points.h"
#include "core/parallel.h"
#include "emitters/births.h"
#include "emitters/counter_rng.h"
#include "emitters/emission_schedule.h"
#include "engine/scene/scene.h"
#include "engine/sim/simulation.h"

namespace {

using namespace windfx;

constexpr std::size_t kChunk = 512;     // points per parallel task, as in the engine
constexpr int kSubsteps = 4;            // per frame, the smoke preset's
constexpr int kGridResolution = 128;    // the OpenVDB velocity grid: 128³ voxels over [domain]
constexpr double kBlenderRate = 1.1e6;  // particle-steps per CPU-second, one core (issue 7)

double wallSeconds()
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// The whole process's CPU time (every thread: TBB's workers are in RUSAGE_SELF).
double cpuSeconds()
{
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    const auto seconds = [](const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); };
    return seconds(usage.ru_utime) + seconds(usage.ru_stime);
}

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// ---------------------------------------------------------------------------------------------
// Seeding a simulation with N live particles.

// n plume points inside the scene's [domain] (about 3 % of plume_points.h's cloud lies outside,
// where the simulation would kill them in the first step): the first n of a larger cloud that
// lie inside (a cloud's first points do not depend on its size).
bench::PlumePoints<float> plumePointsInDomain(const SceneDef& scene, std::size_t n)
{
    const auto inside = [&](double x, double y, double z) {
        return x >= scene.simulation.domainMin.x && x <= scene.simulation.domainMax.x &&
               y >= scene.simulation.domainMin.y && y <= scene.simulation.domainMax.y &&
               z >= scene.simulation.domainMin.z && z <= scene.simulation.domainMax.z;
    };
    for (std::size_t m = n + n / 8 + 64;; m *= 2) {
        const bench::PlumePoints<float> cloud = bench::plumePoints<float>(scene, m);
        bench::PlumePoints<float> points;
        for (std::size_t i = 0; i < m && points.size() < n; ++i) {
            if (!inside(cloud.x[i], cloud.y[i], cloud.z[i])) continue;
            points.x.push_back(cloud.x[i]), points.y.push_back(cloud.y[i]), points.z.push_back(cloud.z[i]);
            points.age.push_back(cloud.age[i]);
        }
        if (points.size() == n) return points;
    }
}

// The scene's one emitter scaled so its rate is n / mean lifetime: births ≈ deaths at n alive.
void scaleForSteadyState(SceneDef& scene, std::size_t n)
{
    if (scene.simulation.emitters.size() != 1) throw std::runtime_error("expected a scene with one emitter");
    const EmitterDef& def = scene.simulation.emitters[0].def;
    // lifetimes are uniform in lifetime × [1 − spread, 1 + spread]: the mean is `lifetime`
    scaleParticleCount(scene, double(n) / (def.rate * def.lifetime));
}

// The state of `simulation` (just built) with its one population replaced by `points`, at the
// first frame by which the emitter has given birth to at least n particles.
SimulationState seededState(const Simulation& simulation, const bench::PlumePoints<float>& points)
{
    const SimulationDef& sim = simulation.def();
    const EmitterDef& def = sim.emitters[0].def;
    const std::size_t n = points.size();
    SimulationState state = simulation.captureState();
    const EmissionSchedule schedule(def.schedule());
    std::int64_t frame = 0;
    while (schedule.expectedCount(simulation.clock().frameTime(frame)) < double(n)) ++frame;
    state.frame = frame;
    state.time = simulation.clock().frameTime(frame);
    const auto born = static_cast<std::uint64_t>(std::floor(schedule.expectedCount(state.time)));
    PopulationState& population = state.populations.at(0);
    for (CohortState& c : population.cohorts) c.born.at(0) = born;

    // The velocity: smoke carries the wind at P (+ buoyancy, as the kind writes it); dust moves
    // with the wind plus its settling velocity g/D.
    std::vector<float> ux(n), uy(n), uz(n);
    forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
        sim.wind.sample<float>(state.time, points.span().subspan(begin, end - begin),
                               Vec3Span<float>{ux.data(), uy.data(), uz.data(), n}.subspan(begin, end - begin));
    });
    const Vec3d extra = population.kind == ParticleKind::Smoke ? sim.smoke.buoyancy
                        : sim.dust.drag > 0.0                  ? (1.0 / sim.dust.drag) * sim.dust.gravity
                                                               : Vec3d{0.0, 0.0, 0.0};

    ParticleSet& p = population.particles;
    // With velocity columns (a state as written before smoke kept none between frames): the
    // restore drops them for smoke, whose v is the wind at P.
    p = ParticleSet(p.tracksDrift(), p.tracksRotation(), p.tracksHits(), p.keepsAppearance());
    p.resize(n);
    const double lo = def.lifetime * (1.0 - def.lifetimeSpread), hi = def.lifetime * (1.0 + def.lifetimeSpread);
    for (std::size_t i = 0; i < n; ++i) {
        CounterRng rng(sim.seed + 1000, 0, i);
        p.px[i] = points.x[i], p.py[i] = points.y[i], p.pz[i] = points.z[i];
        p.vx[i] = ux[i] + float(extra.x), p.vy[i] = uy[i] + float(extra.y), p.vz[i] = uz[i] + float(extra.z);
        const double age = points.age[i];
        // A steady population's life given its age: the emitter's uniform lifetime, conditioned on life > age.
        const double from = std::max(lo, age);
        p.age[i] = float(age);
        p.life[i] = std::max(float(from + rng.uniform() * std::max(0.0, hi - from)), std::nextafter(float(age), 1e9f));
        if (p.keepsAppearance()) {  // else found from the ids, as the emitter drew them
            p.pscale[i] = float(def.pscale * rng.uniform(1.0 - def.pscaleSpread, 1.0 + def.pscaleSpread));
            const double brightness = rng.uniform(1.0 - def.colorSpread, 1.0 + def.colorSpread);
            p.cr[i] = float(def.color.x * brightness), p.cg[i] = float(def.color.y * brightness);
            p.cb[i] = float(def.color.z * brightness);
        }
        p.id[i] = particleId(0, born - n + i);
        if (p.tracksDrift()) p.drift[i] = 0.0f;  // x and v in step at a frame time
    }
    // Each particle goes to the cohort its birth index belongs to, cohort after cohort.
    const auto cohorts = static_cast<std::uint32_t>(population.cohorts.size());
    std::vector<ParticleSet> parts(
        cohorts, ParticleSet(p.tracksDrift(), p.tracksRotation(), p.tracksHits(), p.keepsAppearance()));
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint64_t k = born - n + i;
        for (std::uint32_t c = 0; c < cohorts; ++c) {
            if (!ownsBirth(Shard{c, cohorts}, 0, k)) continue;
            ParticleSet& part = parts[c];
            const std::size_t j = part.size();
            part.resize(j + 1);
            ParticleSet::forEachColumnMember(p.columns(), [&](auto member) { (part.*member)[j] = (p.*member)[i]; });
        }
    }
    p = ParticleSet(p.tracksDrift(), p.tracksRotation(), p.tracksHits(), p.keepsAppearance());
    for (std::uint32_t c = 0; c < cohorts; ++c) {
        population.cohorts[c].count = parts[c].size();
        p.append(parts[c]);
    }
    return state;
}

// W2's scene: the smoke preset, its chimney emitting dust configured as dust.toml's [dust].
// The building backing off upwind at 0.5 m/s through the shot, for SCENE = moving.
const char* const kMovingBuilding =
    "wind.obstacle[0].center_keys=[[0, [4.5, 0, 2.25]], [2, [3.5, 0, 2.25]], [4, [2.5, 0, 2.25]], [6, [1.5, 0, 2.25]]]";
const char* const kParkedBuilding = "wind.obstacle[0].center=[2.25, 0, 2.25]";  // kMovingBuilding at t = 4.5 s
std::vector<std::string> gSceneOverrides;  // SCENE's --set overrides for every loadScene here

SceneDef dustScene()
{
    SceneDef scene = loadScene("smoke", gSceneOverrides);
    scene.name = "smoke-dust";
    for (EmitterEntry& entry : scene.simulation.emitters) {
        entry.kind = ParticleKind::Dust;
        entry.def.inheritWind = 1.0;
    }
    scene.simulation.dust.method = SecondOrderMethod{SecondOrderScheme::StaggeredImplicitExplicit, {}};
    scene.simulation.dust.drag = 40.0;
    scene.simulation.dust.gravity = Vec3d{0.0, 0.0, -9.81};
    scene.simulation.dust.brownian = 0.3;
    scene.simulation.dust.collision = CollisionDef{CollisionResponse::Bounce, 0.1, 0.6};
    return scene;
}

struct SimulationRun {
    double wall = 0.0, cpu = 0.0;  // s
    double particleSteps = 0.0;
    std::size_t firstCount = 0, lastCount = 0;
    double stepsPerFrame = 0.0;
    std::uint64_t diedOfAge = 0, diedOutside = 0, diedOther = 0;
};

SimulationRun runSimulation(Simulation& simulation, const SimulationState& start, int frames)
{
    simulation.restoreState(start);  // a copy, outside the timing
    const DeathCounts before = simulation.deaths();
    SimulationRun run;
    run.firstCount = simulation.particleCount();
    int steps = 0;
    const double wall0 = wallSeconds(), cpu0 = cpuSeconds();
    std::vector<std::size_t> alive(simulation.cohorts().size());
    for (int f = 0; f < frames; ++f) {
        for (std::size_t c = 0; c < alive.size(); ++c) alive[c] = simulation.cohorts()[c].particleCount();
        simulation.advanceFrame();
        // Each cohort takes its own steps.
        for (std::size_t c = 0; c < alive.size(); ++c)
            run.particleSteps += double(alive[c]) * double(simulation.cohorts()[c].populations.at(0).stepsLastFrame);
        steps += simulation.lastFrameStats().steps.at(0);
    }
    run.wall = wallSeconds() - wall0, run.cpu = cpuSeconds() - cpu0;
    run.lastCount = simulation.particleCount();
    run.stepsPerFrame = double(steps) / frames;
    const DeathCounts& after = simulation.deaths();
    run.diedOfAge = after.age - before.age, run.diedOutside = after.outside - before.outside;
    run.diedOther = after.total() - before.total() - run.diedOfAge - run.diedOutside;
    return run;
}

struct Rate {
    double wall = 0.0, cpu = 0.0;  // per second of wall time, per CPU-second of the process
};

// The bare field: `passes` velocity-only evaluations of every point, in 512-point chunks.
Rate fieldRate(const WindField& wind, const bench::PlumePoints<float>& points, double time, int passes)
{
    const std::size_t n = points.size();
    std::vector<float> ux(n), uy(n), uz(n);
    const auto pass = [&] {
        forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
            wind.sample<float>(time, points.span().subspan(begin, end - begin),
                               Vec3Span<float>{ux.data(), uy.data(), uz.data(), n}.subspan(begin, end - begin));
        });
    };
    pass();  // wakes TBB's workers
    const double wall0 = wallSeconds(), cpu0 = cpuSeconds();
    for (int k = 0; k < passes; ++k) pass();
    const double evaluations = double(n) * passes;
    return {evaluations / (wallSeconds() - wall0), evaluations / (cpuSeconds() - cpu0)};
}

// ---------------------------------------------------------------------------------------------
// The OpenVDB baseline.

namespace vdbp = openvdb::points;

class OpenVdbBaseline {
public:
    OpenVdbBaseline(const SceneDef& scene, const bench::PlumePoints<float>& points)
        : mScene(scene), mMin(scene.simulation.domainMin), mMax(scene.simulation.domainMax)
    {
        openvdb::initialize();
        std::vector<openvdb::Vec3f> positions(points.size());
        for (std::size_t i = 0; i < points.size(); ++i) positions[i] = {points.x[i], points.y[i], points.z[i]};
        // The points' own voxel size as windfx's cache chooses it: about 8 points per voxel.
        const vdbp::PointAttributeVector<openvdb::Vec3f> wrapper(positions);
        mPointVoxelSize = vdbp::computeVoxelSize(wrapper, 8);
        const auto pointTransform = openvdb::math::Transform::createLinearTransform(mPointVoxelSize);
        mPoints = vdbp::createPointDataGrid<vdbp::NullCodec, vdbp::PointDataGrid>(positions, *pointTransform);
        mOutsideAtStart = countOutside(*mPoints);

        // 128³ voxels whose centres are min + (i + ½) h, h = (max − min) / 128 per axis.
        const openvdb::Vec3d h = (toVdb(mMax) - toVdb(mMin)) / double(kGridResolution);
        mVoxel = h;
        auto transform = openvdb::math::Transform::createLinearTransform(1.0);
        transform->postScale(h);
        transform->postTranslate(toVdb(mMin) + 0.5 * h);
        mVelocity = openvdb::Vec3SGrid::create(openvdb::Vec3f(0.0f));
        mVelocity->setTransform(transform);
        mVelocity->setName("vel");
        mVelocity->setGridClass(openvdb::GRID_UNKNOWN);  // collocated, not staggered
        mVelocity->denseFill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(kGridResolution - 1)),
                             openvdb::Vec3f(0.0f), /*active=*/true);
        mLeaves = std::make_unique<openvdb::tree::LeafManager<openvdb::Vec3STree>>(mVelocity->tree());
        const std::size_t leavesPerAxis = kGridResolution / openvdb::Vec3STree::LeafNodeType::DIM;
        if (mLeaves->leafCount() != leavesPerAxis * leavesPerAxis * leavesPerAxis)
            throw std::runtime_error("velocity grid: expected dense leaves");
        const openvdb::Vec3d first = mVelocity->indexToWorld(openvdb::Coord(0));
        if ((first - (toVdb(mMin) + 0.5 * h)).length() > 1e-9) throw std::runtime_error("velocity grid transform");
    }

    struct Run {
        double wall = 0.0, cpu = 0.0, resample = 0.0;  // s
        std::size_t outside = 0, total = 0;
        openvdb::Vec3d centroidShift{0.0};
    };

    // `frames` frames from `time0`: resample, then one advectPoints call of kSubsteps steps.
    Run run(int order, double time0, int frames)
    {
        vdbp::PointDataGrid::Ptr points = mPoints->deepCopy();  // outside the timing
        const double dt = 1.0 / (mScene.simulation.fps * kSubsteps);
        Run r;
        const double wall0 = wallSeconds(), cpu0 = cpuSeconds();
        for (int f = 0; f < frames; ++f) {
            const double t0 = wallSeconds();
            resample(time0 + f / mScene.simulation.fps);
            r.resample += wallSeconds() - t0;
            vdbp::advectPoints(*points, *mVelocity, static_cast<openvdb::Index>(order), dt,
                               static_cast<openvdb::Index>(kSubsteps));
        }
        r.wall = wallSeconds() - wall0, r.cpu = cpuSeconds() - cpu0;
        r.outside = countOutside(*points);
        r.total = static_cast<std::size_t>(vdbp::pointCount(points->tree()));
        r.centroidShift = centroid(*points) - centroid(*mPoints);
        return r;
    }

    double pointVoxelSize() const { return mPointVoxelSize; }
    openvdb::Vec3d voxel() const { return mVoxel; }
    std::size_t outsideAtStart() const { return mOutsideAtStart; }

private:
    static openvdb::Vec3d toVdb(const Vec3d& v) { return {v.x, v.y, v.z}; }

    // The wind (+ the smoke's buoyancy) at every voxel centre at `time`, one leaf (512 voxels,
    // the engine's chunk) per task.
    void resample(double time)
    {
        const Vec3d buoyancy = mScene.simulation.smoke.buoyancy;
        const openvdb::Vec3d min = toVdb(mMin), h = mVoxel;
        mLeaves->foreach ([&](openvdb::Vec3STree::LeafNodeType& leaf, std::size_t) {
            constexpr openvdb::Index kVoxels = openvdb::Vec3STree::LeafNodeType::SIZE;
            float x[kVoxels], y[kVoxels], z[kVoxels], ux[kVoxels], uy[kVoxels], uz[kVoxels];
            for (openvdb::Index i = 0; i < kVoxels; ++i) {
                const openvdb::Coord ijk = leaf.offsetToGlobalCoord(i);
                x[i] = float(min.x() + (ijk.x() + 0.5) * h.x());
                y[i] = float(min.y() + (ijk.y() + 0.5) * h.y());
                z[i] = float(min.z() + (ijk.z() + 0.5) * h.z());
            }
            mScene.simulation.wind.sample<float>(time, Vec3Span<const float>{x, y, z, kVoxels},
                                                 Vec3Span<float>{ux, uy, uz, kVoxels});
            for (openvdb::Index i = 0; i < kVoxels; ++i) {
                leaf.setValueOnly(
                    i, openvdb::Vec3f(ux[i] + float(buoyancy.x), uy[i] + float(buoyancy.y), uz[i] + float(buoyancy.z)));
            }
        });
    }

    template <class F>
    void forEachPoint(const vdbp::PointDataGrid& grid, F&& f) const
    {
        const openvdb::math::Transform& transform = grid.transform();
        for (auto leaf = grid.tree().cbeginLeaf(); leaf; ++leaf) {
            const vdbp::AttributeHandle<openvdb::Vec3f> handle(leaf->constAttributeArray("P"));
            for (auto index = leaf->beginIndexOn(); index; ++index) {
                const openvdb::Vec3d voxelPosition = handle.get(*index);
                f(transform.indexToWorld(voxelPosition + index.getCoord().asVec3d()));
            }
        }
    }

    std::size_t countOutside(const vdbp::PointDataGrid& grid) const
    {
        std::size_t outside = 0;
        forEachPoint(grid, [&](const openvdb::Vec3d& p) {
            const bool in = p.x() >= mMin.x && p.x() <= mMax.x && p.y() >= mMin.y && p.y() <= mMax.y &&
                            p.z() >= mMin.z && p.z() <= mMax.z;
            outside += in ? 0 : 1;
        });
        return outside;
    }

    openvdb::Vec3d centroid(const vdbp::PointDataGrid& grid) const
    {
        openvdb::Vec3d sum(0.0);
        std::size_t n = 0;
        forEachPoint(grid, [&](const openvdb::Vec3d& p) { sum += p, ++n; });
        return n ? sum / double(n) : sum;
    }

    const SceneDef& mScene;
    Vec3d mMin, mMax;
    openvdb::Vec3d mVoxel{0.0};
    double mPointVoxelSize = 0.0;
    vdbp::PointDataGrid::Ptr mPoints;
    std::size_t mOutsideAtStart = 0;
    openvdb::Vec3SGrid::Ptr mVelocity;
    std::unique_ptr<openvdb::tree::LeafManager<openvdb::Vec3STree>> mLeaves;
};

// ---------------------------------------------------------------------------------------------

std::vector<int> parseThreads(const std::string& text)
{
    std::vector<int> threads;
    std::stringstream in(text);
    for (std::string item; std::getline(in, item, ',');) {
        if (std::atoi(item.c_str()) > 0) threads.push_back(std::atoi(item.c_str()));
    }
    return threads;
}

// Medians per (row, threads).
struct Table {
    std::map<std::string, std::map<int, std::vector<double>>> values;
    void add(const std::string& row, int threads, double v) { values[row][threads].push_back(v); }
    double get(const std::string& row, int threads) const
    {
        const auto r = values.find(row);
        if (r == values.end()) return 0.0;
        const auto t = r->second.find(threads);
        return t == r->second.end() ? 0.0 : median(t->second);
    }
    // The median of the repetitions' own ratios a_i / b_i (the i-th figures were taken in the same
    // repetition): steadier than a ratio of medians when the machine's speed drifts.
    double pairedRatio(const std::string& a, const std::string& b, int threads, double bScale = 1.0) const
    {
        const auto ra = values.find(a), rb = values.find(b);
        if (ra == values.end() || rb == values.end()) return 0.0;
        const auto ta = ra->second.find(threads), tb = rb->second.find(threads);
        if (ta == ra->second.end() || tb == rb->second.end()) return 0.0;
        std::vector<double> ratios;
        for (std::size_t i = 0; i < std::min(ta->second.size(), tb->second.size()); ++i)
            ratios.push_back(ta->second[i] / (bScale * tb->second[i]));
        return median(ratios);
    }
};

}  // namespace

int main(int argc, char** argv)
{
    const std::size_t n = argc > 1 ? std::strtoull(argv[1], nullptr, 10) : 1'000'000;
    const int frames = argc > 2 ? std::atoi(argv[2]) : 24;
    const int repeats = argc > 3 ? std::atoi(argv[3]) : 3;
    const std::vector<int> threadCounts = parseThreads(argc > 4 ? argv[4] : "1,2");
    const std::string which = argc > 5 ? argv[5] : "all";
    const std::string sceneKind = argc > 6 ? argv[6] : "still";
    const bool known =
        which == "all" || which == "main" || which == "field" || which == "w1" || which == "openvdb" || which == "w2";
    if (n == 0 || frames <= 0 || repeats <= 0 || threadCounts.empty() || !known ||
        (sceneKind != "still" && sceneKind != "moving" && sceneKind != "parked")) {
        std::fprintf(stderr,
                     "usage: workloads_bench [PARTICLES] [FRAMES] [REPEATS] [THREADS e.g. 1,2] "
                     "[all|main|field|w1|openvdb|w2] [still|moving|parked]\n");
        return 2;
    }
    if (sceneKind == "moving") gSceneOverrides.push_back(kMovingBuilding);
    if (sceneKind == "parked") gSceneOverrides.push_back(kParkedBuilding);
    const bool several = which == "all" || which == "main";
    const bool runField = several || which == "field", runW1 = several || which == "w1";
    const bool runOpenVdb = several || which == "openvdb", runW2 = several || which == "w2";
    const std::vector<int> orders = which == "main" ? std::vector<int>{2} : std::vector<int>{2, 1, 4};

    // --- setup, untimed
    const double setup0 = wallSeconds();
    SceneDef smoke = loadScene("smoke", gSceneOverrides);
    const bench::PlumePoints<float> points = plumePointsInDomain(smoke, n);
    scaleForSteadyState(smoke, n);
    SceneDef dust = dustScene();
    scaleForSteadyState(dust, n);
    // Built only for the workloads asked for (a profile of one workload stays clean).
    const auto smokeSimulation = std::make_unique<Simulation>(smoke.simulation);
    const SimulationState smokeStart = seededState(*smokeSimulation, points);
    std::unique_ptr<Simulation> dustSimulation;
    SimulationState dustStart;
    if (runW2) {
        dustSimulation = std::make_unique<Simulation>(dust.simulation);
        dustStart = seededState(*dustSimulation, points);
    }
    std::unique_ptr<OpenVdbBaseline> vdb;
    if (runOpenVdb) vdb = std::make_unique<OpenVdbBaseline>(smoke, points);
    std::printf("setup %.1f s: %zu points over the smoke plume, %d frames, %d repetitions, threads",
                wallSeconds() - setup0, n, frames, repeats);
    for (int t : threadCounts) std::printf(" %d", t);
    std::printf("\n  W1 smoke: emitter rate %.0f/s (particle_scale %.3g), starts at frame %lld (t = %.3f s)\n",
                smoke.simulation.emitters[0].def.rate, smoke.particleScale, static_cast<long long>(smokeStart.frame),
                smokeStart.time);
    if (runW2) {
        std::printf("  W2 dust:  emitter rate %.0f/s, starts at frame %lld\n", dust.simulation.emitters[0].def.rate,
                    static_cast<long long>(dustStart.frame));
    }
    if (runOpenVdb) {
        std::printf(
            "  OpenVDB: points voxel %.4f m; velocity grid %d^3, voxel %.4f x %.4f x %.4f m; %zu of %zu points "
            "outside [domain] at the start\n",
            vdb->pointVoxelSize(), kGridResolution, vdb->voxel().x(), vdb->voxel().y(), vdb->voxel().z(),
            vdb->outsideAtStart(), n);
    }
    std::fflush(stdout);

    // --- measurements, interleaved
    Table table;
    const double stepsPerPoint = double(kSubsteps) * frames;  // OpenVDB
    for (int r = 0; r < repeats; ++r) {
        for (int threads : threadCounts) {
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
            if (runField) {
                const Rate field = fieldRate(smoke.simulation.wind, points, smokeStart.time, 2);
                table.add("field", threads, field.wall);
                table.add("field cpu", threads, field.cpu);
                std::printf("rep %d, %d thread(s): field %.3f M eval/s, %.3f M eval per CPU-second\n", r + 1, threads,
                            field.wall / 1e6, field.cpu / 1e6);
            }
            const auto simulate = [&](const char* name, Simulation& simulation, const SimulationState& start) {
                const SimulationRun run = runSimulation(simulation, start, frames);
                const std::string key = name;
                table.add(key, threads, run.particleSteps / run.wall);
                table.add(key + " cpu", threads, run.particleSteps / run.cpu);
                table.add(key + " wall", threads, run.wall);
                table.add(key + " cpu s", threads, run.cpu);
                table.add(key + " steps/frame", threads, run.stepsPerFrame);
                std::printf(
                    "rep %d, %d thread(s): %s %.2f s wall, %.2f s CPU, %.3f M steps/s, %.3f M steps per CPU-second, "
                    "%zu -> %zu particles, %.2f steps/frame, died: age %llu outside %llu other %llu\n",
                    r + 1, threads, name, run.wall, run.cpu, run.particleSteps / run.wall / 1e6,
                    run.particleSteps / run.cpu / 1e6, run.firstCount, run.lastCount, run.stepsPerFrame,
                    static_cast<unsigned long long>(run.diedOfAge), static_cast<unsigned long long>(run.diedOutside),
                    static_cast<unsigned long long>(run.diedOther));
                std::fflush(stdout);
            };
            const auto advect = [&](int order) {
                const OpenVdbBaseline::Run v = vdb->run(order, smokeStart.time, frames);
                const std::string row = "OpenVDB RK" + std::to_string(order);
                table.add(row, threads, double(n) * stepsPerPoint / v.wall);
                table.add(row + " cpu", threads, double(n) * stepsPerPoint / v.cpu);
                table.add(row + " advect only", threads, double(n) * stepsPerPoint / (v.wall - v.resample));
                table.add(row + " resample", threads, v.resample);
                table.add(row + " wall", threads, v.wall);
                table.add(row + " outside", threads, double(v.outside));
                std::printf(
                    "rep %d, %d thread(s): OpenVDB order %d %.2f s wall (resample %.2f s), %.2f s CPU, %.3f M steps/s, "
                    "%zu points, %zu outside [domain], centroid moved (%.2f, %.2f, %.2f) m\n",
                    r + 1, threads, order, v.wall, v.resample, v.cpu, double(n) * stepsPerPoint / v.wall / 1e6, v.total,
                    v.outside, v.centroidShift.x(), v.centroidShift.y(), v.centroidShift.z());
                std::fflush(stdout);
            };
            // The three main rows first, so they interleave most closely; the context orders last.
            if (runW1) simulate("W1", *smokeSimulation, smokeStart);
            if (runOpenVdb) advect(orders.front());
            if (runW2) simulate("W2", *dustSimulation, dustStart);
            if (runOpenVdb) {
                for (std::size_t o = 1; o < orders.size(); ++o) advect(orders[o]);
            }
        }
    }

    // --- the table of medians
    std::printf("\nmedians of %d, %zu particles, %d frames (M = 10^6 per second of wall time unless stated)\n", repeats,
                n, frames);
    std::printf("%-44s", "");
    for (int t : threadCounts) std::printf(" %10d thr", t);
    std::printf("\n");
    const auto row = [&](const char* label, const std::string& key, double scale, const char* format) {
        std::printf("%-44s", label);
        for (int t : threadCounts) std::printf(format, table.get(key, t) / scale);
        std::printf("\n");
    };
    row("field: WindField::sample velocity (M eval/s)", "field", 1e6, " %14.3f");
    row("field (M eval per CPU-second)", "field cpu", 1e6, " %14.3f");
    row("W1 smoke RK2 advanceFrame (M steps/s)", "W1", 1e6, " %14.3f");
    row("W1 (M steps per CPU-second)", "W1 cpu", 1e6, " %14.3f");
    row("W1 wall (s)", "W1 wall", 1.0, " %14.2f");
    row("W1 steps per frame", "W1 steps/frame", 1.0, " %14.2f");
    row("OpenVDB advectPoints RK2 (M steps/s)", "OpenVDB RK2", 1e6, " %14.3f");
    row("OpenVDB RK2 (M steps per CPU-second)", "OpenVDB RK2 cpu", 1e6, " %14.3f");
    row("OpenVDB RK2 advectPoints alone (M steps/s)", "OpenVDB RK2 advect only", 1e6, " %14.3f");
    row("OpenVDB RK2 wall (s)", "OpenVDB RK2 wall", 1.0, " %14.2f");
    row("OpenVDB RK2 of which resampling (s)", "OpenVDB RK2 resample", 1.0, " %14.2f");
    row("OpenVDB RK2 points outside [domain]", "OpenVDB RK2 outside", 1.0, " %14.0f");
    row("OpenVDB advectPoints RK1 (M steps/s)", "OpenVDB RK1", 1e6, " %14.3f");
    row("OpenVDB RK1 advectPoints alone (M steps/s)", "OpenVDB RK1 advect only", 1e6, " %14.3f");
    row("OpenVDB advectPoints RK4 (M steps/s)", "OpenVDB RK4", 1e6, " %14.3f");
    row("OpenVDB RK4 advectPoints alone (M steps/s)", "OpenVDB RK4 advect only", 1e6, " %14.3f");
    row("W2 dust staggered-IMEX (M steps/s wall)", "W2", 1e6, " %14.3f");
    row("W2 dust (M steps per CPU-second)", "W2 cpu", 1e6, " %14.3f");
    row("W2 wall (s)", "W2 wall", 1.0, " %14.2f");
    row("W2 CPU (s)", "W2 cpu s", 1.0, " %14.2f");
    row("W2 steps per frame", "W2 steps/frame", 1.0, " %14.2f");

    std::printf("\nratios: of the medians above | median of the per-repetition ratios\n");
    std::printf("%-44s", "");
    for (int t : threadCounts) std::printf(" %19d thr", t);
    std::printf("\n");
    const auto ratio = [&](const char* label, const std::string& a, const std::string& b, double bScale) {
        std::printf("%-44s", label);
        for (int t : threadCounts) {
            const double denominator = bScale * table.get(b, t);
            std::printf(" %11.3f | %7.3f", denominator > 0 ? table.get(a, t) / denominator : 0.0,
                        table.pairedRatio(a, b, t, bScale));
        }
        std::printf("\n");
    };
    ratio("W1 / (field / 2)          (target >= 0.75)", "W1", "field", 0.5);
    ratio("  the same per CPU-second", "W1 cpu", "field cpu", 0.5);
    ratio("W1 / OpenVDB RK2          (target >= 3)", "W1", "OpenVDB RK2", 1.0);
    ratio("  the same per CPU-second", "W1 cpu", "OpenVDB RK2 cpu", 1.0);
    std::printf("%-44s", "W2 per CPU-s / Blender 1.1 M (target >= 15)");
    for (int t : threadCounts) std::printf(" %11.3f | %7s", table.get("W2 cpu", t) / kBlenderRate, "");
    std::printf("\n");
    return 0;
}
