// The floor for writing a cache frame (issue 7): OpenVDB's own point-data grid of the same points
// and attributes that `windfx run` writes for a smoke frame, built and written the most direct way
// OpenVDB 10 offers, next to windfx's writeFrame of the same particles, interleaved in one run.
// A plain program (not Google Benchmark) so that every round times every configuration once, in
// a shuffled order, and each ratio is taken within a round.
//
// The frame: n smoke particles over the `smoke` preset's plume at t = 1 s (bench/plume_particles.h):
// P (16-bit fixed point, the voxel size windfx's automatic choice gives these points), v, id
// (int64), age, life, pscale, Cd (float), the groups `smoke` and `chimney` (every point in both,
// as a run of the preset writes them), Blosc on.
//
//   floor          tools::createPointIndexGrid, points::createPointDataGrid<FixedPointCodec<false>>,
//                  appendAttribute + populateAttribute per attribute, appendGroup + setGroup from
//                  a membership vector, io::File::write. Its input is already in OpenVDB's form
//                  (AoS Vec3f arrays, membership vectors), prepared untimed. No fsync.
//   floor+fsync    the same, then fsync of the file and of its folder (what windfx's atomic write
//                  adds, less the temporary name and the rename).
//   windfx         writeFrame(path, sets, metadata, the preset's CacheOptions, groups) exactly as
//                  writeFrameOutputs calls it for `windfx run`: the voxel size chosen per frame
//                  (computeVoxelSize), the half-step rounding shift, the streamed point grid
//                  (engine/cache/point_grids.h: the values encoded from the SoA columns as the file is
//                  written), the groups, the checked stream, fsync, rename, fsync of the folder.
//   windfx-fixed   the same with [cache] voxel_size set to that voxel size: windfx less the choice.
//   disk           the disk itself, now: the bytes windfx wrote for this frame in one write(), fsync
//                  of the file and of its folder (issue 23: windfx at ≥ 75 % of this speed).
//   windfx-cohorts windfx with the same particles dealt into 64 sets as a run deals its cohorts:
//                  what a --low-memory frame is written from (the cohorts' own sets).
//
// Each configuration × 10⁵ and 10⁶ points × TBB at 1 and 2 threads (tbb::global_control). Files go
// to a ScratchFolder under $TMPDIR or /tmp (bench/scratch_folder.h).
//
//   write_floor_bench [ROUNDS]                    the table (default 7 rounds; medians)
//   write_floor_bench phases [ROUNDS]             where the time goes at 10⁶ points, step by step
//   write_floor_bench loop VARIANT N THREADS K    K writes of one configuration, for `perf record`
#include <fcntl.h>
#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>
#include <tbb/global_control.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "bench/plume_particles.h"
#include "bench/scratch_folder.h"
#include "engine/cache/frame_writer.h"
#include "engine/scene/scene.h"

namespace {

using namespace windfx;
namespace fs = std::filesystem;
namespace vdbp = openvdb::points;

constexpr double kTime = 1.0;  // s: the frame's time

double wallNow() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }
double cpuNow()
{
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v)
{
    std::sort(v.begin(), v.end());
    const std::size_t n = v.size();
    return n == 0 ? 0.0 : (n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]));
}

void syncPath(const fs::path& path, bool directory)
{
    const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0) return;
    ::fsync(fd);
    ::close(fd);
}

// The frame in OpenVDB's own input form.
struct FloorInput {
    std::vector<openvdb::Vec3f> P, v, Cd;
    std::vector<std::int64_t> id;
    std::vector<float> age, life, pscale;
    std::vector<short> member;  // every point is in both groups
    double voxelSize = 0.0;     // m
};

FloorInput floorInputOf(const ParticleSet& p, double voxelSize)
{
    FloorInput in;
    const std::size_t n = p.size();
    in.P.resize(n), in.v.resize(n), in.Cd.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        in.P[i] = {p.px[i], p.py[i], p.pz[i]};
        in.v[i] = {p.vx[i], p.vy[i], p.vz[i]};
        const Vec3f c = p.colourAt(i);
        in.Cd[i] = {c.x, c.y, c.z};
    }
    in.id.assign(p.id.begin(), p.id.end()), in.age.assign(p.age.begin(), p.age.end());
    in.life.assign(p.life.begin(), p.life.end());
    in.pscale.resize(n);
    for (std::size_t i = 0; i < n; ++i) in.pscale[i] = p.pscaleAt(i);
    in.member.assign(n, 1);
    in.voxelSize = voxelSize;
    return in;
}

