# Small programs that use the library.
add_executable(windfx_field_slice field_slice.cpp)
target_link_libraries(windfx_field_slice PRIVATE windfx_preview windfx_scene CLI11::CLI11)
set_target_properties(windfx_field_slice PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
