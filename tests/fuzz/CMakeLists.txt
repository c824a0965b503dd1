# libFuzzer targets (cmake --preset fuzz; scripts/fuzz-presets.sh runs them). The same checks
# replay the kept corpus under the ordinary build: tests/CMakeLists.txt, fuzz_corpus_tests.
add_executable(preset_fuzzer preset_fuzzer.cpp preset_input_check.cpp)
target_link_libraries(preset_fuzzer PRIVATE windfx_scene)
target_link_options(preset_fuzzer PRIVATE -fsanitize=fuzzer)
set_target_properties(preset_fuzzer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