// Seconds spent in each step of one floor write, for `phases`.
struct Steps {
    std::map<std::string, double> seconds;
    std::vector<std::string> order;
    double last = 0.0;
    void start() { last = wallNow(); }
    void mark(const std::string& name)
    {
        const double now = wallNow();
        if (!seconds.count(name)) order.push_back(name);
        seconds[name] += now - last;
        last = now;
    }
};

template <class T>
void addNull(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const char* name,
             const std::vector<T>& values)
{
    vdbp::appendAttribute<T, vdbp::NullCodec>(grid.tree(), name);
    vdbp::populateAttribute(grid.tree(), index.tree(), name, vdbp::PointAttributeVector<T>(values));
}

void floorWrite(const FloorInput& in, const fs::path& path, bool sync, Steps* steps = nullptr)
{
    auto mark = [&](const char* name) {
        if (steps) steps->mark(name);
    };
    if (steps) steps->start();
    const auto xform = openvdb::math::Transform::createLinearTransform(in.voxelSize);
    const vdbp::PointAttributeVector<openvdb::Vec3f> positions(in.P);
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positions, *xform);
    mark("point index grid");
    auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(*index, positions, *xform);
    grid->setName("points");
    mark("point data grid + P (fxpt16)");
    addNull(*grid, *index, "v", in.v);
    mark("v");
    addNull(*grid, *index, "id", in.id);
    mark("id");
    addNull(*grid, *index, "age", in.age);
    addNull(*grid, *index, "life", in.life);
    addNull(*grid, *index, "pscale", in.pscale);
    mark("age, life, pscale");
    addNull(*grid, *index, "Cd", in.Cd);
    mark("Cd");
    for (const char* group : {"smoke", "chimney"}) {
        vdbp::appendGroup(grid->tree(), group);
        vdbp::setGroup(grid->tree(), index->tree(), in.member, group);
    }
    mark("groups (membership vectors)");
    openvdb::MetaMap meta;
    meta.insertMeta("frame", openvdb::Int64Metadata(24));
    openvdb::io::File file(path.string());
    file.setCompression(openvdb::io::COMPRESS_BLOSC);
    file.write(openvdb::GridCPtrVec{grid}, meta);
    file.close();
    mark("io::File::write (Blosc)");
    if (sync) {
        syncPath(path, false);
        syncPath(path.parent_path(), true);
        mark("fsync file + folder");
    }
}

struct Frame {
    std::shared_ptr<const SceneDef> scene;  // where it is stays put: the cohorts' v is its wind at P
    ParticleSet particles;
    FloorInput floor;
    CacheOptions runOptions, fixedOptions;
    FrameGroups groups{{"smoke"}, {"chimney"}};
    FrameMetadata metadata;
    std::string windfxBytes;  // the windfx file's bytes, for the disk variant
    // The same particles dealt into 64 cohorts as a run deals its births (pairs round the
    // cohorts), v found from the wind as a run's smoke finds it: the sets a --low-memory frame is
    // written from.
    std::vector<ParticleSet> cohorts;
    FrameGroups cohortGroups;
};

constexpr std::size_t kCohorts = 64;

