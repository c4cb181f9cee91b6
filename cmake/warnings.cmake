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
