# windfx_engine: particles, kinds, integration, the simulation loop, scenes from presets and
# the VDB cache. The `windfx` executable (cli/) is a thin layer over it.
file(GLOB WINDFX_PRESET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/presets/*.toml)
set(WINDFX_PRESETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_presets_data.cpp)
add_custom_command(
  OUTPUT ${WINDFX_PRESETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${WINDFX_PRESETS_CPP} "-DPRESETS=${WINDFX_PRESET_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${WINDFX_PRESET_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding built-in presets"
  VERBATIM)

add_library(windfx_engine STATIC
  atomic_file.cpp
  background_writer.cpp
  builtin_presets.cpp
  cache_check.cpp
  cache_codecs.cpp
  cache_sequence.cpp
  collisions.cpp
  converted_point_grid.cpp
  density_grid.cpp
  dust_kind.cpp
  ${WINDFX_PRESETS_CPP}
  frame_outputs.cpp
  frame_path.cpp
  frame_points.cpp
  leaf_kind.cpp
  particle_set.cpp
  png_image.cpp
  point_layout.cpp
  point_preview.cpp
  preview_camera.cpp
  preview_points.cpp
  rgb_png.cpp
  scene.cpp
  first_order_scheme.cpp
  forces.cpp
  scheme_measurement.cpp
  second_order_keys.cpp
  second_order_scheme.cpp
  shard_parts.cpp
  simulation.cpp
  smoke_kind.cpp
  state_file.cpp
  streamed_point_grid.cpp
  time_stepper.cpp
  vdb_cache.cpp
  vdb_file.cpp
  vdb_file_check.cpp
  wind_grid.cpp
  wind_slice.cpp
)
# OpenVDB 10's points/PointRasterizeFrustum.h pulls in tools/GridTransformer.h, whose reduction
# bodies take a non-const range and so fail oneTBB's C++20 parallel_reduce constraints; switch
# the constraint checks (not the code TBB runs) off in the one file that includes it.
set_source_files_properties(density_grid.cpp PROPERTIES COMPILE_DEFINITIONS __TBB_USE_CONSTRAINTS=0)
target_link_libraries(windfx_engine PUBLIC windfx_fields windfx_emitters TBB::tbb PRIVATE OpenVDB::openvdb PNG::PNG)

add_executable(windfx
  cli/main.cpp
  cli/run_command.cpp
  cli/merge_command.cpp
  cli/mpi_ranks.cpp
  cli/presets_command.cpp
  cli/inspect_command.cpp
  cli/verify_command.cpp
  cli/field_command.cpp
  cli/schemes_command.cpp
  cli/preview_command.cpp
  cli/progress.cpp
  cli/stop_signals.cpp
)
target_link_libraries(windfx PRIVATE windfx_engine CLI11::CLI11)
if(WINDFX_WITH_MPI)
  target_link_libraries(windfx PRIVATE MPI::MPI_CXX)
  target_compile_definitions(windfx PRIVATE WINDFX_WITH_MPI=1)
endif()
set_target_properties(windfx PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
