# The examples: programs a user starts from, built against shadecheck's
# documentation only (no shadecheck header, no shadecheck target; the test
# tests/examples/check_independent.py holds them to that). Buildable on its
# own: cmake -S examples -B build-examples && cmake --build build-examples
cmake_minimum_required(VERSION 3.16)
project(shadecheck_examples LANGUAGES CXX)

add_subdirectory(minimal-renderer)
