cmake_minimum_required(VERSION 3.25)
project(shadecheck VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SHADECHECK_SANITIZE "Build with AddressSanitizer and UBSan" OFF)
option(SHADECHECK_TESTS "Build the tests" ON)
option(SHADECHECK_BENCH "Build the benchmarks" ON)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(GNUInstallDirs)
# Images: OpenEXR and libpng directly (util/image_file.cpp); OpenImageIO only
# in the plugin libshadecheck_oiio.so that util/ loads for other formats, in
# the tests that hold our readers and writers to it, and in bench/.
find_package(OpenEXR 3 REQUIRED)
find_package(PNG REQUIRED)
find_package(OpenImageIO REQUIRED)
# Debian's OpenImageIO target lists /usr/include/opencv4 although shadecheck
# uses none of OpenCV and libopencv-dev is not installed: drop that path.
foreach(_prop INTERFACE_INCLUDE_DIRECTORIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES)
  get_target_property(_dirs OpenImageIO::OpenImageIO ${_prop})
  if(_dirs)
    list(FILTER _dirs EXCLUDE REGEX "opencv")
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES ${_prop} "${_dirs}")
  endif()
endforeach()
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(fmt REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)
# The GL reference's worker: EGL (surfaceless) and GL through glvnd, Mesa behind them.
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)

include(cmake/warnings.cmake)

add_subdirectory(util)
add_subdirectory(scene)
add_subdirectory(renderer)
add_subdirectory(compare)
add_subdirectory(exporters)
add_subdirectory(reference)
add_subdirectory(validate)
add_subdirectory(cli)
# The example renderer a user starts from (docs/your-renderer.md): its own
# project, built from the docs alone, no shadecheck target linked.
add_subdirectory(examples)

if(SHADECHECK_TESTS)
  find_package(Catch2 2 REQUIRED)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SHADECHECK_BENCH)
  add_subdirectory(bench)
endif()
