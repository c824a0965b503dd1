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
  time_window.cpp
  uniform_flow.cpp
  verification.cpp
  vortices.cpp
  wind_field.cpp
)
target_link_libraries(windfx_fields PUBLIC windfx_core Eigen3::Eigen TBB::tbb PRIVATE OpenVDB::openvdb)

# The wind's SIMD kernels (simd_kernels.h), one source per instruction set (cmake/SimdKernels.cmake).
windfx_simd_sources(windfx_fields simd_kernels)
