# ctest examples.build_standalone: examples/ configured and built as a project
# of its own (no shadecheck tree around it), then its minimal-renderer run on
# a built-in scene. cmake -DSOURCE=<repo> -DBINARY=<scratch> -P build_standalone.cmake
file(REMOVE_RECURSE "${BINARY}")
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE}/examples" -B "${BINARY}"
                        -DCMAKE_BUILD_TYPE=Release
                RESULT_VARIABLE configured)
if(NOT configured EQUAL 0)
  message(FATAL_ERROR "examples/ does not configure on its own (exit ${configured})")
endif()
execute_process(COMMAND "${CMAKE_COMMAND}" --build "${BINARY}" RESULT_VARIABLE built)
if(NOT built EQUAL 0)
  message(FATAL_ERROR "examples/ does not build on its own (exit ${built})")
endif()
set(renderer "${BINARY}/minimal-renderer/minimal-renderer")
execute_process(COMMAND "${renderer}" "${SOURCE}/scenes/phong-m11.json" "${BINARY}/phong-m11.exr"
                RESULT_VARIABLE ran)
if(NOT ran EQUAL 0 OR NOT EXISTS "${BINARY}/phong-m11.exr")
  message(FATAL_ERROR "${renderer} did not render scenes/phong-m11.json (exit ${ran})")
endif()
message(STATUS "examples/ configured, built and ran on its own in ${BINARY}")