Frame makeFrame(const SceneDef& scene, std::size_t n)
{
    Frame f;
    f.scene = std::make_shared<const SceneDef>(scene);
    f.particles = bench::plumeParticles(scene, n, kTime);
    f.runOptions = scene.cache;
    const double voxel = chooseVoxelSize(f.particles, scene.cache);
    f.fixedOptions = scene.cache;
    f.fixedOptions.voxelSize = voxel;
    f.floor = floorInputOf(f.particles, voxel);
    f.metadata = FrameMetadata{24, kTime, scene.simulation.fps, scene.simulation.seed, scene.name, "smoke:4", {}};
    f.cohorts.assign(kCohorts, ParticleSet());
    std::vector<std::size_t> sizes(kCohorts, 0);
    for (std::size_t i = 0; i < n; ++i) ++sizes[(i / 2) % kCohorts];
    for (std::size_t c = 0; c < kCohorts; ++c) {
        f.cohorts[c].deriveAppearance(f.particles.appearance());
        f.cohorts[c].resize(sizes[c]);
    }
    ParticleSet::forEachColumnMember(f.particles.columns(), [&](auto member) {
        std::vector<std::size_t> next(kCohorts, 0);
        for (std::size_t i = 0; i < n; ++i) {
            const std::size_t c = (i / 2) % kCohorts;
            (f.cohorts[c].*member)[next[c]++] = (f.particles.*member)[i];
        }
    });
    for (ParticleSet& c : f.cohorts) c.findVelocityFromWind({&f.scene->simulation.wind, {0.0f, 0.0f, 0.0f}, kTime});
    f.cohortGroups = {std::vector<std::string>(kCohorts, "smoke"), {"chimney"}};
    return f;
}

enum class Variant { Floor, FloorFsync, Windfx, WindfxFixed, Disk, WindfxCohorts };
constexpr const char* kVariantNames[] = {"floor", "floor+fsync", "windfx", "windfx-fixed", "disk", "windfx-cohorts"};
constexpr int kVariants = 6;

// The disk's own speed at this size, now: the windfx file's bytes in one write(), then fsync of the
// file and its folder, as windfx's atomic write ends.
void diskWrite(const std::string& bytes, const fs::path& path)
{
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd < 0) throw std::runtime_error("cannot open " + path.string());
    std::size_t done = 0;
    while (done < bytes.size()) {
        const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
        if (n <= 0) throw std::runtime_error("cannot write " + path.string());
        done += std::size_t(n);
    }
    ::fsync(fd);
    ::close(fd);
    syncPath(path.parent_path(), true);
}

fs::path targetOf(Variant variant, const fs::path& folder)
{
    switch (variant) {
        case Variant::Floor:
        case Variant::FloorFsync:
            return folder / "floor.vdb";
        case Variant::Disk:
            return folder / "disk.bin";
        case Variant::Windfx:
            return folder / "smoke.0024.vdb";
        case Variant::WindfxFixed:
            return folder / "fixed.0024.vdb";
        case Variant::WindfxCohorts:
            return folder / "cohorts.0024.vdb";
    }
    return {};
}

void removeTarget(Variant variant, const fs::path& folder)
{
    std::error_code ec;
    fs::remove(targetOf(variant, folder), ec);
    syncPath(folder, true);
}

fs::path write(const Frame& f, Variant variant, const fs::path& folder)
{
    switch (variant) {
        case Variant::Floor:
        case Variant::FloorFsync: {
            const fs::path path = targetOf(variant, folder);
            floorWrite(f.floor, path, variant == Variant::FloorFsync);
            return path;
        }
        case Variant::Disk: {
            const fs::path path = targetOf(variant, folder);
            diskWrite(f.windfxBytes, path);
            return path;
        }
        case Variant::Windfx:
        case Variant::WindfxFixed: {
            const fs::path path = targetOf(variant, folder);
            writeFrame(path, std::vector<const ParticleSet*>{&f.particles}, f.metadata,
                       variant == Variant::Windfx ? f.runOptions : f.fixedOptions, &f.groups);
            return path;
        }
        case Variant::WindfxCohorts: {
            const fs::path path = targetOf(variant, folder);
            std::vector<const ParticleSet*> sets;
            for (const ParticleSet& c : f.cohorts) sets.push_back(&c);
            writeFrame(path, sets, f.metadata, f.runOptions, &f.cohortGroups);
            return path;
        }
    }
    return {};
}

struct Config {
    std::size_t n;
    int threads;
    Variant variant;
};

struct Samples {
    std::vector<double> wall, cpu;  // s per write
    double bytes = 0.0;             // the last file's size
};

