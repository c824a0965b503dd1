# windfx_emitters: where and when particles are born. Knows nothing of the wind or of files.
add_library(windfx_emitters STATIC
  emission_schedule.cpp
  emitter_shape.cpp
  emitter.cpp
)
target_link_libraries(windfx_emitters PUBLIC windfx_core)
