# windfx_scene: presets (TOML, built in or from files, with --set overrides) read and validated
# into a SceneDef: the SimulationDef to simulate and the CacheOptions to write it with.
file(GLOB WINDFX_PRESET_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/presets/*.toml)
set(WINDFX_PRESETS_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/builtin_presets_data.cpp)
add_custom_command(
  OUTPUT ${WINDFX_PRESETS_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${WINDFX_PRESETS_CPP} "-DPRESETS=${WINDFX_PRESET_FILES}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  DEPENDS ${WINDFX_PRESET_FILES} ${PROJECT_SOURCE_DIR}/cmake/EmbedPresets.cmake
  COMMENT "Embedding built-in presets"
  VERBATIM)

add_library(windfx_scene STATIC
  builtin_presets.cpp
  ${WINDFX_PRESETS_CPP}
  force_tables.cpp
  kind_tables.cpp
  scene.cpp
  second_order_keys.cpp
)
target_link_libraries(windfx_scene PUBLIC windfx_sim windfx_cache windfx_fields windfx_emitters)
