# cmake -DSOURCE=DIR -DDEST=DIR -P copy_scenes.cmake: makes DEST a copy of
# SOURCE (the built-in suite into build/share/shadecheck/scenes, the layout
# of an installed tree). A copy made beside DEST, then renamed into place, so
# that a scene removed from SOURCE leaves DEST too and an interrupted copy
# leaves no half folder behind.
if(NOT IS_DIRECTORY "${SOURCE}")
  message(FATAL_ERROR "copy_scenes: ${SOURCE}: expected the scenes folder, found none")
endif()
set(_tmp "${DEST}.tmp")
file(REMOVE_RECURSE "${_tmp}")
file(COPY "${SOURCE}/" DESTINATION "${_tmp}")
file(REMOVE_RECURSE "${DEST}")
file(RENAME "${_tmp}" "${DEST}")
