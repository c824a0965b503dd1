# windfx_schemes: how a state is stepped in time, knowing nothing of particles or the wind. The first- and
# second-order schemes of the lecture notes over the AccelerationModel concept, Butcher tableaux,
# the implicit solve, the step controller, and the measurement of every scheme on the notes' test
# problems.
add_library(windfx_schemes STATIC
  first_order_scheme.cpp
  implicit_kernels.cpp
  second_order_scheme.cpp
  scheme_measurement.cpp
  step_controller.cpp
)
windfx_simd_sources(windfx_schemes implicit_kernels)
target_link_libraries(windfx_schemes PUBLIC windfx_core Eigen3::Eigen)
