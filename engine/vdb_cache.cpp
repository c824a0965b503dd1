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

std::size_t totalSize(const ParticleSets& sets)
{
    std::size_t n = 0;
    for (const ParticleSet* s : sets) n += s->size();
    return n;
}

using Column = std::vector<float> ParticleSet::*;

// One Vec3 array from three columns of every set, in set order, turned into the written frame
// (a permutation and a sign change: exact in float).
std::vector<openvdb::Vec3f> gatherVec3(const ParticleSets& sets, Column x, Column y, Column z, UpAxis axis = UpAxis::Z)
{
    std::vector<openvdb::Vec3f> out(totalSize(sets));
    std::size_t at = 0;
    for (const ParticleSet* s : sets) {
        const std::vector<float>&xs = s->*x, &ys = s->*y, &zs = s->*z;
        for (std::size_t i = 0; i < xs.size(); ++i) {
            const Vec3f r = toUpAxis(axis, Vec3f{xs[i], ys[i], zs[i]});
            out[at++] = openvdb::Vec3f(r.x, r.y, r.z);
        }
    }
    return out;
}

// One column of every set: the set's own vector when there is one set, else a concatenation.
template <class T>
const std::vector<T>& gatherColumn(const ParticleSets& sets, std::vector<T> ParticleSet::*column,
                                   std::vector<T>& storage)
{
    if (sets.size() == 1) return sets[0]->*column;
    storage.clear();
    storage.reserve(totalSize(sets));
    for (const ParticleSet* s : sets) storage.insert(storage.end(), (s->*column).begin(), (s->*column).end());
    return storage;
}

// The orientation columns of every set that turns, in the written frame. The others get the
// engine's identity turned the same way, so every point's orient means one thing: its body frame
// in the written frame, with an unturned body's z (a leaf's normal) pointing up.
std::vector<openvdb::math::Quat<float>> gatherOrientations(const ParticleSets& sets, UpAxis axis)
{
    std::vector<openvdb::math::Quat<float>> out;
    out.reserve(totalSize(sets));
    const Quatf still = toUpAxis(axis, Quatf{});
    for (const ParticleSet* s : sets) {
        if (!s->tracksRotation()) {
            out.insert(out.end(), s->size(), openvdb::math::Quat<float>(still.x, still.y, still.z, still.w));
            continue;
        }
        for (std::size_t i = 0; i < s->size(); ++i) {
            const Quatf q = toUpAxis(axis, Quatf{s->qw[i], s->qx[i], s->qy[i], s->qz[i]});
            out.emplace_back(q.x, q.y, q.z, q.w);
        }
    }
    return out;
}

std::vector<openvdb::Vec3f> gatherAngularVelocities(const ParticleSets& sets, UpAxis axis)
{
    std::vector<openvdb::Vec3f> out;
    out.reserve(totalSize(sets));
    for (const ParticleSet* s : sets) {
        if (!s->tracksRotation()) {
            out.insert(out.end(), s->size(), openvdb::Vec3f(0.0f));
            continue;
        }
        for (std::size_t i = 0; i < s->size(); ++i) {
            const Vec3f w = toUpAxis(axis, Vec3f{s->wx[i], s->wy[i], s->wz[i]});
            out.emplace_back(w.x, w.y, w.z);
        }
    }
    return out;
}

template <class Codec, class T>
void addAttribute(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                  const std::vector<T>& values)
{
    vdbp::appendAttribute<T, Codec>(grid.tree(), name);
    vdbp::populateAttribute(grid.tree(), index.tree(), name, vdbp::PointAttributeVector<T>(values));
}

// TruncateCodec stores IEEE half, rounded to nearest even by Imath's conversion.
template <class T>
void addFloatOrHalf(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                    const std::vector<T>& values, bool half)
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
void prepareUnitRange(std::vector<openvdb::Vec3f>& colours, float steps)
{
    const float halfStep = 0.5f / steps;
    for (openvdb::Vec3f& c : colours) {
        for (int a = 0; a < 3; ++a) c[a] = (c[a] > 0.0f ? (c[a] < 1.0f ? c[a] : 1.0f) : 0.0f) + halfStep;
    }
}

void addColours(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index,
                std::vector<openvdb::Vec3f> colours, ColorCodec codec)
{
    switch (codec) {
        case ColorCodec::Float:
        case ColorCodec::Half:
            addFloatOrHalf(grid, index, "Cd", colours, codec == ColorCodec::Half);
            return;
        case ColorCodec::Unit8:
            prepareUnitRange(colours, 255.0f);
            addAttribute<vdbp::FixedPointCodec</*OneByte=*/true, vdbp::UnitRange>>(grid, index, "Cd", colours);
            return;
        case ColorCodec::Unit16:
            prepareUnitRange(colours, 65535.0f);
            addAttribute<vdbp::FixedPointCodec</*OneByte=*/false, vdbp::UnitRange>>(grid, index, "Cd", colours);
            return;
    }
}

// The written positions as OpenVDB's converters read them (the PointIndexGrid's `PosType`, the
// point-data converter's `value_type`), each moved by `shift` metres along every axis. Double, so
// the sub-step move is not lost to the rounding of a float coordinate far from the origin.
class ShiftedPositions {
public:
    using PosType = openvdb::Vec3d;
    using value_type = openvdb::Vec3d;

