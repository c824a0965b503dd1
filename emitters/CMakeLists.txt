# windfx_emitters: where and when particles are born. Knows nothing of the wind or of files, except
# that the level-set shape reads and meshes its grid with OpenVDB (privately, in one file).
add_library(windfx_emitters STATIC
  appearance_kernels.cpp
  emission_schedule.cpp
  emitter_shape.cpp
  emitter.cpp
  level_set_shape.cpp
  particle_appearance.cpp
)
windfx_simd_sources(windfx_emitters appearance_kernels)
target_link_libraries(windfx_emitters PUBLIC windfx_core PRIVATE OpenVDB::openvdb)
