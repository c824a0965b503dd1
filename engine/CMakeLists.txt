# engine/: everything that turns a scene into frames, as rooms in the order data flows, each its
# own library so the link graph enforces the layering (docs/ARCHITECTURE.md): the simulation
# (sim/, with its schemes, particles and kinds), the cache, scenes from presets, previews, the run
# loop and the command line. A room links only the rooms below it; tests/layout/layout_test.cpp
# checks that no #include runs back up.
add_subdirectory(sim)
add_subdirectory(cache)
add_subdirectory(scene)
add_subdirectory(preview)
add_subdirectory(run)
add_subdirectory(cli)