int table(int rounds)
{
    const SceneDef scene = loadScene("smoke");
    const std::vector<std::size_t> sizes{100'000, 1'000'000};
    std::map<std::size_t, Frame> frames;
    for (std::size_t n : sizes) frames.emplace(n, makeFrame(scene, n));
    std::vector<Config> configs;
    for (std::size_t n : sizes)
        for (int t : {1, 2})
            for (Variant v : {Variant::Floor, Variant::FloorFsync, Variant::Windfx, Variant::WindfxFixed, Variant::Disk,
                              Variant::WindfxCohorts})
                configs.push_back({n, t, v});
    const bench::ScratchFolder folder("write-floor");
    // First touch of every file, untimed; the disk variant writes what windfx wrote.
    for (std::size_t n : sizes) {
        std::ifstream in(write(frames.at(n), Variant::Windfx, folder.path()), std::ios::binary);
        frames.at(n).windfxBytes.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
    for (const Config& c : configs) write(frames.at(c.n), c.variant, folder.path());

    std::map<std::tuple<std::size_t, int, int>, Samples> samples;
    std::mt19937 shuffle(7);
    for (int r = 0; r < rounds; ++r) {
        std::shuffle(configs.begin(), configs.end(), shuffle);
        for (const Config& c : configs) {
            const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                            static_cast<std::size_t>(c.threads));
            const int reps = c.n <= 100'000 ? 5 : 1;  // each sample ≥ 0.1 s
            double wall = 0.0, cpu = 0.0;
            fs::path path;
            for (int k = 0; k < reps; ++k) {
                // Each write makes a new file, as a run's frames do: freeing the last one's blocks
                // (a discard on this disk) is not timed.
                removeTarget(c.variant, folder.path());
                const double w0 = wallNow(), c0 = cpuNow();
                path = write(frames.at(c.n), c.variant, folder.path());
                wall += wallNow() - w0, cpu += cpuNow() - c0;
            }
            Samples& s = samples[{c.n, c.threads, static_cast<int>(c.variant)}];
            s.wall.push_back(wall / reps);
            s.cpu.push_back(cpu / reps);
            s.bytes = static_cast<double>(fs::file_size(path));
        }
        std::fprintf(stderr, "round %d/%d\n", r + 1, rounds);
    }

    std::printf("voxel size (windfx's automatic choice, used by every variant):");
    for (std::size_t n : sizes) std::printf(" %zu points: %.4f m", n, frames.at(n).fixedOptions.voxelSize);
    std::printf(
        "\n\n| points | threads | variant | median ms | min–max ms | CPU ms | CPU/wall | M points/s | bytes/point |\n");
    std::printf("|---|---|---|---|---|---|---|---|---|\n");
    for (std::size_t n : sizes)
        for (int t : {1, 2})
            for (int v = 0; v < kVariants; ++v) {
                const Samples& s = samples.at({n, t, v});
                const double wall = median(s.wall), cpu = median(s.cpu);
                std::printf("| %zu | %d | %s | %.1f | %.1f–%.1f | %.1f | %.2f | %.2f | %.2f |\n", n, t,
                            kVariantNames[v], 1e3 * wall, 1e3 * *std::min_element(s.wall.begin(), s.wall.end()),
                            1e3 * *std::max_element(s.wall.begin(), s.wall.end()), 1e3 * cpu, cpu / wall,
                            1e-6 * static_cast<double>(n) / wall, s.bytes / static_cast<double>(n));
            }
    // Ratios within a round (the same moment of the host), then their median.
    auto ratio = [&](std::size_t n, int t, Variant a, Variant b) {
        const Samples &sa = samples.at({n, t, static_cast<int>(a)}), &sb = samples.at({n, t, static_cast<int>(b)});
        std::vector<double> r;
        for (std::size_t i = 0; i < sa.wall.size(); ++i) r.push_back(sa.wall[i] / sb.wall[i]);
        return std::pair{median(r), median(sa.wall) / median(sb.wall)};
    };
    // Speeds against windfx's (time of the other / time of windfx), with the issue 23 targets at 2
    // threads: windfx ≥ 2.5× OpenVDB's conversion + write + fsync, and ≥ 75 % of the disk's speed.
    std::printf(
        "\n| points | threads | floor+fsync / windfx (target ≥ 2.5) | disk / windfx (target ≥ 0.75) | "
        "floor / windfx | floor+fsync / windfx-fixed | disk MB/s | windfx MB/s |\n|---|---|---|---|---|---|---|---|\n");
    for (std::size_t n : sizes)
        for (int t : {1, 2}) {
            std::printf("| %zu | %d |", n, t);
            for (auto [a, b] :
                 {std::pair{Variant::FloorFsync, Variant::Windfx}, std::pair{Variant::Disk, Variant::Windfx},
                  std::pair{Variant::Floor, Variant::Windfx}, std::pair{Variant::FloorFsync, Variant::WindfxFixed}}) {
                const auto [perRound, ofMedians] = ratio(n, t, a, b);
                std::printf(" %.2f (%.2f) |", perRound, ofMedians);
            }
            const Samples& disk = samples.at({n, t, static_cast<int>(Variant::Disk)});
            const Samples& windfx = samples.at({n, t, static_cast<int>(Variant::Windfx)});
            std::printf(" %.0f | %.0f |\n", 1e-6 * disk.bytes / median(disk.wall),
                        1e-6 * windfx.bytes / median(windfx.wall));
        }
    std::printf("(median of the per-round ratios; in brackets the ratio of the medians)\n");
    return 0;
}

// ---- phases: the floor step by step, and windfx's extra steps on their own ------------------

// windfx's positions as its writer hands them to OpenVDB (frame_writer.cpp's ShiftedPositions):
// doubles, moved by half a fixed-point step.
class ShiftedPositions {
public:
    using PosType = openvdb::Vec3d;
    using value_type = openvdb::Vec3d;
    ShiftedPositions(const std::vector<openvdb::Vec3f>& p, double shift) : mP(p), mShift(shift) {}
    std::size_t size() const { return mP.size(); }
    void getPos(std::size_t n, openvdb::Vec3d& xyz) const { xyz = openvdb::Vec3d(mP[n]) + mShift; }

private:
    const std::vector<openvdb::Vec3f>& mP;
    double mShift;
};

int phases(int rounds)
{
    const SceneDef scene = loadScene("smoke");
    const std::size_t n = 1'000'000;
    const Frame f = makeFrame(scene, n);
    const bench::ScratchFolder folder("write-floor");
    for (int t : {1, 2}) {
        const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(t));
        Steps floorSteps;
        std::map<std::string, std::vector<double>> extra;
        std::vector<std::string> extraOrder;
        auto time = [&](const std::string& name, auto&& body) {
            if (!extra.count(name)) extraOrder.push_back(name);
            const double w0 = wallNow();
            body();
            extra[name].push_back(wallNow() - w0);
        };
        floorWrite(f.floor, folder.path() / "floor.vdb", true);  // warm
        std::vector<double> floorTotals;
        for (int r = 0; r < rounds; ++r) {
            Steps one;
            floorWrite(f.floor, folder.path() / "floor.vdb", true, &one);
            double total = 0.0;
            for (const std::string& name : one.order) {
                if (!floorSteps.seconds.count(name)) floorSteps.order.push_back(name);
                floorSteps.seconds[name] += one.seconds[name] / rounds;
                total += one.seconds[name];
            }
            floorTotals.push_back(total);
            time("windfx writeFrame (the run's path)", [&] { write(f, Variant::Windfx, folder.path()); });
            time("windfx writeFrame, fixed voxel", [&] { write(f, Variant::WindfxFixed, folder.path()); });
            time("chooseVoxelSize (computeVoxelSize, after a gather)",
                 [&] { static_cast<void>(chooseVoxelSize(f.particles, f.runOptions)); });
            std::vector<openvdb::Vec3f> gathered;
            time("gather one Vec3 (SoA → AoS)", [&] {
                gathered.resize(n);
                for (std::size_t i = 0; i < n; ++i)
                    gathered[i] = {f.particles.vx[i], f.particles.vy[i], f.particles.vz[i]};
            });
            const auto xform = openvdb::math::Transform::createLinearTransform(f.floor.voxelSize);
            time("index grid from shifted Vec3d (windfx)", [&] {
                const ShiftedPositions shifted(f.floor.P, 0.5 * f.floor.voxelSize / 65535.0);
                const auto index =
                    openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(shifted, *xform);
                auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(
                    *index, shifted, *xform);
            });
            time("index grid from Vec3f (floor)", [&] {
                const vdbp::PointAttributeVector<openvdb::Vec3f> positions(f.floor.P);
                const auto index =
                    openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positions, *xform);
                auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(
                    *index, positions, *xform);
            });
            {
                const vdbp::PointAttributeVector<openvdb::Vec3f> positions(f.floor.P);
                const auto index =
                    openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positions, *xform);
                auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec<false>, vdbp::PointDataGrid>(
                    *index, positions, *xform);
                time("2 groups, membership built from the emitter column (windfx)", [&] {
                    std::vector<short> membership(n);
                    std::fill(membership.begin(), membership.end(), short(1));
                    vdbp::appendGroup(grid->tree(), "smoke");
                    vdbp::setGroup(grid->tree(), index->tree(), membership, "smoke");
                    for (std::size_t i = 0; i < n; ++i) membership[i] = f.particles.emitterAt(i) == 0 ? 1 : 0;
                    vdbp::appendGroup(grid->tree(), "chimney");
                    vdbp::setGroup(grid->tree(), index->tree(), membership, "chimney");
                });
                vdbp::dropGroups(grid->tree());
                time("2 groups, setGroup(tree, name, true) (all members)", [&] {
                    for (const char* g : {"smoke", "chimney"}) {
                        vdbp::appendGroup(grid->tree(), g);
                        vdbp::setGroup(grid->tree(), g, true);
                    }
                });
            }
        }
        std::printf("\n%zu points, %d thread(s), %d rounds\n\n| floor step | mean ms |\n|---|---|\n", n, t, rounds);
        for (const std::string& name : floorSteps.order)
            std::printf("| %s | %.1f |\n", name.c_str(), 1e3 * floorSteps.seconds[name]);
        std::printf("| **floor+fsync total (median)** | %.1f |\n", 1e3 * median(floorTotals));
        std::printf("\n| windfx step, timed alone | median ms |\n|---|---|\n");
        for (const std::string& name : extraOrder)
            std::printf("| %s | %.1f |\n", name.c_str(), 1e3 * median(extra[name]));
    }
    return 0;
}

