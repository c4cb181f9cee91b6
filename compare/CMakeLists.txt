# shadecheck::compare — metrics, masks, error maps, gates and reports. It
# depends on no other shadecheck part (DESIGN.md): images in, verdicts out.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)

add_library(shadecheck_compare STATIC
  error.cpp
  image.cpp
  colour.cpp
  sha256.cpp
  plane.cpp
  metrics.cpp
  ssim.cpp
  flip.cpp
  diagnostics.cpp
  masks.cpp
  gates.cpp
  compare.cpp
  error_maps.cpp
  png_writer.cpp
  report_text.cpp
  report_json.cpp
  report_html.cpp
  report_junit.cpp
)
add_library(shadecheck::compare ALIAS shadecheck_compare)
target_include_directories(shadecheck_compare PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_compare
  PUBLIC TBB::tbb
  PRIVATE OpenImageIO::OpenImageIO Eigen3::Eigen fmt::fmt nlohmann_json::nlohmann_json
          OpenSSL::Crypto shadecheck::warnings shadecheck::sanitizers)
