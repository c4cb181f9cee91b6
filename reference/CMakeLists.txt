# References: running other renderers safely and reading their images back.
add_library(shadecheck_reference STATIC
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
# Installed beside the command, where locate_gl_worker looks first (reference/gl.cpp).
install(TARGETS shadecheck-gl-worker RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# The watchdog: the small process between shadecheck and each renderer, and
# the one that removes a scratch folder should shadecheck die
# (reference/watchdog_main.cpp, reference/watchdog_protocol.h). Its own
# executable, started with posix_spawn, so that shadecheck never forks a copy
# of its address space (whose copy-on-write faults cost shadecheck's CPU).
# libc and fork_safe.cpp only, linked statically: nothing to load at each start.
add_executable(shadecheck-watchdog watchdog_main.cpp fork_safe.cpp)
target_include_directories(shadecheck-watchdog PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck-watchdog PRIVATE shadecheck::warnings)
target_link_options(shadecheck-watchdog PRIVATE -static)
set_target_properties(shadecheck-watchdog PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
add_dependencies(shadecheck_reference shadecheck-watchdog)
target_compile_definitions(shadecheck_reference PRIVATE
  SHADECHECK_WATCHDOG="$<TARGET_FILE:shadecheck-watchdog>")
# Installed beside the command, where locate_watchdog looks first (reference/process.cpp).
install(TARGETS shadecheck-watchdog RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
