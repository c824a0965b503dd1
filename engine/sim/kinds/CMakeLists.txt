# windfx_kinds: the particle kinds, each a KindIntegrator: smoke (first order, dx/dt = u), dust
# (second order, drag and gravity) and leaves (second order, turning).
add_library(windfx_kinds STATIC
  brownian_kernels.cpp
  dust_kind.cpp
  leaf_kind.cpp
  smoke_kind.cpp
)
windfx_simd_sources(windfx_kinds brownian_kernels)
target_link_libraries(windfx_kinds PUBLIC windfx_particles windfx_schemes windfx_fields windfx_emitters TBB::tbb)
