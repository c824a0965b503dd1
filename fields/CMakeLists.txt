# windfx_fields: the wind. Pure math over arrays; knows nothing of particles or files, except
# that a level-set obstacle reads its grid with OpenVDB (privately, in one file).
add_library(windfx_fields STATIC
  axisymmetric_potential.cpp
  curl_noise.cpp
  level_set_obstacle.cpp
  obstacle_gauge.cpp
  obstacles.cpp
  region_mask.cpp
  simd_kernels.cpp
  simd_kernels_portable.cpp
  time_window.cpp
  uniform_flow.cpp
  verification.cpp
  vortices.cpp
  wind_field.cpp
)
target_link_libraries(windfx_fields PUBLIC windfx_core Eigen3::Eigen TBB::tbb PRIVATE OpenVDB::openvdb)

# The SIMD kernels: one source per instruction set, each with its own flags, chosen at run time
# (simd_kernels.h). FMA contraction is allowed there only: those paths are compared with the
# reference to a stated tolerance, not bit for bit. -Wno-psabi: the 64-byte vector types never
# cross a non-inlined call in these files.
set_source_files_properties(simd_kernels_portable.cpp PROPERTIES COMPILE_OPTIONS "-Wno-psabi")
include(CheckCXXCompilerFlag)
check_cxx_compiler_flag(-march=x86-64-v4 WINDFX_COMPILER_HAS_X86_64_V4)
if(WINDFX_COMPILER_HAS_X86_64_V4 AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  target_sources(windfx_fields PRIVATE simd_kernels_v4.cpp simd_kernels_v3.cpp)
  set_source_files_properties(simd_kernels_v4.cpp PROPERTIES COMPILE_OPTIONS
                              "-march=x86-64-v4;-ffp-contract=fast;-Wno-psabi")
  set_source_files_properties(simd_kernels_v3.cpp PROPERTIES COMPILE_OPTIONS
                              "-march=x86-64-v3;-ffp-contract=fast;-Wno-psabi")
  set_source_files_properties(simd_kernels.cpp PROPERTIES COMPILE_DEFINITIONS "WINDFX_SIMD_V4;WINDFX_SIMD_V3")
endif()
