# One test file per header, mirroring the source tree. ctest discovers every TEST.
include(GoogleTest)

function(windfx_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

windfx_test(core_tests
  core/atomic_file_test.cpp
  core/file_write_buffer_test.cpp
  core/errors_test.cpp
  core/preset_table_test.cpp
  core/motion_track_test.cpp
  core/parallel_test.cpp
  core/mapped_allocator_test.cpp
  core/vdb_file_check_test.cpp
)
# OpenVDB writes the files the pre-read check is tested on.
target_link_libraries(core_tests PRIVATE windfx_core OpenVDB::openvdb)
windfx_test(fields_tests
  fields/field_test_support.cpp
  fields/gradient_noise_test.cpp
  fields/simd_kernels_test.cpp
  fields/uniform_flow_test.cpp
  fields/curl_noise_test.cpp
  fields/vortices_test.cpp
  fields/region_mask_test.cpp
  fields/time_window_test.cpp
  fields/obstacles_test.cpp
  fields/obstacle_sweep_test.cpp
  fields/moving_obstacle_test.cpp
  fields/level_set_sequence_test.cpp
  fields/wind_field_test.cpp
  fields/wind_properties_test.cpp
  fields/verification_test.cpp
  fields/time_smoothness_test.cpp
)
target_link_libraries(fields_tests PRIVATE windfx_fields OpenVDB::openvdb)
# The wind's tests again on the other SIMD paths (fields/simd_kernels.h): the paths this CPU
# lacks fall back to the best, so these never skip; on an AVX-512 machine they cover all three.
foreach(path avx2 portable)
  # The long solid sweep runs on the default path only (its double sampling is the same on all).
  add_test(NAME fields_tests.simd_${path}
           COMMAND fields_tests --gtest_filter=-ObstacleSweep.Solids*)
  set_tests_properties(fields_tests.simd_${path} PROPERTIES ENVIRONMENT WINDFX_SIMD=${path} TIMEOUT 600)
endforeach()
windfx_test(emitters_tests
  emitters/counter_rng_test.cpp
  emitters/emission_schedule_test.cpp
  emitters/emitter_shape_test.cpp
  emitters/emitter_test.cpp
  emitters/level_set_shape_test.cpp
  emitters/particle_appearance_test.cpp
)
target_link_libraries(emitters_tests PRIVATE windfx_emitters OpenVDB::openvdb)
# One test program per room of engine/, linking only that room (and what it links), so a test
# cannot lean on a room above the one it tests.
windfx_test(schemes_tests
  engine/sim/schemes/scheme_measurement_test.cpp
  engine/sim/schemes/second_order_step_test.cpp
  engine/sim/schemes/step_controller_test.cpp
  engine/sim/schemes/implicit_kernels_test.cpp
)
target_link_libraries(schemes_tests PRIVATE windfx_schemes)
windfx_test(particles_tests
  engine/sim/particles/collisions_test.cpp
  engine/sim/particles/forces_test.cpp
  engine/sim/particles/particle_set_test.cpp
  fields/field_test_support.cpp
)
# The field tests' level-set writer makes the sequences the collisions are tested against.
target_link_libraries(particles_tests PRIVATE windfx_particles windfx_scene OpenVDB::openvdb)
windfx_test(kinds_tests
  engine/sim/kinds/brownian_kernels_test.cpp
  engine/sim/kinds/dust_kind_test.cpp
  engine/sim/kinds/leaf_kind_test.cpp
  engine/sim/kinds/smoke_kind_test.cpp
)
target_link_libraries(kinds_tests PRIVATE windfx_kinds windfx_scene)
windfx_test(sim_tests
  engine/sim/reap_kernels_test.cpp
  engine/sim/simulation_test.cpp
)
target_link_libraries(sim_tests PRIVATE windfx_sim windfx_scene)
windfx_test(cache_tests
  engine/cache/cache_check_test.cpp
  engine/cache/cache_sequence_test.cpp
  engine/cache/density_grid_test.cpp
  engine/cache/frame_path_test.cpp
  engine/cache/frame_reader_test.cpp
  engine/cache/frame_writer_test.cpp
  engine/cache/point_grids_test.cpp
  engine/cache/state_file_test.cpp
  engine/cache/vdb_file_test.cpp
  engine/cache/wind_grid_test.cpp
)
target_link_libraries(cache_tests PRIVATE windfx_cache windfx_scene OpenVDB::openvdb)
windfx_test(scene_tests
  engine/scene/presets_doc_test.cpp
  engine/scene/scene_test.cpp
)
target_link_libraries(scene_tests PRIVATE windfx_scene)
target_compile_definitions(scene_tests PRIVATE
  WINDFX_PRESETS_DIR="${PROJECT_SOURCE_DIR}/examples/presets"
  WINDFX_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")
windfx_test(preview_tests
  engine/preview/frame_points_test.cpp
  engine/preview/png_image_test.cpp
  engine/preview/point_preview_test.cpp
  engine/preview/preview_camera_test.cpp
  engine/preview/preview_points_test.cpp
  engine/preview/rgb_png_test.cpp
)
target_link_libraries(preview_tests PRIVATE windfx_preview windfx_scene OpenVDB::openvdb PNG::PNG)
windfx_test(run_tests
  engine/run/background_writer_test.cpp
  engine/run/run_scene_test.cpp
)
target_link_libraries(run_tests PRIVATE windfx_run)

# The preset fuzzer's kept inputs (tests/fuzz), replayed without libFuzzer.
windfx_test(fuzz_corpus_tests
  fuzz/preset_corpus_test.cpp
  fuzz/preset_input_check.cpp
)
target_link_libraries(fuzz_corpus_tests PRIVATE windfx_scene)
target_compile_definitions(fuzz_corpus_tests PRIVATE
  WINDFX_PRESET_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/presets")

windfx_test(cli_tests
  cli/cli_test.cpp
  cli/inspect_check_test.cpp
  cli/vdb_tools_test.cpp
  cli/resume_test.cpp
  cli/shard_test.cpp
  cli/golden_outputs_test.cpp
  cli/damaged_files_test.cpp
  cli/hit_attributes_test.cpp
)
target_link_libraries(cli_tests PRIVATE windfx_run windfx_preview PNG::PNG OpenVDB::openvdb)
if(WINDFX_WITH_MPI)
  # mpirun runs windfx as ranks in shard_test.cpp; found with MPI itself (FindMPI).
  target_compile_definitions(cli_tests PRIVATE WINDFX_TEST_MPIEXEC="${MPIEXEC_EXECUTABLE}")
endif()
add_dependencies(cli_tests windfx)
# OpenVDB's command-line tools (Debian's libopenvdb-tools, from scripts/install-deps.sh) read our
# frames in vdb_tools_test.cpp. A tool that is not found is passed on as its NOTFOUND path, so its
# test fails instead of being skipped.
find_program(WINDFX_VDB_PRINT vdb_print)
find_program(WINDFX_VDB_TOOL vdb_tool)
target_compile_definitions(cli_tests PRIVATE WINDFX_BINARY="$<TARGET_FILE:windfx>"
  WINDFX_PRESETS_DIR="${PROJECT_SOURCE_DIR}/examples/presets" WINDFX_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs"
  WINDFX_VDB_PRINT="${WINDFX_VDB_PRINT}" WINDFX_VDB_TOOL="${WINDFX_VDB_TOOL}"
  WINDFX_GOLDEN_DIR="${CMAKE_CURRENT_SOURCE_DIR}/golden")

# The folders are the architecture: no include runs back up a room or round a cycle.
windfx_test(layout_tests layout/layout_test.cpp)
target_compile_definitions(layout_tests PRIVATE WINDFX_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
