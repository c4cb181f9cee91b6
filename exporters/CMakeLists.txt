# The fixed Blender driver, built into the library as a string.
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/blender/driver_source.cpp
  COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/blender/driver.py
          -DOUT=${CMAKE_CURRENT_BINARY_DIR}/blender/driver_source.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/blender/embed_driver.cmake
  DEPENDS blender/driver.py blender/embed_driver.cmake
  COMMENT "Embedding exporters/blender/driver.py")

# Exporters: a scene as another renderer's input, with a fidelity table.
add_library(shadecheck_exporters STATIC
  fidelity.cpp
  povray/sdl.cpp
  povray/bounds.cpp
  povray/fade.cpp
  povray/finish.cpp
  povray/mesh_shading.cpp
  povray/context.cpp
  povray/sdl_scene.cpp
  povray/sdl_objects.cpp
  povray/exporter.cpp
  povray/vocabulary.cpp
  blender/exporter.cpp
  blender/fidelity_rows.cpp
  blender/specular.cpp
  blender/sphere_tessellation.cpp
  gl/exporter.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/blender/driver_source.cpp
)
add_library(shadecheck::exporters ALIAS shadecheck_exporters)
target_link_libraries(shadecheck_exporters
  PUBLIC shadecheck::scene shadecheck::illumination
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt shadecheck::warnings shadecheck::sanitizers)
