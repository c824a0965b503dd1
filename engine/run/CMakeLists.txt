# windfx_run: the frame loop of `windfx run`: simulate, hand each frame to the background writer
# (or lend it the particles), resume from the saved state, stop cleanly on a signal, write a
# shard's parts.
add_library(windfx_run STATIC
  background_writer.cpp
  frame_outputs.cpp
  resume.cpp
  run_scene.cpp
  stop_signals.cpp
)
target_link_libraries(windfx_run PUBLIC windfx_scene windfx_sim windfx_cache)
