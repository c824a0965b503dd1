# windfx_preview: pictures. A frame's or a simulation's particles drawn as splats by a camera into
# an RGB image, slices of a wind, written as PNG through libpng.
add_library(windfx_preview STATIC
  frame_points.cpp
  png_file.cpp
  png_image.cpp
  point_preview.cpp
  preview_camera.cpp
  preview_points.cpp
  rgb_png.cpp
  wind_slice.cpp
)
target_link_libraries(windfx_preview PUBLIC windfx_sim windfx_cache windfx_fields PRIVATE PNG::PNG)
