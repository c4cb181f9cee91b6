# shadecheck::compare — metrics, masks, error maps, gates and reports. It
# depends on no other shadecheck part (docs/design.md, "The layers"): images in, verdicts out.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

# A page's JavaScript or CSS (a real file, linted by ctest web.lint) as the C++
# function FUNCTION in NAMESPACE, declared in HEADER, added to TARGET.
# validate/ uses it too (CMake functions are global).
function(shadecheck_embed_web TARGET SOURCE NAMESPACE HEADER FUNCTION)
  get_filename_component(stem ${SOURCE} NAME)
  string(MAKE_C_IDENTIFIER ${stem} id)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/web/${id}.cpp)
  file(RELATIVE_PATH name ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/${SOURCE})
  add_custom_command(
    OUTPUT ${out}
    COMMAND ${CMAKE_COMMAND} -DIN=${CMAKE_CURRENT_SOURCE_DIR}/${SOURCE} -DOUT=${out}
            -DNAME=${name} -DNAMESPACE=${NAMESPACE} -DHEADER=${HEADER} -DFUNCTION=${FUNCTION}
            -P ${PROJECT_SOURCE_DIR}/compare/web/embed_web.cmake
    DEPENDS ${SOURCE} ${PROJECT_SOURCE_DIR}/compare/web/embed_web.cmake
    COMMENT "Embedding ${name}")
  target_sources(${TARGET} PRIVATE ${out})
endfunction()

add_library(shadecheck_compare STATIC
  image.cpp
  colour.cpp
  sha256.cpp
  channel_grid.cpp
  metrics.cpp
  ssim.cpp
  flip.cpp
  diagnostics.cpp
  masks.cpp
  gates.cpp
  compare.cpp
  error_maps.cpp
  diff_image.cpp
  png_writer.cpp
  report_text.cpp
  report_json.cpp
  report_html.cpp
  report_junit.cpp
)
add_library(shadecheck::compare ALIAS shadecheck_compare)
foreach(asset health.js:health_script viewer.js:viewer_script report.css:report_style)
  string(REPLACE ":" ";" parts ${asset})
  list(GET parts 0 file)
  list(GET parts 1 function)
  shadecheck_embed_web(shadecheck_compare web/${file} shadecheck::compare::web
                       compare/web/web_assets.h ${function})
endforeach()
target_include_directories(shadecheck_compare PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_compare
  PUBLIC TBB::tbb shadecheck::util
  PRIVATE Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
          OpenSSL::Crypto shadecheck::warnings shadecheck::sanitizers)
# The per-pixel loops (FLIP's colour math, the filters) vectorise only when
# GCC may inline sqrt and evaluate both sides of a select. Neither flag
# changes a value: nothing here reads errno after a math call or tests the
# floating-point exception flags.
target_compile_options(shadecheck_compare PRIVATE -fno-math-errno -fno-trapping-math)
# No FMA contraction: the AVX2 clones (vector_clones.h) then compute the same
# values as the baseline build, so results do not depend on the machine; and
# FLIP's L_ref − L_test is not contracted as fma(116, fy_ref, −(116·fy_test − 16)),
# which rounds one side only (identical images must differ by exactly 0).
target_compile_options(shadecheck_compare PRIVATE -ffp-contract=off)
