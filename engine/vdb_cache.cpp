#include "engine/vdb_cache.h"

#include <fcntl.h>
#include <unistd.h>

#include <openvdb/openvdb.h>
#include <openvdb/points/PointConversion.h>
#include <openvdb/points/PointDataGrid.h>
#include <openvdb/points/PointGroup.h>
#include <openvdb/tools/PointIndexGrid.h>
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <mutex>
#include <type_traits>

#include "core/errors.h"
#include "engine/up_axis.h"
#include "engine/vdb_file.h"
#include "engine/vdb_file_check.h"

namespace windfx {

namespace vdbp = openvdb::points;

void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

namespace {

using ParticleSets = std::vector<const ParticleSet*>;

// The frame's numbering of the sets' points, taken once: a set's size() is its id column's,
// which a caller may free while the frame is written (FrameColumns).
struct FramePart {
    const ParticleSet* set;
    std::size_t end;  // one past the set's last point in the frame's numbering
};
using FrameNumbering = std::vector<FramePart>;

FrameNumbering numberingOf(const ParticleSets& sets)
{
    FrameNumbering parts;
    std::size_t end = 0;
    for (const ParticleSet* s : sets) parts.push_back({s, end += s->size()});
    return parts;
}

// Every set's points under one index, in set order, as OpenVDB's converters read them
// (value_type, size(), get(value, n, m) and, for positions, PosType and getPos): each value is
// read from the sets' columns where it is asked for, so writing gathers no copy of a column.
template <class Value, class Read>
class SetsAttribute {
public:
    using value_type = Value;
    using PosType = Value;

    SetsAttribute(const FrameNumbering& parts, Read read) : mParts(parts), mRead(std::move(read)) {}
    std::size_t size() const { return mParts.empty() ? 0 : mParts.back().end; }
    void get(Value& value, std::size_t n, openvdb::Index = 0) const
    {
        std::size_t k = 0, begin = 0;
        while (k + 1 < mParts.size() && n >= mParts[k].end) begin = mParts[k++].end;
        value = mRead(*mParts[k].set, n - begin);
    }
    void getPos(std::size_t n, Value& xyz) const { get(xyz, n); }

private:
    const FrameNumbering& mParts;
    Read mRead;
};

template <class Value, class Read>
SetsAttribute<Value, Read> setsAttribute(const FrameNumbering& parts, Read read)
{
    return SetsAttribute<Value, Read>(parts, std::move(read));
}

openvdb::Vec3f vdbVec(const Vec3f& v) { return openvdb::Vec3f(v.x, v.y, v.z); }

// P in the written frame (a permutation and a sign change: exact in float).
auto positionsOf(const FrameNumbering& sets, UpAxis axis)
{
    return setsAttribute<openvdb::Vec3f>(sets, [axis](const ParticleSet& s, std::size_t i) {
        return vdbVec(toUpAxis(axis, Vec3f{s.px[i], s.py[i], s.pz[i]}));
    });
}

template <class Codec, class Values>
void addAttribute(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                  const Values& values)
{
    vdbp::appendAttribute<typename Values::value_type, Codec>(grid.tree(), name);
    vdbp::populateAttribute(grid.tree(), index.tree(), name, values);
}

// TruncateCodec stores IEEE half, rounded to nearest even by Imath's conversion.
template <class Values>
void addFloatOrHalf(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                    const Values& values, bool half)
{
    if (half) {
        addAttribute<vdbp::TruncateCodec>(grid, index, name, values);
    } else {
        addAttribute<vdbp::NullCodec>(grid, index, name, values);
    }
}

// FixedPointCodec<_, UnitRange> stores c ∈ [0, 1] as ⌊c·(2ᵇ − 1)⌋ and clamps outside it: a
// truncation. Clamping first (NaN to 0) and adding half a step makes that floor round to nearest,
// so the error is ≤ 1/(2·(2ᵇ − 1)) and unbiased rather than < 1/(2ᵇ − 1) and always downwards.
float unitRangeRounded(float c, float halfStep) { return (c > 0.0f ? (c < 1.0f ? c : 1.0f) : 0.0f) + halfStep; }

void addColours(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const FrameNumbering& sets,
                ColorCodec codec)
{
    const float halfStep = codec == ColorCodec::Unit8 ? 0.5f / 255.0f : 0.5f / 65535.0f;
    const auto exact = setsAttribute<openvdb::Vec3f>(
        sets, [](const ParticleSet& s, std::size_t i) { return openvdb::Vec3f(s.cr[i], s.cg[i], s.cb[i]); });
    const auto rounded = setsAttribute<openvdb::Vec3f>(sets, [halfStep](const ParticleSet& s, std::size_t i) {
        return openvdb::Vec3f(unitRangeRounded(s.cr[i], halfStep), unitRangeRounded(s.cg[i], halfStep),
                              unitRangeRounded(s.cb[i], halfStep));
    });
    switch (codec) {
        case ColorCodec::Float:
        case ColorCodec::Half:
            addFloatOrHalf(grid, index, "Cd", exact, codec == ColorCodec::Half);
            return;
        case ColorCodec::Unit8:
            addAttribute<vdbp::FixedPointCodec</*OneByte=*/true, vdbp::UnitRange>>(grid, index, "Cd", rounded);
            return;
        case ColorCodec::Unit16:
            addAttribute<vdbp::FixedPointCodec</*OneByte=*/false, vdbp::UnitRange>>(grid, index, "Cd", rounded);
            return;
    }
}

// The written positions as OpenVDB's converters read them (the PointIndexGrid's `PosType`, the
// point-data converter's `value_type`), each moved by `shift` metres along every axis. Double, so
// the sub-step move is not lost to the rounding of a float coordinate far from the origin.
template <class Positions>
class ShiftedPositions {
public:
    using PosType = openvdb::Vec3d;
    using value_type = openvdb::Vec3d;

