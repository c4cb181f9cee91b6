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

# TBB's scalable allocator for the executables: renders allocate large
# buffers, and glibc returns them to the system each time, so every render
# paid its page faults again (3x the raster time on the teapot bench). Not
# with the sanitizers, which need their own allocator.
add_library(shadecheck_allocator INTERFACE)
if(NOT SHADECHECK_SANITIZE)
  target_link_libraries(shadecheck_allocator INTERFACE TBB::tbbmalloc_proxy)
endif()
add_library(shadecheck::allocator ALIAS shadecheck_allocator)
