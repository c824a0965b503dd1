#include "engine/cache/frame_writer.h"

#include <fcntl.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "core/errors.h"
#include "core/parallel.h"
#include "core/vdb_file_check.h"
#include "emitters/counter_rng.h"
#include "engine/cache/frame_attributes.h"
#include "engine/cache/point_grids.h"
#include "engine/cache/up_axis.h"
#include "engine/cache/vdb_file.h"

namespace windfx {

namespace vdbp = openvdb::points;

namespace {

std::string systemError() { return std::strerror(errno); }

// OpenVDB's computeVoxelSize builds point-index grids over every point several times: a third of
// a frame's write at 10⁶ points. Points per voxel scale with the density, so a sample of a
// fraction 1/k of a frame's points (k = n / 2¹⁵) at voxel size v has the frame's count at v / ∛k:
// the choice from ~32 768 points, scaled, stays within 4 % of the full one on a plume
// (frame_writer_test). The sample is the points whose id hashes below a threshold, so it depends on
// which points the frame holds, never on their order or the threads: a frame
// merged from a sharded run's parts (`windfx merge`) gets the whole run's voxel size.
constexpr std::size_t kVoxelSizeSample = 1 << 15;

double voxelSizeFor(const FrameNumbering& parts, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const std::size_t n = pointCount(parts);
    double size = 1.0;
    if (n >= 2) {
        const auto perVoxel = static_cast<std::uint32_t>(std::max(1.0, options.pointsPerVoxel));
        const bool all = n <= kVoxelSizeSample;
        const std::uint64_t threshold = all ? ~std::uint64_t(0) : (~std::uint64_t(0) / n) * kVoxelSizeSample;
        // computeVoxelSize depends only on the set of points it is given (their bounding box and
        // the voxels they fill), so the sample is gathered chunk by chunk in parallel.
        constexpr std::size_t kChunk = 1 << 16;
        std::vector<std::vector<openvdb::Vec3f>> chunks((n + kChunk - 1) / kChunk);
        forEachChunk(n, kChunk, [&](std::size_t begin, std::size_t end) {
            std::vector<openvdb::Vec3f>& chosen = chunks[begin / kChunk];
            std::size_t first = 0;
            for (const FramePart& part : parts) {
                const ParticleSet& s = *part.set;
                for (std::size_t i = std::max(begin, first); i < std::min(end, part.end); ++i) {
                    const std::size_t k = i - first;
                    if (!all && mix64(static_cast<std::uint64_t>(s.id[k])) > threshold) continue;
                    chosen.push_back(vdbVec(toUpAxis(options.upAxis, Vec3f{s.px[k], s.py[k], s.pz[k]})));
                }
                first = part.end;
            }
        });
        std::vector<openvdb::Vec3f> sample;
        for (const std::vector<openvdb::Vec3f>& chosen : chunks)
            sample.insert(sample.end(), chosen.begin(), chosen.end());
        if (sample.size() >= 2) {
            size = vdbp::computeVoxelSize(vdbp::PointAttributeVector<openvdb::Vec3f>(sample), perVoxel);
            if (!all) size /= std::cbrt(static_cast<double>(n) / static_cast<double>(sample.size()));
        }
    }
    // A power of two scales a float exactly, so P's offset in its voxel, stored as a float, holds
    // every bit of it and P reads back exactly (a sharded run's part files: `windfx merge`).
    if (options.exactPositions) size = std::exp2(std::round(std::log2(size)));
    return size;
}

}  // namespace

double chooseVoxelSize(const ParticleSet& particles, const CacheOptions& options)
{
    return voxelSizeFor(numberingOf({&particles}), options);
}

void writeFrame(const std::filesystem::path& path, const ParticleSet& particles, const FrameMetadata& metadata,
                const CacheOptions& options)
{
    writeFrame(path, std::vector<const ParticleSet*>{&particles}, metadata, options);
}

void writeFrame(const std::filesystem::path& path, const std::vector<const ParticleSet*>& sets,
                const FrameMetadata& metadata, const CacheOptions& options, const FrameGroups* groups,
                const ColumnsWritten& written)
{
    initializeOpenVdb();
    const FrameNumbering parts = numberingOf(sets);
    const double voxelSize = voxelSizeFor(parts, options);
    const openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    // The grid holds no values: it encodes them from the sets as the file is written.
    const auto pageHeaders = std::make_shared<FramePages>();
    // Every group of columns is told by the time the grid is in the stream, before the flush:
    // those the grid has no attribute of (no groups, no hits) with the last.
    const auto announce = std::make_shared<ColumnsAnnouncer>(written);
    const auto grid = streamedPointGrid(
        parts, options, groups, *transform, [announce](FrameColumns c) { announce->through(c); }, pageHeaders);
    try {
        writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, options.upAxis),
                               [&](std::ostream& os) {
                                   pageHeaders->fill(os);
                                   announce->through(FrameColumns::Emitters);
                               });
    } catch (...) {
        pageHeaders->stop();
        throw;
    }
}

namespace {

template <class... Columns>
void release(Columns&... columns)
{
    (std::decay_t<decltype(columns)>().swap(columns), ...);
}

}  // namespace

void releaseFrameColumns(ParticleSet& p, FrameColumns written)
{
    switch (written) {
        case FrameColumns::Positions:
            if (p.keepsVelocity()) release(p.px, p.py, p.pz);  // else v is found from them, next
            return;
        case FrameColumns::Velocities:
            release(p.vx, p.vy, p.vz, p.drift);
            if (!p.keepsVelocity()) release(p.px, p.py, p.pz);
            return;
        case FrameColumns::Ids:
            return;  // the groups read the emitters from the ids, last
        case FrameColumns::Scalars:
            release(p.age, p.life, p.pscale);
            return;
        case FrameColumns::Colours:
            release(p.cr, p.cg, p.cb);
            return;
        case FrameColumns::Rotations:
            release(p.qw, p.qx, p.qy, p.qz, p.wx, p.wy, p.wz);
            return;
        case FrameColumns::Hits:
            release(p.hitpx, p.hitpy, p.hitpz, p.hitnx, p.hitny, p.hitnz, p.hitvx, p.hitvy, p.hitvz, p.hittime);
            return;
        case FrameColumns::Emitters:
            release(p.id);
            return;
    }
}

void checkOutputDirectory(const std::filesystem::path& directory)
{
    const std::filesystem::path dir = directory.empty() ? std::filesystem::path(".") : directory;
    std::error_code ec;
    if (std::filesystem::exists(dir, ec) && !std::filesystem::is_directory(dir, ec)) {
        throw InputError(dir.string() + ": output folder is not a directory");
    }
    std::filesystem::create_directories(dir, ec);
    if (ec) throw InputError(dir.string() + ": cannot create output folder: " + ec.message());
    const std::filesystem::path probe = dir / (".windfx-write-test-" + std::to_string(::getpid()));
    const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL, 0644);
    if (fd < 0) throw InputError(dir.string() + ": output folder is not writable: " + systemError());
    ::close(fd);
    std::filesystem::remove(probe, ec);
}

}  // namespace windfx
