# The built-in suite in the build tree, and `cmake --install`: the layout the
# shadecheck command finds its parts in (docs/ci.md, "Installing").
#
#   PREFIX/bin/shadecheck, PREFIX/bin/shadecheck-gl-worker, PREFIX/bin/shadecheck-watchdog
#   PREFIX/LIBDIR/shadecheck/libshadecheck_oiio.so
#   PREFIX/share/shadecheck/scenes/          the built-in suite
#   PREFIX/share/doc/shadecheck/             README.md and docs/
#   PREFIX/LIBDIR/cmake/shadecheck/          find_package(shadecheck)

# build/share/shadecheck/scenes: a copy of scenes/, made again whenever a
# scene changes, is added or is removed (the file list's hash is part of the
# command, so Ninja reruns it when the list changes).
file(GLOB_RECURSE SHADECHECK_SCENE_FILES CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/scenes/*")
string(MD5 _shadecheck_scene_list "${SHADECHECK_SCENE_FILES}")
set(_shadecheck_scenes_stamp "${PROJECT_BINARY_DIR}/shadecheck-scenes.stamp")
add_custom_command(OUTPUT "${_shadecheck_scenes_stamp}"
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}/scenes
          -DDEST=${PROJECT_BINARY_DIR}/share/shadecheck/scenes -DLIST=${_shadecheck_scene_list}
          -P ${PROJECT_SOURCE_DIR}/cmake/copy_scenes.cmake
  COMMAND ${CMAKE_COMMAND} -E touch "${_shadecheck_scenes_stamp}"
  DEPENDS ${SHADECHECK_SCENE_FILES} ${PROJECT_SOURCE_DIR}/cmake/copy_scenes.cmake
  COMMENT "shadecheck: the built-in suite into share/shadecheck/scenes")
add_custom_target(shadecheck_scenes DEPENDS "${_shadecheck_scenes_stamp}")

install(DIRECTORY scenes/ DESTINATION ${CMAKE_INSTALL_DATADIR}/shadecheck/scenes)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})

# find_package(shadecheck): the imported executable shadecheck::shadecheck and
# shadecheck_add_validation (cmake/shadecheckValidation.cmake).
include(CMakePackageConfigHelpers)
set(SHADECHECK_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/shadecheck)
install(EXPORT shadecheckTargets NAMESPACE shadecheck:: DESTINATION ${SHADECHECK_CMAKE_DIR})
configure_package_config_file(cmake/shadecheckConfig.cmake.in
  ${PROJECT_BINARY_DIR}/shadecheckConfig.cmake INSTALL_DESTINATION ${SHADECHECK_CMAKE_DIR})
# 0.x: a minor version may change the command line.
write_basic_package_version_file(${PROJECT_BINARY_DIR}/shadecheckConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/shadecheckConfig.cmake
  ${PROJECT_BINARY_DIR}/shadecheckConfigVersion.cmake cmake/shadecheckValidation.cmake
  DESTINATION ${SHADECHECK_CMAKE_DIR})
