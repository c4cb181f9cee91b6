# shadecheck_add_validation(): a CTest test that runs `shadecheck validate`
# with your renderer as the subject (docs/your-renderer.md, "In your own CI"). Installed beside
# shadecheckConfig.cmake; find_package(shadecheck) includes it.
#
#   shadecheck_add_validation(NAME <test name>
#     RENDERER "<command with {scene} {out} ...>"
#     [RENDERER_NAME <name>]            # the report's column; default: NAME, lower-cased
#     [FIDELITY <file>]                 # shadecheck-fidelity/1 rows for your renderer
#     [SCENES <file>... | builtin]      # scene files; `builtin` adds the built-in suite
#     [SCENES_DIR <dir>]                # every *.json in <dir>
#     [REFERENCES native povray blender gl]  # default: native
#     [TIMEOUT <seconds>]               # per render (validate --timeout)
#     [ARGS <extra validate arguments>...])
#
# Without SCENES and SCENES_DIR the built-in suite runs. The chart and the
# atlas (which study shadecheck's own renderer) are left out. Relative paths
# are taken from the calling CMakeLists.txt's folder, which is also the test's
# working folder (so a relative program path in RENDERER, e.g. ./render.sh,
# is found there). RENDERER is passed to validate as one argument; it may hold
# generator expressions ("$<TARGET_FILE:my-renderer> {scene} {out}") but no
# ';'. The report goes to <binary dir>/shadecheck/<NAME>/; the test fails
# (validate's exit status 2) when a comparison fails or errors, and its output
# ends with "report: <that folder>/index.html".

function(shadecheck_add_validation)
  cmake_parse_arguments(PARSE_ARGV 0 SCV ""
    "NAME;RENDERER;RENDERER_NAME;FIDELITY;SCENES_DIR;TIMEOUT" "SCENES;REFERENCES;ARGS")
  set(_where "shadecheck_add_validation(NAME ${SCV_NAME})")
  if(SCV_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "${_where}: unexpected arguments: ${SCV_UNPARSED_ARGUMENTS} (expected "
      "NAME, RENDERER, RENDERER_NAME, FIDELITY, SCENES, SCENES_DIR, REFERENCES, TIMEOUT, ARGS)")
  endif()
  if(NOT SCV_NAME)
    message(FATAL_ERROR "shadecheck_add_validation: expected NAME <test name>, found none")
  endif()
  if(SCV_NAME MATCHES "[;/\\\\]")
    message(FATAL_ERROR "${_where}: a test name with ';', '/' or '\\' is refused")
  endif()
  list(LENGTH SCV_RENDERER _words)
  if(NOT SCV_RENDERER OR NOT _words EQUAL 1)
    message(FATAL_ERROR "${_where}: expected RENDERER \"<command with {scene} and {out}>\" "
      "(one quoted string without ';'), found '${SCV_RENDERER}'")
  endif()
  if(NOT TARGET shadecheck::shadecheck)
    message(FATAL_ERROR "${_where}: the target shadecheck::shadecheck is missing (call "
      "find_package(shadecheck REQUIRED) first)")
  endif()

  set(_name "${SCV_RENDERER_NAME}")
  if(NOT _name)
    string(TOLOWER "${SCV_NAME}" _name)
    string(REGEX REPLACE "[^a-z0-9_-]" "-" _name "${_name}")
    string(SUBSTRING "${_name}" 0 32 _name)
  endif()

  set(_refs ${SCV_REFERENCES})
  if(NOT _refs)
    set(_refs native)
  endif()
  foreach(_r IN LISTS _refs)
    if(NOT _r MATCHES "^(native|povray|blender|gl)$")
      message(FATAL_ERROR "${_where}: REFERENCES ${_r}: expected native, povray, blender or gl")
    endif()
  endforeach()
  list(JOIN _refs "," _refs)

  set(_out "${CMAKE_CURRENT_BINARY_DIR}/shadecheck/${SCV_NAME}")
  set(_args validate --renderers ${_refs} --renderer "${_name}=${SCV_RENDERER}"
    --out "${_out}" --no-chart --no-atlas)
  if(SCV_FIDELITY)
    get_filename_component(_f "${SCV_FIDELITY}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND _args --renderer-fidelity "${_name}=${_f}")
  endif()
  foreach(_s IN LISTS SCV_SCENES)
    if(_s STREQUAL "builtin")
      list(APPEND _args --suite builtin)
    else()
      get_filename_component(_f "${_s}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
      list(APPEND _args "${_f}")
    endif()
  endforeach()
  if(SCV_SCENES_DIR)
    get_filename_component(_d "${SCV_SCENES_DIR}" ABSOLUTE BASE_DIR "${CMAKE_CURRENT_SOURCE_DIR}")
    list(APPEND _args --scenes-dir "${_d}")
  endif()
  if(SCV_TIMEOUT)
    list(APPEND _args --timeout ${SCV_TIMEOUT})
  endif()
  list(APPEND _args ${SCV_ARGS})

  add_test(NAME "${SCV_NAME}" COMMAND shadecheck::shadecheck ${_args}
    WORKING_DIRECTORY "${CMAKE_CURRENT_SOURCE_DIR}")
  set_tests_properties("${SCV_NAME}" PROPERTIES LABELS shadecheck)
endfunction()