    ShiftedPositions(const std::vector<openvdb::Vec3f>& positions, double shift) : mPositions(positions), mShift(shift)
    {
    }
    std::size_t size() const { return mPositions.size(); }
    void getPos(std::size_t n, openvdb::Vec3d& xyz) const { xyz = openvdb::Vec3d(mPositions[n]) + mShift; }

private:
    const std::vector<openvdb::Vec3f>& mPositions;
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

vdbp::PointDataGrid::Ptr createPositionGrid(PositionCodec codec, const openvdb::tools::PointIndexGrid& index,
                                            const ShiftedPositions& positions, const openvdb::math::Transform& xform)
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
void addGroups(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const ParticleSets& sets,
               const FrameGroups& groups)
{
    const std::size_t n = totalSize(sets);
    std::string names;
    auto add = [&](const std::string& name, const std::vector<short>& membership) {
        vdbp::appendGroup(grid.tree(), name);
        vdbp::setGroup(grid.tree(), index.tree(), membership, name);
        names += (names.empty() ? "" : " ") + name;
    };
    std::vector<short> membership(n);
    std::size_t first = 0;
    for (std::size_t s = 0; s < sets.size() && s < groups.setNames.size(); ++s) {
        std::fill(membership.begin(), membership.end(), short(0));
        std::fill(membership.begin() + first, membership.begin() + first + sets[s]->size(), short(1));
        add(groups.setNames[s], membership);
        first += sets[s]->size();
    }
    for (std::size_t e = 0; e < groups.emitterNames.size(); ++e) {
        std::size_t at = 0;
        for (const ParticleSet* set : sets)
            for (std::uint16_t owner : set->emitter) membership[at++] = owner == e ? 1 : 0;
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

double voxelSizeFor(const std::vector<openvdb::Vec3f>& positions, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    if (positions.size() < 2) return 1.0;
    const auto perVoxel = static_cast<std::uint32_t>(std::max(1.0, options.pointsPerVoxel));
    const std::size_t stride = positions.size() / kVoxelSizeSample;
    if (stride < 2) {
        return static_cast<double>(
            vdbp::computeVoxelSize(vdbp::PointAttributeVector<openvdb::Vec3f>(positions), perVoxel));
    }
    std::vector<openvdb::Vec3f> sample;
    sample.reserve(positions.size() / stride + 1);
    for (std::size_t i = 0; i < positions.size(); i += stride) sample.push_back(positions[i]);
    const double sampled = vdbp::computeVoxelSize(vdbp::PointAttributeVector<openvdb::Vec3f>(sample), perVoxel);
    return sampled / std::cbrt(static_cast<double>(positions.size()) / static_cast<double>(sample.size()));
}

}  // namespace

double chooseVoxelSize(const ParticleSet& particles, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const std::vector<openvdb::Vec3f> positions =
        gatherVec3({&particles}, &ParticleSet::px, &ParticleSet::py, &ParticleSet::pz, options.upAxis);
    return voxelSizeFor(positions, options);
}

void writeFrame(const std::filesystem::path& path, const ParticleSet& particles, const FrameMetadata& metadata,
                const CacheOptions& options)
{
    writeFrame(path, std::vector<const ParticleSet*>{&particles}, metadata, options);
}

void writeFrame(const std::filesystem::path& path, const std::vector<const ParticleSet*>& sets,
                const FrameMetadata& metadata, const CacheOptions& options, const FrameGroups* groups)
{
    initializeOpenVdb();
    const UpAxis axis = options.upAxis;
    const std::vector<openvdb::Vec3f> positions =
        gatherVec3(sets, &ParticleSet::px, &ParticleSet::py, &ParticleSet::pz, axis);
    const double voxelSize = voxelSizeFor(positions, options);
    const openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    const ShiftedPositions shifted(positions, roundingShift(options.positionCodec, voxelSize));
    const auto index = openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(shifted, *transform);
    auto grid = createPositionGrid(options.positionCodec, *index, shifted, *transform);
    grid->setName("points");

    const bool halfVectors = options.velocityCodec == VectorCodec::Half;
    const bool halfScalars = options.scalarCodec == ScalarCodec::Half;
    addFloatOrHalf(*grid, *index, "v", gatherVec3(sets, &ParticleSet::vx, &ParticleSet::vy, &ParticleSet::vz, axis),
                   halfVectors);
    std::vector<std::int64_t> ids;
    std::vector<float> floats;
    addAttribute<vdbp::NullCodec>(*grid, *index, "id", gatherColumn(sets, &ParticleSet::id, ids));
    addFloatOrHalf(*grid, *index, "age", gatherColumn(sets, &ParticleSet::age, floats), halfScalars);
    addFloatOrHalf(*grid, *index, "life", gatherColumn(sets, &ParticleSet::life, floats), halfScalars);
    addFloatOrHalf(*grid, *index, "pscale", gatherColumn(sets, &ParticleSet::pscale, floats), halfScalars);
    addColours(*grid, *index, gatherVec3(sets, &ParticleSet::cr, &ParticleSet::cg, &ParticleSet::cb),
               options.colorCodec);
    if (std::any_of(sets.begin(), sets.end(), [](const ParticleSet* s) { return s->tracksRotation(); })) {
        // OpenVDB 10 registers no codec for quats but the null one.
        addAttribute<vdbp::NullCodec>(*grid, *index, "orient", gatherOrientations(sets, axis));
        addFloatOrHalf(*grid, *index, "w", gatherAngularVelocities(sets, axis), halfVectors);
    }
    describeAttributesInMetadata(*grid, positions.size());
    if (groups) addGroups(*grid, *index, sets, *groups);

    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, axis));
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
