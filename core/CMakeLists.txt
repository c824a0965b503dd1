# windfx_core: what every folder shares — errors, the small vector type, the parallel-loop
# idiom and the validating preset-table reader. It depends on nothing of ours.
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/generated/core/version.h @ONLY)

add_library(windfx_core STATIC
  atomic_file.cpp
  preset_table.cpp
  parallel.cpp
)
target_include_directories(windfx_core PUBLIC ${PROJECT_SOURCE_DIR}
                           ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(windfx_core PUBLIC windfx_warnings tomlplusplus::tomlplusplus TBB::tbb)