int loop(const std::string& variantName, std::size_t n, int threads, int count)
{
    const auto* it = std::find(std::begin(kVariantNames), std::end(kVariantNames), variantName);
    if (it == std::end(kVariantNames)) {
        std::fprintf(stderr, "unknown variant %s\n", variantName.c_str());
        return 2;
    }
    const Variant variant = static_cast<Variant>(it - std::begin(kVariantNames));
    const Frame f = makeFrame(loadScene("smoke"), n);
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(threads));
    const bench::ScratchFolder folder("write-floor");
    if (variant == Variant::Disk) {
        std::fprintf(stderr, "the disk variant needs the table's windfx file\n");
        return 2;
    }
    double wall = 0.0;
    for (int k = 0; k < count; ++k) {
        removeTarget(variant, folder.path());
        const double w0 = wallNow();
        write(f, variant, folder.path());
        wall += wallNow() - w0;
    }
    std::printf("%s %zu points, %d thread(s): %.1f ms per write\n", variantName.c_str(), n, threads,
                1e3 * wall / count);
    return 0;
}

}  // namespace

int main(int argc, char** argv)
{
    openvdb::initialize();
    const std::vector<std::string> args(argv + 1, argv + argc);
    if (!args.empty() && args[0] == "phases") return phases(args.size() > 1 ? std::atoi(args[1].c_str()) : 5);
    if (!args.empty() && args[0] == "loop" && args.size() == 5)
        return loop(args[1], std::strtoull(args[2].c_str(), nullptr, 10), std::atoi(args[3].c_str()),
                    std::atoi(args[4].c_str()));
    return table(args.empty() ? 7 : std::atoi(args[0].c_str()));
}
