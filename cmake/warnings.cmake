# Warnings and sanitizers as INTERFACE targets, linked by every part.
add_library(shadecheck_warnings INTERFACE)
add_library(shadecheck::warnings ALIAS shadecheck_warnings)
target_compile_options(shadecheck_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow)

add_library(shadecheck_sanitizers INTERFACE)
if(SHADECHECK_SANITIZE)
  target_compile_options(shadecheck_sanitizers INTERFACE
    -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(shadecheck_sanitizers INTERFACE -fsanitize=address,undefined)
endif()
add_library(shadecheck::sanitizers ALIAS shadecheck_sanitizers)

# The executables' allocator settings (util/allocator.cpp: large buffers
# from a heap that is kept, so that a render's page faults are paid once per
# run). Compiled into each executable that links it, before main. Not with
# the sanitizers, which bring their own allocator.
add_library(shadecheck_allocator INTERFACE)
if(NOT SHADECHECK_SANITIZE)
  target_sources(shadecheck_allocator INTERFACE ${PROJECT_SOURCE_DIR}/util/allocator.cpp)
endif()
add_library(shadecheck::allocator ALIAS shadecheck_allocator)
