# References: running other renderers safely and reading their images back.
add_library(shadecheck_reference STATIC
  fork_safe.cpp
  interrupt.cpp
  process.cpp
  scratch_folder.cpp
  linear_image.cpp
  povray.cpp
  blender.cpp
  runner_identity.cpp
)
add_library(shadecheck::reference ALIAS shadecheck_reference)
target_link_libraries(shadecheck_reference
  PUBLIC shadecheck::exporters shadecheck::scene
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt shadecheck::warnings shadecheck::sanitizers)
