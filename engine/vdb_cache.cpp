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
#include <cstring>
#include <mutex>

#include "core/errors.h"
#include "engine/vdb_file.h"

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

// One Vec3 array from three columns of every set, in set order.
std::vector<openvdb::Vec3f> gatherVec3(const ParticleSets& sets, std::vector<float> ParticleSet::*x,
                                       std::vector<float> ParticleSet::*y, std::vector<float> ParticleSet::*z)
{
    std::vector<openvdb::Vec3f> out(totalSize(sets));
    std::size_t at = 0;
    for (const ParticleSet* s : sets) {
        const std::vector<float>&xs = s->*x, &ys = s->*y, &zs = s->*z;
        for (std::size_t i = 0; i < xs.size(); ++i) out[at++] = openvdb::Vec3f(xs[i], ys[i], zs[i]);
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

// The orientation columns of every set that turns; identity and no spin for the others, so the
// attribute covers every point.
std::vector<openvdb::math::Quat<float>> gatherOrientations(const ParticleSets& sets)
{
    std::vector<openvdb::math::Quat<float>> out;
    out.reserve(totalSize(sets));
    for (const ParticleSet* s : sets) {
        for (std::size_t i = 0; i < s->size(); ++i) {
            out.push_back(s->tracksRotation() ? openvdb::math::Quat<float>(s->qx[i], s->qy[i], s->qz[i], s->qw[i])
                                              : openvdb::math::Quat<float>(0.0f, 0.0f, 0.0f, 1.0f));
        }
    }
    return out;
}

std::vector<openvdb::Vec3f> gatherAngularVelocities(const ParticleSets& sets)
{
    std::vector<openvdb::Vec3f> out;
    out.reserve(totalSize(sets));
    for (const ParticleSet* s : sets) {
        for (std::size_t i = 0; i < s->size(); ++i)
            out.push_back(s->tracksRotation() ? openvdb::Vec3f(s->wx[i], s->wy[i], s->wz[i]) : openvdb::Vec3f(0.0f));
    }
    return out;
}

template <class T>
void addAttribute(vdbp::PointDataGrid& grid, const openvdb::tools::PointIndexGrid& index, const std::string& name,
                  const std::vector<T>& values)
{
    vdbp::appendAttribute<T>(grid.tree(), name);
    vdbp::populateAttribute(grid.tree(), index.tree(), name, vdbp::PointAttributeVector<T>(values));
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

// Forces the file's data to disk so the rename below never exposes a file the kernel has
// not written yet (the usual write-fsync-rename sequence).
void syncPath(const std::filesystem::path& path, bool directory)
{
    const int fd = ::open(path.c_str(), directory ? O_RDONLY | O_DIRECTORY : O_RDONLY);
    if (fd < 0) throw RuntimeError(path.string() + ": cannot open to sync: " + systemError());
    const int rc = ::fsync(fd);
    const std::string error = rc != 0 ? systemError() : "";
    ::close(fd);
    if (rc != 0 && !directory) throw RuntimeError(path.string() + ": write failed: " + error);
}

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

double voxelSizeFor(const vdbp::PointAttributeVector<openvdb::Vec3f>& positions, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    if (positions.size() < 2) return 1.0;
    const auto perVoxel = static_cast<std::uint32_t>(std::max(1.0, options.pointsPerVoxel));
    return static_cast<double>(vdbp::computeVoxelSize(positions, perVoxel));
}

}  // namespace

double chooseVoxelSize(const ParticleSet& particles, const CacheOptions& options)
{
    if (options.voxelSize > 0.0) return options.voxelSize;
    const std::vector<openvdb::Vec3f> positions =
        gatherVec3({&particles}, &ParticleSet::px, &ParticleSet::py, &ParticleSet::pz);
    return voxelSizeFor(vdbp::PointAttributeVector<openvdb::Vec3f>(positions), options);
}

std::filesystem::path temporaryFramePath(const std::filesystem::path& path)
{
    return path.parent_path() / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()));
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
    const std::vector<openvdb::Vec3f> positions =
        gatherVec3(sets, &ParticleSet::px, &ParticleSet::py, &ParticleSet::pz);
    const vdbp::PointAttributeVector<openvdb::Vec3f> positionWrapper(positions);
    const double voxelSize = voxelSizeFor(positionWrapper, options);
    const openvdb::math::Transform::Ptr transform = openvdb::math::Transform::createLinearTransform(voxelSize);
    const auto index =
        openvdb::tools::createPointIndexGrid<openvdb::tools::PointIndexGrid>(positionWrapper, *transform);
    // 16-bit fixed point positions relative to the voxel centre: error ≤ voxel size / 2¹⁶.
    auto grid = vdbp::createPointDataGrid<vdbp::FixedPointCodec</*OneByte=*/false>, vdbp::PointDataGrid>(
        *index, positionWrapper, *transform);
    grid->setName("points");

    addAttribute(*grid, *index, "v", gatherVec3(sets, &ParticleSet::vx, &ParticleSet::vy, &ParticleSet::vz));
    std::vector<std::int64_t> ids;
    std::vector<float> floats;
    addAttribute(*grid, *index, "id", gatherColumn(sets, &ParticleSet::id, ids));
    addAttribute(*grid, *index, "age", gatherColumn(sets, &ParticleSet::age, floats));
    addAttribute(*grid, *index, "life", gatherColumn(sets, &ParticleSet::life, floats));
    addAttribute(*grid, *index, "pscale", gatherColumn(sets, &ParticleSet::pscale, floats));
    addAttribute(*grid, *index, "Cd", gatherVec3(sets, &ParticleSet::cr, &ParticleSet::cg, &ParticleSet::cb));
    if (std::any_of(sets.begin(), sets.end(), [](const ParticleSet* s) { return s->tracksRotation(); })) {
        addAttribute(*grid, *index, "orient", gatherOrientations(sets));
        addAttribute(*grid, *index, "w", gatherAngularVelocities(sets));
    }
    describeAttributesInMetadata(*grid, positions.size());
    if (groups) addGroups(*grid, *index, sets, *groups);

    // The points are still written in the engine's z-up frame whatever options.upAxis says, so
    // the metadata says z until this writer turns P, v, orient and w too.
    writeVdbFileAtomically(path, openvdb::GridCPtrVec{grid}, frameFileMetadata(metadata, UpAxis::Z));
}

