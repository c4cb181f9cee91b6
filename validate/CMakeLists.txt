# shadecheck::validate — the main job: the suite, fidelity-aware verdicts, the
# reference cache, the reports, speed against accuracy, the failure atlas.
# It ties every other part together (cli stays thin).
add_library(shadecheck_validate STATIC
  records.cpp
  renderers.cpp
  cache.cpp
  compare_step.cpp
  gate_plan.cpp
  gate_map.cpp
  closed_form_shading.cpp
  scene_job.cpp
  diagnose.cpp
  reference_batch.cpp
  coverage.cpp
  chart.cpp
  chart_svg.cpp
  atlas.cpp
  run.cpp
  merge.cpp
  files.cpp
  item_store.cpp
  reports.cpp
  report_json.cpp
  report_junit.cpp
  report_summary.cpp
  report_html.cpp
)
add_library(shadecheck::validate ALIAS shadecheck_validate)
shadecheck_embed_web(shadecheck_validate web/report.css shadecheck::validate::web
                     validate/web/web_assets.h report_style)
shadecheck_embed_web(shadecheck_validate web/report.js shadecheck::validate::web
                     validate/web/web_assets.h report_script)
target_include_directories(shadecheck_validate PUBLIC ${PROJECT_SOURCE_DIR})
# Blender support comes with exporters/blender and reference/blender (issue #5);
# without them the Blender renderer is a loud skip, never a pass.
if(EXISTS ${PROJECT_SOURCE_DIR}/reference/blender.h AND EXISTS ${PROJECT_SOURCE_DIR}/exporters/blender/exporter.h)
  set(SHADECHECK_HAVE_BLENDER 1)
else()
  set(SHADECHECK_HAVE_BLENDER 0)
  message(STATUS "shadecheck: no reference/blender.h: validate reports Blender as 'support not built'")
endif()
target_compile_definitions(shadecheck_validate PRIVATE SHADECHECK_HAVE_BLENDER=${SHADECHECK_HAVE_BLENDER})
target_link_libraries(shadecheck_validate
  PUBLIC shadecheck::reference shadecheck::exporters shadecheck::renderer shadecheck::scene
         shadecheck::compare nlohmann_json::nlohmann_json
  PRIVATE fmt::fmt Threads::Threads shadecheck::warnings shadecheck::sanitizers)

# The pages' JavaScript and CSS (compare/web, validate/web) linted: eslint and
# python3-cssutils from Debian (Makefile PACKAGES), with planted errors caught.
if(SHADECHECK_TESTS)
  enable_testing()
  add_test(NAME web.lint
           COMMAND sh ${PROJECT_SOURCE_DIR}/compare/web/lint.sh ${PROJECT_SOURCE_DIR}
                   ${CMAKE_CURRENT_BINARY_DIR}/web-lint-scratch)
endif()
