# windfx_schemes: how a state is stepped in time, knowing nothing of particles. The first- and
# second-order schemes of the lecture notes over the AccelerationModel concept, Butcher tableaux,
# the implicit solve, the step controller, and the measurement of every scheme on the notes' test
# problems.
add_library(windfx_schemes STATIC
  first_order_scheme.cpp
  second_order_scheme.cpp
  scheme_measurement.cpp
  step_controller.cpp
)
target_link_libraries(windfx_schemes PUBLIC windfx_core windfx_fields Eigen3::Eigen)
