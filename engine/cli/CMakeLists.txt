# The `windfx` executable: each command parses its options and calls the rooms below.
add_executable(windfx
  main.cpp
  run_command.cpp
  merge_command.cpp
  mpi_ranks.cpp
  presets_command.cpp
  inspect_command.cpp
  verify_command.cpp
  field_command.cpp
  schemes_command.cpp
  preview_command.cpp
  process_heap.cpp
  progress.cpp
)
target_link_libraries(windfx PRIVATE windfx_run windfx_preview windfx_scene windfx_cache windfx_sim CLI11::CLI11)
if(WINDFX_WITH_MPI)
  target_link_libraries(windfx PRIVATE MPI::MPI_CXX)
  target_compile_definitions(windfx PRIVATE WINDFX_WITH_MPI=1)
endif()
set_target_properties(windfx PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
