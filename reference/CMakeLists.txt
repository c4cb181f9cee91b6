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
  gl.cpp
  command.cpp
)
add_library(shadecheck::reference ALIAS shadecheck_reference)
target_link_libraries(shadecheck_reference
  PUBLIC shadecheck::exporters shadecheck::scene
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt shadecheck::warnings shadecheck::sanitizers)

# The GL worker: its own executable, so that Mesa runs in a process of its own
# (a crash or hang there never takes shadecheck down; reference/gl.h). It
# links no shadecheck library, only EGL and GL.
add_executable(shadecheck-gl-worker gl_worker.cpp)
target_include_directories(shadecheck-gl-worker PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck-gl-worker PRIVATE OpenGL::OpenGL OpenGL::EGL shadecheck::warnings)
set_target_properties(shadecheck-gl-worker PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(shadecheck_reference shadecheck-gl-worker)
target_compile_definitions(shadecheck_reference PRIVATE
  SHADECHECK_GL_WORKER="$<TARGET_FILE:shadecheck-gl-worker>")
