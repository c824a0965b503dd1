# windfx_fields: the wind. Pure math over arrays; knows nothing of particles or files.
add_library(windfx_fields STATIC
  uniform_flow.cpp
  curl_noise.cpp
  wind_field.cpp
)
target_link_libraries(windfx_fields PUBLIC windfx_core Eigen3::Eigen)
