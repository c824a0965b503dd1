#include "engine/cache/vdb_file.h"

#include <openvdb/io/Archive.h>

#include <mutex>
#include <string>

#include "core/atomic_file.h"
#include "core/errors.h"
#include "core/version.h"

namespace windfx {

void initializeOpenVdb()
{
    static std::once_flag once;
    std::call_once(once, [] { openvdb::initialize(); });
}

namespace {

// io::File::write opens its own std::ofstream and never checks it: on a full disk it leaves a
// truncated file and reports success. Writing the same seekable archive (byte for byte what
// io::File writes) onto our checked stream makes every failure visible.
class CheckedArchive final : public openvdb::io::Archive {
public:
    void writeTo(std::ostream& os, const openvdb::GridCPtrVec& grids, const openvdb::MetaMap& metadata) const
    {
        Archive::write(os, grids, /*seekable=*/true, metadata);
    }
};

}  // namespace

void writeVdbFileAtomically(const std::filesystem::path& path, const openvdb::GridCPtrVec& grids,
                            const openvdb::MetaMap& metadata, const std::function<void(std::ostream&)>& afterGrids)
{
    initializeOpenVdb();
    writeFileAtomically(path, [&](std::ostream& os) {
        CheckedArchive archive;
        archive.setCompression(openvdb::io::COMPRESS_BLOSC);
        try {
            archive.writeTo(os, grids, metadata);
            if (afterGrids) afterGrids(os);
        } catch (const openvdb::Exception& e) {
            throw RuntimeError(path.string() + ": cannot write: " + e.what());
        }
    });
}

openvdb::MetaMap frameFileMetadata(const FrameMetadata& metadata, UpAxis upAxis)
{
    openvdb::MetaMap meta;
    meta.insertMeta("frame", openvdb::Int64Metadata(metadata.frame));
    meta.insertMeta("time", openvdb::DoubleMetadata(metadata.time));
    meta.insertMeta("fps", openvdb::DoubleMetadata(metadata.fps));
    meta.insertMeta("seed", openvdb::Int64Metadata(static_cast<std::int64_t>(metadata.seed)));
    meta.insertMeta("preset", openvdb::StringMetadata(metadata.preset));
    meta.insertMeta("up_axis", openvdb::StringMetadata(std::string(upAxisName(upAxis))));
    meta.insertMeta("windfx_version", openvdb::StringMetadata(kEngineVersion));
    if (!metadata.substeps.empty()) meta.insertMeta("substeps", openvdb::StringMetadata(metadata.substeps));
    for (const auto& [key, value] : metadata.extra) meta.insertMeta(key, openvdb::StringMetadata(value));
    return meta;
}

}  // namespace windfx