void writeVdbFileAtomically(const std::filesystem::path& path, const openvdb::GridCPtrVec& grids,
                            const openvdb::MetaMap& metadata)
{
    initializeOpenVdb();
    // A pattern may put the frame number in a folder name (shot/####/smoke.vdb): make the folder.
    if (!path.parent_path().empty()) {
        std::error_code ec;
        std::filesystem::create_directories(path.parent_path(), ec);
        if (ec) throw RuntimeError(path.parent_path().string() + ": cannot create the folder: " + ec.message());
    }
    const std::filesystem::path temporary = temporaryFramePath(path);
    try {
        openvdb::io::File file(temporary.string());
        file.setCompression(openvdb::io::COMPRESS_BLOSC);
        file.write(grids, metadata);
        file.close();
        syncPath(temporary, false);
    } catch (const std::exception& e) {
        std::error_code ignored;
        std::filesystem::remove(temporary, ignored);
        throw RuntimeError(path.string() + ": cannot write: " + e.what());
    }
    std::error_code ec;
    std::filesystem::rename(temporary, path, ec);
    if (ec) {
        std::filesystem::remove(temporary, ec);
        throw RuntimeError(path.string() + ": cannot rename the finished file into place: " + ec.message());
    }
    syncPath(path.parent_path().empty() ? std::filesystem::path(".") : path.parent_path(), true);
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