    ShiftedPositions(const Positions& positions, double shift) : mPositions(positions), mShift(shift) {}
    std::size_t size() const { return mPositions.size(); }
    void getPos(std::size_t n, openvdb::Vec3d& xyz) const
    {
        openvdb::Vec3f p;
        mPositions.getPos(n, p);
        xyz = openvdb::Vec3d(p) + mShift;
    }

private:
    const Positions& mPositions;
    double mShift;
};

// FixedPointCodec<_, PositionRange> stores s = offset + ½ ∈ [0, 1] (the offset from the voxel
// centre in voxels) as ⌊s·(2ᵇ − 1)⌋: a truncation. Moving every position up by half a step,
// ½ voxel/(2ᵇ − 1), before OpenVDB assigns voxels makes that floor round to nearest: the error is
// ≤ voxel/(2·(2ᵇ − 1)) per axis and unbiased, not < voxel/(2ᵇ − 1) towards each voxel's lower
// corner. A point moved across a voxel face lands at the new voxel's −½, the same nearest level.
double roundingShift(PositionCodec codec, double voxelSize)
{
    switch (codec) {
        case PositionCodec::Fixed16:
            return 0.5 * voxelSize / 65535.0;
        case PositionCodec::Fixed8:
            return 0.5 * voxelSize / 255.0;
        case PositionCodec::Float:
            return 0.0;
    }
    return 0.0;
}

template <class Positions>
vdbp::PointDataGrid::Ptr createPositionGrid(PositionCodec codec, const openvdb::tools::PointIndexGrid& index,
                                            const Positions& positions, const openvdb::math::Transform& xform)
{
    switch (codec) {
        case PositionCodec::Fixed16:
            return vdbp::createPointDataGrid<vdbp::FixedPointCodec</*OneByte=*/false>, vdbp::PointDataGrid>(
                index, positions, xform);
        case PositionCodec::Fixed8:
            return vdbp::createPointDataGrid<vdbp::FixedPointCodec</*OneByte=*/true>, vdbp::PointDataGrid>(
                index, positions, xform);
        case PositionCodec::Float:
            break;
    }
    return vdbp::createPointDataGrid<vdbp::NullCodec, vdbp::PointDataGrid>(index, positions, xform);
}

// vdb_print lists grid metadata but not point attributes: record them, with the point count,
// as grid metadata so `vdb_print -l` shows what the grid holds.
void describeAttributesInMetadata(vdbp::PointDataGrid& grid, std::size_t count)
{
    std::string attributes;
    if (auto leaf = grid.tree().cbeginLeaf()) {
        const vdbp::AttributeSet::Descriptor& descriptor = leaf->attributeSet().descriptor();
        std::vector<std::string> byPosition(descriptor.size());
        for (const auto& [name, pos] : descriptor.map()) byPosition[pos] = name + ":" + descriptor.type(pos).first;
        for (const std::string& a : byPosition) attributes += (attributes.empty() ? "" : " ") + a;
    } else {
        attributes = "P:vec3s v:vec3s id:int64 age:float life:float pscale:float Cd:vec3s";
    }
    grid.insertMeta("point_attributes", openvdb::StringMetadata(attributes));
    grid.insertMeta("point_count", openvdb::Int64Metadata(static_cast<std::int64_t>(count)));
}

std::string systemError() { return std::strerror(errno); }

}  // namespace

namespace {

// Membership is given in the order the points were handed to OpenVDB: set by set.
void addGroups(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const FrameNumbering& parts,
               const FrameGroups& groups)
{
    const std::size_t n = parts.empty() ? 0 : parts.back().end;
    std::string names;
    auto add = [&](const std::string& name, const std::vector<short>& membership) {
        vdbp::appendGroup(grid.tree(), name);
        vdbp::setGroup(grid.tree(), index.tree(), membership, name);
        names += (names.empty() ? "" : " ") + name;
    };
    std::vector<short> membership(n);
    std::size_t first = 0;
    for (std::size_t s = 0; s < parts.size() && s < groups.setNames.size(); ++s) {
        std::fill(membership.begin(), membership.end(), short(0));
        std::fill(membership.begin() + first, membership.begin() + parts[s].end, short(1));
        add(groups.setNames[s], membership);
        first = parts[s].end;
    }
    for (std::size_t e = 0; e < groups.emitterNames.size(); ++e) {
        std::size_t at = 0;
        for (const FramePart& part : parts)
            for (std::uint16_t owner : part.set->emitter) membership[at++] = owner == e ? 1 : 0;
        add(groups.emitterNames[e], membership);
    }
    grid.insertMeta("point_groups", openvdb::StringMetadata(names));  // for vdb_print -l, as point_attributes
}

// OpenVDB's computeVoxelSize builds point-index grids over every point several times: a third of
// a frame's write at 10⁶ points. Points per voxel scale with the density, so every k-th point of
// a frame (k = n / 2¹⁵) at voxel size v has the frame's count at v / ∛k: the choice from
// ~32 768 points, scaled, stays within 4 % of the full one on a plume (vdb_cache_test) and is
// deterministic (the same points are taken whatever the threads).
constexpr std::size_t kVoxelSizeSample = 1 << 15;

template <class Positions>
double voxelSizeFor(const Positions& positions, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    if (positions.size() < 2) return 1.0;
    const auto perVoxel = static_cast<std::uint32_t>(std::max(1.0, options.pointsPerVoxel));
    const std::size_t stride = std::max<std::size_t>(1, positions.size() / kVoxelSizeSample);
    std::vector<openvdb::Vec3f> sample;
    sample.reserve(positions.size() / stride + 1);
    for (std::size_t i = 0; i < positions.size(); i += stride) positions.getPos(i, sample.emplace_back());
    if (stride < 2) {
        return static_cast<double>(
            vdbp::computeVoxelSize(vdbp::PointAttributeVector<openvdb::Vec3f>(sample), perVoxel));
    }
    const double sampled = vdbp::computeVoxelSize(vdbp::PointAttributeVector<openvdb::Vec3f>(sample), perVoxel);
    return sampled / std::cbrt(static_cast<double>(positions.size()) / static_cast<double>(sample.size()));
}

}  // namespace

double chooseVoxelSize(const ParticleSet& particles, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const FrameNumbering parts = numberingOf({&particles});
    return voxelSizeFor(positionsOf(parts, options.upAxis), options);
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
    const UpAxis axis = options.upAxis;
    auto done = [&](FrameColumns columns) {
        if (written) written(columns);
    };
    const FrameNumbering parts = numberingOf(sets);
    const auto positions = positionsOf(parts, axis);
    const double voxelSize = voxelSizeFor(positions, options);
    const openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    const ShiftedPositions shifted(positions, roundingShift(options.positionCodec, voxelSize));
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(shifted, *transform);
    auto grid = createPositionGrid(options.positionCodec, *index, shifted, *transform);
    grid->setName("points");
    done(FrameColumns::Positions);

    const bool halfVectors = options.velocityCodec == VectorCodec::Half;
    const bool halfScalars = options.scalarCodec == ScalarCodec::Half;
    addFloatOrHalf(*grid, *index, "v",
                   setsAttribute<openvdb::Vec3f>(parts,
                                                 [axis](const ParticleSet& s, std::size_t i) {
                                                     return vdbVec(toUpAxis(axis, Vec3f{s.vx[i], s.vy[i], s.vz[i]}));
                                                 }),
                   halfVectors);
    done(FrameColumns::Velocities);
    addAttribute<vdbp::NullCodec>(
        *grid, *index, "id",
        setsAttribute<std::int64_t>(parts, [](const ParticleSet& s, std::size_t i) { return s.id[i]; }));
    done(FrameColumns::Ids);
    auto floats = [&](const char* name, std::vector<float> ParticleSet::*column) {
        addFloatOrHalf(
            *grid, *index, name,
            setsAttribute<float>(parts, [column](const ParticleSet& s, std::size_t i) { return (s.*column)[i]; }),
            halfScalars);
    };
    floats("age", &ParticleSet::age);
    floats("life", &ParticleSet::life);
    floats("pscale", &ParticleSet::pscale);
    done(FrameColumns::Scalars);
    addColours(*grid, *index, parts, options.colorCodec);
    done(FrameColumns::Colours);
    if (std::any_of(sets.begin(), sets.end(), [](const ParticleSet* s) { return s->tracksRotation(); })) {
        // The orientation of every set that turns, in the written frame. The others get the
        // engine's identity turned the same way, so every point's orient means one thing: its body
        // frame in the written frame, with an unturned body's z (a leaf's normal) pointing up.
        const Quatf still = toUpAxis(axis, Quatf{});
        // OpenVDB 10 registers no codec for quats but the null one.
        addAttribute<vdbp::NullCodec>(
            *grid, *index, "orient",
            setsAttribute<openvdb::math::Quat<float>>(parts, [axis, still](const ParticleSet& s, std::size_t i) {
                const Quatf q = s.tracksRotation() ? toUpAxis(axis, Quatf{s.qw[i], s.qx[i], s.qy[i], s.qz[i]}) : still;
                return openvdb::math::Quat<float>(q.x, q.y, q.z, q.w);
            }));
        addFloatOrHalf(*grid, *index, "w",
                       setsAttribute<openvdb::Vec3f>(
                           parts,
                           [axis](const ParticleSet& s, std::size_t i) {
                               return s.tracksRotation() ? vdbVec(toUpAxis(axis, Vec3f{s.wx[i], s.wy[i], s.wz[i]}))
                                                         : openvdb::Vec3f(0.0f);
                           }),
                       halfVectors);
    }
    done(FrameColumns::Rotations);
    describeAttributesInMetadata(*grid, positions.size());
    if (groups) addGroups(*grid, *index, parts, *groups);
    done(FrameColumns::Emitters);

    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, axis));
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
            release(p.px, p.py, p.pz);
            return;
        case FrameColumns::Velocities:
            release(p.vx, p.vy, p.vz, p.drift);
            return;
        case FrameColumns::Ids:
            release(p.id);
            return;
        case FrameColumns::Scalars:
            release(p.age, p.life, p.pscale);
            return;
        case FrameColumns::Colours:
            release(p.cr, p.cg, p.cb);
            return;
        case FrameColumns::Rotations:
            release(p.qw, p.qx, p.qy, p.qz, p.wx, p.wy, p.wz);
            return;
        case FrameColumns::Emitters:
            release(p.emitter);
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

