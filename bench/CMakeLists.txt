# Google Benchmark programs, one per concept. Built by default with the rest (WINDFX_BUILD_BENCH)
# so they keep compiling, but never run by CI: their numbers depend on the machine. Run them by
# hand and record the figures in docs/PERFORMANCE.md.
#   field_bench         WindField::sample on the smoke preset, serial, parallel, vs scalar
#   smoke_step_bench    advanceSmoke (Euler, RK2) on 10⁶ particles, 1 and 2 threads
#   cache_write_bench   writeFrame of 10⁵ and 10⁶ particles: points/s and bytes/point, per codec
#   dust_step_bench     one dust step per second-order scheme on 10⁵ particles, 1 and 2 threads
#   background_write_bench   (a plain program) a preset run with nothing written, with frames
#                       written in the loop, and written in the background: medians
#   density_write_bench the density grid (smoke preset at frame 72, 10⁶ plume points) and the
#                       wind frame: rasterise, write, 1 and 2 threads
#   step_sequence_stability   (a plain program) the spring's stability under the steps the
#                       controller really takes; chooses the time-step defaults
#   write_floor_bench   (a plain program) the floor for a cache frame: OpenVDB's own point grid
#                       build + io::File write of the same points, with and without fsync, next
#                       to writeFrame, interleaved; 10⁵ and 10⁶ points, 1 and 2 threads
#   memory_bench        (a plain program) peak RSS per live smoke particle at 10⁷ particles as
#                       `windfx run` holds them: setup, a step, a step with the write in flight;
#                       `memory_bench command …` the peak RSS of `windfx run` itself, from outside
#   workloads_bench     (a plain program) issue 7's workloads side by side, 1 and 2 threads: W1 smoke
#                       RK2 through advanceFrame vs the bare field and OpenVDB advectPoints (128³
#                       resampled wind), W2 dust per CPU-second vs Blender; medians
#   frame_load_bench    (a plain program) a frame loaded whole or as a sharded run's part files:
#                       open, read the points grid fully, decode every P and id; medians
function(windfx_add_bench name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE windfx_run windfx_preview TBB::tbb benchmark::benchmark
                        benchmark::benchmark_main)
endfunction()

windfx_add_bench(field_bench field_bench.cpp plume_points.h)
windfx_add_bench(smoke_step_bench smoke_step_bench.cpp plume_points.h)
windfx_add_bench(cache_write_bench cache_write_bench.cpp plume_points.h)
target_link_libraries(cache_write_bench PRIVATE OpenVDB::openvdb)
windfx_add_bench(dust_step_bench dust_step_bench.cpp plume_points.h)
add_executable(step_sequence_stability step_sequence_stability.cpp)
find_package(Threads REQUIRED)
target_link_libraries(step_sequence_stability PRIVATE windfx_run windfx_preview Threads::Threads)

# Issue 3: every primitive, obstacle kind and built-in preset wind, 1 and 2 threads.
windfx_add_bench(primitives_bench primitives_bench.cpp)
target_link_libraries(primitives_bench PRIVATE OpenVDB::openvdb)

# Issue 6: writing frames in the background hides the writer behind the simulation.
add_executable(background_write_bench background_write_bench.cpp)
target_link_libraries(background_write_bench PRIVATE windfx_run windfx_preview)

# Issue 6: the extra per-frame outputs (density and wind grids).
windfx_add_bench(density_write_bench density_write_bench.cpp plume_points.h)
target_link_libraries(density_write_bench PRIVATE OpenVDB::openvdb)

# Issue 7: the floor for writing a frame, and peak memory per particle.
add_executable(write_floor_bench write_floor_bench.cpp plume_particles.h plume_points.h)
target_link_libraries(write_floor_bench PRIVATE windfx_run windfx_preview OpenVDB::openvdb TBB::tbb)
add_executable(memory_bench memory_bench.cpp plume_particles.h plume_points.h)
target_link_libraries(memory_bench PRIVATE windfx_run windfx_preview OpenVDB::openvdb TBB::tbb Threads::Threads)
# `memory_bench command` runs the built CLI as a child process and measures it from outside.
target_compile_definitions(memory_bench PRIVATE WINDFX_BINARY="$<TARGET_FILE:windfx>")
add_dependencies(memory_bench windfx)
# Issue 7: the W1/W2 workloads against the bare field, OpenVDB advectPoints and Blender's figure.
add_executable(workloads_bench workloads_bench.cpp plume_points.h)
target_link_libraries(workloads_bench PRIVATE windfx_run windfx_preview TBB::tbb OpenVDB::openvdb)
# Issue 9: loading a frame whole or as a sharded run's parts.
add_executable(frame_load_bench frame_load_bench.cpp)
target_link_libraries(frame_load_bench PRIVATE OpenVDB::openvdb)
