include(Catch)

add_library(shadecheck_catch_main STATIC catch_main.cpp)
target_link_libraries(shadecheck_catch_main PUBLIC Catch2::Catch2)

# The utility layer every part uses.
add_executable(util_tests util/util_test.cpp)
target_link_libraries(util_tests PRIVATE shadecheck::util shadecheck_catch_main
  shadecheck::warnings shadecheck::sanitizers)
catch_discover_tests(util_tests)

# The executables' allocator settings (util/allocator.cpp), linked as every
# executable links them; not with the sanitizers, which have their own.
if(NOT SHADECHECK_SANITIZE)
  add_executable(allocator_tests util/allocator_test.cpp)
  target_link_libraries(allocator_tests PRIVATE shadecheck_catch_main shadecheck::warnings
    shadecheck::allocator)
  catch_discover_tests(allocator_tests PROPERTIES SKIP_RETURN_CODE 77)
endif()

# Image files (util/image_file): held against OpenImageIO itself, which only
# this test links directly.
add_executable(image_file_tests util/image_file_test.cpp)
target_link_libraries(image_file_tests PRIVATE shadecheck::util OpenImageIO::OpenImageIO
  shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
catch_discover_tests(image_file_tests)

# Scene loading, validation and primitives.
add_executable(scene_tests
  scene/loader_test.cpp
  scene/malformed_scenes_test.cpp
  scene/tessellate_test.cpp
  scene/teapot_test.cpp
  scene/obj_import_test.cpp
  scene/transform_test.cpp
  scene/limits_test.cpp
)
target_link_libraries(scene_tests PRIVATE shadecheck::scene shadecheck_catch_main
  shadecheck::warnings shadecheck::sanitizers)
target_compile_definitions(scene_tests PRIVATE
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(scene_tests)

# The illumination equation, the rasterizer, shading modes and outputs.
add_executable(renderer_tests
  renderer/illumination_test.cpp
  renderer/raster_test.cpp
  renderer/convergence_test.cpp
  renderer/output_test.cpp
  renderer/auto_shading_test.cpp
  renderer/shadow_map_test.cpp
  renderer/shadow_test.cpp
  renderer/methods_agree_test.cpp
  renderer/robustness_test.cpp
  renderer/shade_batch_test.cpp
  renderer/gouraud_interpolation_test.cpp
)
target_link_libraries(renderer_tests PRIVATE shadecheck::renderer OpenImageIO::OpenImageIO shadecheck_catch_main
  shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
target_compile_definitions(renderer_tests PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(renderer_tests)

# The command line, run as a user runs it.
add_executable(cli_tests cli/cli_test.cpp cli/image_formats_test.cpp validate/silent_pass_test.cpp
  renderer/time_limit_cli_test.cpp validate/validate_cli_test.cpp)
target_link_libraries(cli_tests PRIVATE shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
target_include_directories(cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(cli_tests shadecheck)
target_compile_definitions(cli_tests PRIVATE
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(cli_tests)

# The ray tracer: its triangle test, the BVH against brute force (and its
# float box test where rounding could cull a hit), primary visibility against
# the raster.
add_executable(raytrace_tests
  renderer/triangle_test.cpp
  renderer/bvh_test.cpp
  renderer/bvh_wide_test.cpp
  renderer/raytrace_visibility_test.cpp
)
target_link_libraries(raytrace_tests PRIVATE shadecheck::renderer shadecheck_catch_main
  shadecheck::warnings shadecheck::sanitizers)
catch_discover_tests(raytrace_tests)

# The comparison: metrics against hand computation, masks, gates, reports,
# and `shadecheck compare` from the command line.
add_executable(compare_tests
  compare/metrics_test.cpp
  compare/perceptual_test.cpp
  compare/fast_math_test.cpp
  compare/diagnostics_test.cpp
  compare/masks_gates_test.cpp
  compare/reports_test.cpp
  compare/compare_cli_test.cpp
  compare/silent_pass_test.cpp
  compare/compare_modes_test.cpp
  compare/colour_test.cpp
)
target_link_libraries(compare_tests PRIVATE shadecheck::compare OpenImageIO::OpenImageIO
  nlohmann_json::nlohmann_json fmt::fmt shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
add_dependencies(compare_tests shadecheck)
target_compile_definitions(compare_tests PRIVATE SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>")
catch_discover_tests(compare_tests)

# `shadecheck compare` against other programs: Debian's idiff (the exit codes
# and difference images of idiff's spellings) and POV-Ray (--fidelity agrees
# with validate). Exit 77 = skipped, only with SHADECHECK_ALLOW_SKIP=1.
add_executable(compare_tool_tests
  compare/idiff_agreement_test.cpp
  compare/fidelity_cli_test.cpp
)
target_link_libraries(compare_tool_tests PRIVATE shadecheck::compare OpenImageIO::OpenImageIO
  nlohmann_json::nlohmann_json fmt::fmt shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
add_dependencies(compare_tool_tests shadecheck)
target_compile_definitions(compare_tool_tests PRIVATE SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(compare_tool_tests PROPERTIES SKIP_RETURN_CODE 77)

# The HTML report in headless Chromium (exit 77 = skipped, only with SHADECHECK_ALLOW_SKIP=1).
add_executable(compare_html_browser_test compare/html_browser_test.cpp)
target_link_libraries(compare_html_browser_test PRIVATE shadecheck::compare OpenImageIO::OpenImageIO
  shadecheck::warnings shadecheck::sanitizers)
add_test(NAME compare.html_in_headless_chromium COMMAND compare_html_browser_test)
set_tests_properties(compare.html_in_headless_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# The POV-Ray exporter: SDL text, the fade mapping, fidelity tables (no POV-Ray needed).
add_executable(exporters_tests
  exporters/sdl_test.cpp
  exporters/fade_test.cpp
  exporters/exporter_test.cpp
)
target_link_libraries(exporters_tests PRIVATE shadecheck::exporters shadecheck::scene
  shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
target_compile_definitions(exporters_tests PRIVATE
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(exporters_tests)

# POV-Ray as a reference: real renders, so POV-Ray must be installed. A test
# that cannot find it fails, unless SHADECHECK_ALLOW_SKIP=1: then it exits 77
# and ctest reports it as skipped.
add_executable(reference_tests
  reference/povray_support.cpp
  reference/builtin_scenes_test.cpp
  reference/facts_test.cpp
  reference/precision_test.cpp
  reference/bounds_test.cpp
  reference/shadows_test.cpp
  reference/hostile_test.cpp
  reference/runner_test.cpp
  reference/process_tree_test.cpp
  reference/watchdog_test.cpp
  reference/watchdog_pipe_test.cpp
  reference/cli_povray_test.cpp
  reference/batch_test.cpp
  reference/exposure_bound_test.cpp
)
target_link_libraries(reference_tests PRIVATE shadecheck::reference shadecheck::renderer fmt::fmt
  shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
add_dependencies(reference_tests shadecheck)
target_compile_definitions(reference_tests PRIVATE
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(reference_tests PROPERTIES SKIP_RETURN_CODE 77)

# A user's renderer through the renderer protocol (reference/command.h,
# docs/your-renderer.md): the command's words and placeholders, runs of
# `shadecheck render` and of small scripts as the user's renderer, and
# validate with one (no POV-Ray needed).
add_executable(command_tests
  reference/command_test.cpp
  validate/subject_test.cpp
  validate/subject_example_test.cpp
)
target_link_libraries(command_tests PRIVATE shadecheck::validate shadecheck::reference
  shadecheck::renderer fmt::fmt nlohmann_json::nlohmann_json shadecheck_catch_main
  shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
add_dependencies(command_tests shadecheck minimal-renderer)
target_compile_definitions(command_tests PRIVATE
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  MINIMAL_RENDERER="$<TARGET_FILE:minimal-renderer>"
  MINIMAL_RENDERER_FIDELITY="${PROJECT_SOURCE_DIR}/examples/minimal-renderer/fidelity.json"
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(command_tests)

# validate, the main job: results.json, junit.xml, shards and merge, exit
# codes, the reference cache, the failure atlas (small suites at 32 rows;
# POV-Ray needed, as for reference_tests; exit 77 only with SHADECHECK_ALLOW_SKIP=1).
add_executable(validate_tests
  validate/validate_test.cpp
  validate/cache_test.cpp
  validate/atlas_test.cpp
  validate/gate_plan_test.cpp
  validate/planted_native_test.cpp
  validate/coverage_test.cpp
  validate/report_test.cpp
  validate/item_store_test.cpp
)
target_link_libraries(validate_tests PRIVATE shadecheck::validate shadecheck_catch_main fmt::fmt
  shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
target_compile_definitions(validate_tests PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  SHADECHECK_TESTS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
catch_discover_tests(validate_tests PROPERTIES SKIP_RETURN_CODE 77)

# The per-term diagnosis of a failing user renderer (validate/diagnose.h).
add_executable(diagnose_tests validate/diagnose_test.cpp)
target_link_libraries(diagnose_tests PRIVATE shadecheck::validate shadecheck_catch_main fmt::fmt
  shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
target_include_directories(diagnose_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(diagnose_tests shadecheck)
target_compile_definitions(diagnose_tests PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>")
catch_discover_tests(diagnose_tests)
# ... and against the example renderer's planted mistakes (examples/minimal-renderer).
add_executable(diagnose_examples_tests validate/diagnose_example_test.cpp)
target_link_libraries(diagnose_examples_tests PRIVATE shadecheck::validate shadecheck_catch_main
  fmt::fmt shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
target_include_directories(diagnose_examples_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(diagnose_examples_tests minimal-renderer)
target_compile_definitions(diagnose_examples_tests PRIVATE
  MINIMAL_RENDERER="$<TARGET_FILE:minimal-renderer>"
  MINIMAL_RENDERER_FIDELITY="${PROJECT_SOURCE_DIR}/examples/minimal-renderer/fidelity.json"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(diagnose_examples_tests)

# The validate report in headless Chromium.
add_executable(validate_html_browser_test validate/html_browser_test.cpp)
target_link_libraries(validate_html_browser_test PRIVATE shadecheck::validate
  shadecheck::warnings shadecheck::sanitizers shadecheck::allocator)
target_compile_definitions(validate_html_browser_test PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
add_test(NAME validate.report_in_headless_chromium COMMAND validate_html_browser_test)
set_tests_properties(validate.report_in_headless_chromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 300)

# Blender (Cycles) as a reference: real renders, so Blender must be installed
# (exit 77 = skipped only with SHADECHECK_ALLOW_SKIP=1). Each test case runs
# one Blender process for all its scenes, since Blender takes seconds to start.
add_executable(blender_tests
  reference/povray_support.cpp
  blender/planes_test.cpp
  blender/facts_test.cpp
  blender/specular_test.cpp
  blender/spheres_test.cpp
  blender/meshes_test.cpp
  blender/bounds_test.cpp
  blender/hostile_test.cpp
  blender/runner_test.cpp
  blender/process_tree_test.cpp
  blender/cli_blender_test.cpp
  blender/exporter_test.cpp
  blender/batch_test.cpp
)
target_link_libraries(blender_tests PRIVATE shadecheck::reference shadecheck::renderer fmt::fmt
  nlohmann_json::nlohmann_json shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
add_dependencies(blender_tests shadecheck)
target_compile_definitions(blender_tests PRIVATE
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(blender_tests PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 400)

# OpenGL fixed-function lighting (Mesa llvmpipe) as a reference: real draws
# through the GL worker, so EGL and llvmpipe must be installed (exit 77 =
# skipped only with SHADECHECK_ALLOW_SKIP=1).
add_executable(gl_tests
  reference/povray_support.cpp
  gl/facts_test.cpp
  gl/builtin_test.cpp
  gl/runner_test.cpp
  gl/validate_gl_test.cpp
  gl/batch_test.cpp
)
target_link_libraries(gl_tests PRIVATE shadecheck::validate shadecheck::reference shadecheck::renderer
  fmt::fmt OpenImageIO::OpenImageIO shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers
  shadecheck::allocator)
add_dependencies(gl_tests shadecheck shadecheck-gl-worker)
target_compile_definitions(gl_tests PRIVATE
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>"
  SHADECHECK_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(gl_tests PROPERTIES SKIP_RETURN_CODE 77)

# shadecheck installed (cmake --install to a temporary prefix) and used from a
# scratch project through find_package(shadecheck) and
# shadecheck_add_validation (tests/package/package_test.py; docs/ci.md). It
# installs what `all` builds: the command, the GL worker, the watchdog and the plugin.
add_test(NAME package.install_find_package_and_validate
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/package/package_test.py
          --build ${PROJECT_BINARY_DIR} --source ${PROJECT_SOURCE_DIR}
          --cmake ${CMAKE_COMMAND} --ctest ${CMAKE_CTEST_COMMAND} --generator ${CMAKE_GENERATOR})
set_tests_properties(package.install_find_package_and_validate
  PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)

# The mutation bench's snippets still occur exactly once each (bench/mutation_score.py --check).
add_test(NAME bench.mutants_apply COMMAND python3 ${PROJECT_SOURCE_DIR}/bench/mutation_score.py --check --source ${PROJECT_SOURCE_DIR})
# Its scratch copy restores a file an interrupted run left mutated with a new time stamp.
add_test(NAME bench.mutation_copy_rebuilds_restored_files
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/bench/sync_tree_test.py)

# A test name with ';' becomes two ctest entries that run no test case (CMake
# splits lists at ';'): refuse such names.
add_test(NAME tests.names_have_no_semicolon
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_test_names.py ${CMAKE_CURRENT_SOURCE_DIR})

# The layers of docs/design.md: no #include crosses them (compare/ uses only util/, ...).
add_test(NAME tests.layers_are_respected
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.py ${PROJECT_SOURCE_DIR})

# Every .h/.cpp formatted as .clang-format says (`make format` applies it).
add_test(NAME tests.code_is_formatted
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_format.py ${PROJECT_SOURCE_DIR})

# The fuzzers of fuzz/ (a clang-14 build of their own), each over its
# regression inputs and then for 45 s from the seed corpus: no crash, leak,
# undefined behaviour, timeout (10 s) or 2 GB of memory.
add_test(NAME "fuzz: the scene loader and the OBJ/MTL importer run clean for 45 s each"
  COMMAND sh ${PROJECT_SOURCE_DIR}/fuzz/run.sh ${CMAKE_BINARY_DIR}/fuzz 45)
set_tests_properties("fuzz: the scene loader and the OBJ/MTL importer run clean for 45 s each"
  PROPERTIES TIMEOUT 1200)

# The example renderer (examples/minimal-renderer): against native raytrace on
# the built-in scenes, its planted mistakes, and its independence from
# shadecheck's code (docs/your-renderer.md, "The example renderer").
add_executable(examples_tests examples/minimal_renderer_test.cpp)
target_link_libraries(examples_tests PRIVATE shadecheck::renderer shadecheck::exporters
  shadecheck::util shadecheck_catch_main shadecheck::warnings shadecheck::sanitizers)
target_include_directories(examples_tests PRIVATE ${PROJECT_SOURCE_DIR})
add_dependencies(examples_tests minimal-renderer)
target_compile_definitions(examples_tests PRIVATE
  MINIMAL_RENDERER="$<TARGET_FILE:minimal-renderer>"
  MINIMAL_RENDERER_FIDELITY="${PROJECT_SOURCE_DIR}/examples/minimal-renderer/fidelity.json"
  EXAMPLES_TEST_SCENES="${CMAKE_CURRENT_SOURCE_DIR}/examples/scenes"
  SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
catch_discover_tests(examples_tests)
add_test(NAME examples.independent_of_shadecheck
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/check_independent.py ${PROJECT_SOURCE_DIR})
add_test(NAME examples.independence_check_finds_planted_offences
  COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/examples/check_independent.py --self-test)
add_test(NAME examples.build_standalone
  COMMAND ${CMAKE_COMMAND} -DSOURCE=${PROJECT_SOURCE_DIR}
    -DBINARY=${CMAKE_CURRENT_BINARY_DIR}/examples-standalone
    -P ${CMAKE_CURRENT_SOURCE_DIR}/examples/build_standalone.cmake)