CacheFileInfo inspectCacheFile(const std::filesystem::path& path)
{
    initializeOpenVdb();
    std::error_code ec;
    if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path.string() + ": no such file");
    CacheFileInfo info;
    info.path = path.string();
    info.bytes = std::filesystem::file_size(path, ec);
    checkVdbFileIsWhole(path);
    try {
        openvdb::io::File file(path.string());
        file.open(/*delayLoad=*/false);
        const openvdb::MetaMap::Ptr meta = file.getMetadata();
        for (auto it = meta->beginMeta(); it != meta->endMeta(); ++it) {
            info.metadata.push_back({it->first, it->second->typeName(), it->second->str()});
        }
        const openvdb::GridPtrVecPtr grids = file.getGrids();
        file.close();
        for (const openvdb::GridBase::Ptr& base : *grids) {
            GridInfo g;
            g.name = base->getName();
            g.type = base->isType<vdbp::PointDataGrid>() ? "PointDataGrid" : base->valueType() + " grid";
            g.voxelSize = base->voxelSize()[0];
            if (auto points = openvdb::gridPtrCast<vdbp::PointDataGrid>(base)) {
                auto leaf = points->tree().cbeginLeaf();
                if (leaf) {
                    const vdbp::AttributeSet::Descriptor& descriptor = leaf->attributeSet().descriptor();
                    for (const auto& [name, pos] : descriptor.map()) {
                        const openvdb::NamePair& type = descriptor.type(pos);
                        g.attributes.push_back({name, type.first, type.second});
                    }
                    std::sort(g.attributes.begin(), g.attributes.end(),
                              [&](const AttributeInfo& a, const AttributeInfo& b) {
                                  return descriptor.find(a.name) < descriptor.find(b.name);
                              });
                    for (const auto& [name, offset] : descriptor.groupMap()) g.groups.push_back(name);
                }
                const openvdb::math::Transform& xform = points->transform();
                for (auto l = points->tree().cbeginLeaf(); l; ++l) {
                    const vdbp::AttributeHandle<openvdb::Vec3f> handle(l->constAttributeArray("P"));
                    for (auto idx = l->beginIndexOn(); idx; ++idx) {
                        const openvdb::Vec3d world =
                            xform.indexToWorld(idx.getCoord().asVec3d() + openvdb::Vec3d(handle.get(*idx)));
                        for (int a = 0; a < 3; ++a) {
                            if (!g.hasBounds || world[a] < g.boundsMin[a]) g.boundsMin[a] = world[a];
                            if (!g.hasBounds || world[a] > g.boundsMax[a]) g.boundsMax[a] = world[a];
                        }
                        g.hasBounds = true;
                        ++g.pointCount;
                    }
                }
            }
            info.grids.push_back(std::move(g));
        }
    } catch (const openvdb::Exception& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    } catch (const std::ios_base::failure& e) {
        throw InputError(path.string() + ": not a readable VDB file: " + e.what());
    }
    return info;
}

}  // namespace windfx
