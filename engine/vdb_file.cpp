#include "engine/vdb_file.h"

#include <string>

#include "core/version.h"

namespace windfx {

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
    return meta;
}

}  // namespace windfx
