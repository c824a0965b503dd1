# windfx_core: what every folder shares — errors, the small vector type, the parallel-loop
# idiom, the allocator of long-lived arrays, the validating preset-table reader, keyframed rigid
# motion, files written atomically and .vdb files checked before OpenVDB reads them. It depends on nothing of ours.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.h @ONLY)

add_library(windfx_core STATIC
  atomic_file.cpp
  file_write_buffer.cpp
  vdb_file_check.cpp
  preset_table.cpp
  motion_track.cpp
  frame_pattern.cpp
  simd_dispatch.cpp
  parallel.cpp
  mapped_allocator.cpp
)
target_include_directories(windfx_core PUBLIC ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Blosc (Debian's libblosc-dev, which OpenVDB itself uses) decodes a point leaf's voxel offsets
# while vdb_file_check.cpp walks a file before OpenVDB reads it.
find_library(WINDFX_BLOSC_LIBRARY blosc REQUIRED)
find_path(WINDFX_BLOSC_INCLUDE blosc.h REQUIRED)
target_include_directories(windfx_core PRIVATE ${WINDFX_BLOSC_INCLUDE})
target_link_libraries(windfx_core PUBLIC windfx_warnings tomlplusplus::tomlplusplus TBB::tbb PRIVATE ${WINDFX_BLOSC_LIBRARY})
