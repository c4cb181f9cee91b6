# minimal-renderer: the example renderer of docs/your-renderer.md. Standalone:
#   cmake -S examples/minimal-renderer -B build-mr && cmake --build build-mr
# Needs only a C++17 compiler, nlohmann-json 3 and OpenEXR 3.
cmake_minimum_required(VERSION 3.16)
project(minimal_renderer LANGUAGES CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

find_package(nlohmann_json 3 REQUIRED)
find_package(OpenEXR 3 REQUIRED)

add_executable(minimal-renderer minimal_renderer.cpp)
target_compile_features(minimal-renderer PRIVATE cxx_std_17)
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_compile_options(minimal-renderer PRIVATE -Wall -Wextra -Wpedantic -Wshadow)
endif()
target_link_libraries(minimal-renderer PRIVATE nlohmann_json::nlohmann_json OpenEXR::OpenEXR)
