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
)
add_library(shadecheck::exporters ALIAS shadecheck_exporters)
target_link_libraries(shadecheck_exporters
  PUBLIC shadecheck::scene
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt shadecheck::warnings shadecheck::sanitizers)
