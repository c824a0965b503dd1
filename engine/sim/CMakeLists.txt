# windfx_sim: the simulation loop. Births dealt into cohorts, each kind of each cohort a
# population with its integrator and step controller, advanced frame to frame; its input is a
# SimulationDef, never a preset.
add_subdirectory(schemes)
add_subdirectory(particles)
add_subdirectory(kinds)

add_library(windfx_sim STATIC
  reap_kernels.cpp
  simulation.cpp
  simulation_def.cpp
)
windfx_simd_sources(windfx_sim reap_kernels)
target_link_libraries(windfx_sim PUBLIC windfx_kinds windfx_emitters TBB::tbb)
