# libFuzzer targets for the input half of shadecheck: the scene loader and the
# OBJ/MTL importer. A separate build with clang (the main build is GCC):
#   CC=clang-14 CXX=clang++-14 cmake -S fuzz -B build-fuzz -G Ninja
# `make fuzz` configures, builds and runs both through fuzz/run.sh.
cmake_minimum_required(VERSION 3.25)
project(shadecheck_fuzz LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "the fuzz targets need clang (libFuzzer): CXX=clang++-14")
endif()

find_package(Eigen3 REQUIRED NO_MODULE)
find_package(nlohmann_json REQUIRED)
find_package(fmt REQUIRED)

get_filename_component(SHADECHECK_ROOT "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
set(SANITIZE -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -g -O1)

# The loader and what it uses, built here with the sanitizers and coverage;
# tinyobjloader's implementation too, so that it is instrumented as well.
add_library(fuzz_input STATIC
  ${SHADECHECK_ROOT}/scene/error.cpp
  ${SHADECHECK_ROOT}/scene/scene.cpp
  ${SHADECHECK_ROOT}/scene/mesh.cpp
  ${SHADECHECK_ROOT}/scene/transform.cpp
  ${SHADECHECK_ROOT}/scene/tessellate.cpp
  ${SHADECHECK_ROOT}/scene/teapot.cpp
  ${SHADECHECK_ROOT}/scene/teapot_data.cpp
  ${SHADECHECK_ROOT}/scene/obj_import.cpp
  ${SHADECHECK_ROOT}/scene/loader.cpp
  ${SHADECHECK_ROOT}/scene/json_reader.cpp
  ${SHADECHECK_ROOT}/util/read_file.cpp
  ${SHADECHECK_ROOT}/util/escape.cpp
  ${SHADECHECK_ROOT}/util/suggest.cpp
  tinyobj_impl.cpp
)
target_include_directories(fuzz_input PUBLIC ${SHADECHECK_ROOT})
target_compile_options(fuzz_input PUBLIC -fsanitize=fuzzer-no-link,address,undefined
                       -fno-sanitize-recover=undefined -g -O1)
target_link_options(fuzz_input PUBLIC -fsanitize=address,undefined)
target_link_libraries(fuzz_input PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json fmt::fmt)

foreach(target fuzz_scene fuzz_obj)
  add_executable(${target} ${target}.cpp)
  target_link_libraries(${target} PRIVATE fuzz_input)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_compile_definitions(${target} PRIVATE
    SHADECHECK_FUZZ_MESHES="${SHADECHECK_ROOT}/tests/data/meshes")
endforeach()
