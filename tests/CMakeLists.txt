# One test file per header, mirroring the source tree. ctest discovers every TEST.
include(GoogleTest)

function(windfx_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE windfx_engine GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

windfx_test(core_tests
  core/errors_test.cpp
  core/preset_table_test.cpp
  core/parallel_test.cpp
)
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
  fields/wind_field_test.cpp
  fields/wind_properties_test.cpp
  fields/verification_test.cpp
  fields/time_smoothness_test.cpp
)
target_link_libraries(fields_tests PRIVATE OpenVDB::openvdb)
# The wind's tests again on the other SIMD paths (fields/simd_kernels.h): the paths this CPU
# lacks fall back to the best, so these never skip; on an AVX-512 machine they cover all three.
foreach(path avx2 portable)
  add_test(NAME fields_tests.simd_${path}
           COMMAND fields_tests)
  set_tests_properties(fields_tests.simd_${path} PROPERTIES ENVIRONMENT WINDFX_SIMD=${path} TIMEOUT 600)
endforeach()
windfx_test(emitters_tests
  emitters/counter_rng_test.cpp
  emitters/emission_schedule_test.cpp
  emitters/emitter_shape_test.cpp
  emitters/emitter_test.cpp
  emitters/level_set_shape_test.cpp
)
target_link_libraries(emitters_tests PRIVATE OpenVDB::openvdb)
windfx_test(engine_tests
  engine/frame_path_test.cpp
  engine/particle_set_test.cpp
  engine/scene_test.cpp
  engine/scheme_measurement_test.cpp
  engine/second_order_step_test.cpp
  engine/time_stepper_test.cpp
  engine/dust_kind_test.cpp
  engine/leaf_kind_test.cpp
  engine/forces_test.cpp
  engine/collisions_test.cpp
  engine/smoke_kind_test.cpp
  engine/simulation_test.cpp
  engine/vdb_cache_test.cpp
  engine/point_grids_test.cpp
  engine/presets_doc_test.cpp
  engine/cache_check_test.cpp
  engine/cache_sequence_test.cpp
  engine/wind_grid_test.cpp
  engine/density_grid_test.cpp
  engine/vdb_file_test.cpp
  engine/png_image_test.cpp
  engine/preview_camera_test.cpp
  engine/preview_points_test.cpp
  engine/point_preview_test.cpp
  engine/frame_points_test.cpp
  engine/rgb_png_test.cpp
  engine/atomic_file_test.cpp
  engine/background_writer_test.cpp
  engine/state_file_test.cpp
)
target_link_libraries(engine_tests PRIVATE OpenVDB::openvdb PNG::PNG)
target_compile_definitions(engine_tests PRIVATE
  WINDFX_PRESETS_DIR="${PROJECT_SOURCE_DIR}/examples/presets"
  WINDFX_DOCS_DIR="${PROJECT_SOURCE_DIR}/docs")

# The preset fuzzer's kept inputs (tests/fuzz), replayed without libFuzzer.
windfx_test(fuzz_corpus_tests
  fuzz/preset_corpus_test.cpp
  fuzz/preset_input_check.cpp
)
target_compile_definitions(fuzz_corpus_tests PRIVATE
  WINDFX_PRESET_CORPUS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/presets")

windfx_test(cli_tests
  cli/cli_test.cpp
  cli/inspect_check_test.cpp
  cli/vdb_tools_test.cpp
  cli/resume_test.cpp
  cli/shard_test.cpp
)
target_link_libraries(cli_tests PRIVATE PNG::PNG OpenVDB::openvdb)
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
  WINDFX_VDB_PRINT="${WINDFX_VDB_PRINT}" WINDFX_VDB_TOOL="${WINDFX_VDB_TOOL}")
