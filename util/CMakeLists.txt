# shadecheck::util — what every part may use, compare/ included: the one Error
# type, atomic writes, bounded reads of regular files, escaping, suggestions.
# It depends on no other shadecheck part.
add_library(shadecheck_util STATIC
  atomic_write.cpp
  read_file.cpp
  escape.cpp
  suggest.cpp
)
add_library(shadecheck::util ALIAS shadecheck_util)
target_include_directories(shadecheck_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_util
  PRIVATE fmt::fmt shadecheck::warnings shadecheck::sanitizers)
