# windfx_cache: frames on disk. The frame contract (options, codecs, metadata, groups), point grids
# written and read, their files written atomically and checked before OpenVDB reads them, cache
# folders checked, resume state files, shard parts and their merge, density and wind grids.
add_library(windfx_cache STATIC
  cache_check.cpp
  cache_codecs.cpp
  cache_sequence.cpp
  converted_point_grid.cpp
  density_grid.cpp
  file_inspection.cpp
  frame_layout_reader.cpp
  frame_path.cpp
  frame_reader.cpp
  frame_writer.cpp
  attribute_pages.cpp
  point_layout.cpp
  shard_parts.cpp
  state_file.cpp
  streamed_point_grid.cpp
  vdb_file.cpp
  wind_grid.cpp
)
# OpenVDB 10's points/PointRasterizeFrustum.h pulls in tools/GridTransformer.h, whose reduction
# bodies take a non-const range and so fail oneTBB's C++20 parallel_reduce constraints; switch
# the constraint checks (not the code TBB runs) off in the one file that includes it.
set_source_files_properties(density_grid.cpp PROPERTIES COMPILE_DEFINITIONS __TBB_USE_CONSTRAINTS=0)
# Blosc compresses the point attributes' pages on every thread (attribute_pages.cpp) and
# decompresses them so when a frame is read (frame_layout_reader.cpp).
target_include_directories(windfx_cache PRIVATE ${WINDFX_BLOSC_INCLUDE})
target_link_libraries(windfx_cache PUBLIC windfx_sim TBB::tbb PRIVATE OpenVDB::openvdb ${WINDFX_BLOSC_LIBRARY})
