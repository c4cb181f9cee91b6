# shadecheck::util — what every part may use, compare/ included: the one Error
# type, atomic writes, bounded reads of regular files, escaping, suggestions,
# image files (EXR and PNG directly, every other format through the
# OpenImageIO plugin below). It depends on no other shadecheck part.
add_library(shadecheck_util STATIC
  atomic_write.cpp
  read_file.cpp
  escape.cpp
  suggest.cpp
  image_file.cpp
)
add_library(shadecheck::util ALIAS shadecheck_util)
target_include_directories(shadecheck_util PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_util
  PRIVATE OpenEXR::OpenEXR PNG::PNG ${CMAKE_DL_LIBS} fmt::fmt shadecheck::warnings
          shadecheck::sanitizers)

# libshadecheck_oiio.so: OpenImageIO for every other format, loaded with
# dlopen on first use (util/image_file.cpp), so that nothing else links
# OpenImageIO and the shadecheck command starts in milliseconds. Built beside
# build/shadecheck; installed to lib/shadecheck/, which the command finds
# from its own location (../lib/shadecheck/), so an installed tree needs no
# rpath or LD_LIBRARY_PATH (the folder is ${CMAKE_INSTALL_LIBDIR}/shadecheck,
# compiled in relative to the prefix, so a multiarch libdir works too). The
# build tree's path is compiled in as a last resort (tests run from
# build/tests/).
add_library(shadecheck_oiio MODULE oiio_plugin.cpp)
target_include_directories(shadecheck_oiio PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_oiio
  PRIVATE OpenImageIO::OpenImageIO shadecheck::warnings shadecheck::sanitizers)
set_target_properties(shadecheck_oiio PROPERTIES
  LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} PREFIX "lib" OUTPUT_NAME shadecheck_oiio)
add_dependencies(shadecheck_util shadecheck_oiio)
target_compile_definitions(shadecheck_util PRIVATE
  SHADECHECK_OIIO_PLUGIN_BUILD_PATH="$<TARGET_FILE:shadecheck_oiio>"
  SHADECHECK_OIIO_PLUGIN_INSTALL_DIR="${CMAKE_INSTALL_LIBDIR}/shadecheck")
install(TARGETS shadecheck_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/shadecheck)
