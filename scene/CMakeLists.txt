add_library(shadecheck_scene STATIC
  error.cpp
  scene.cpp
  mesh.cpp
  transform.cpp
  tessellate.cpp
  teapot.cpp
  teapot_data.cpp
  obj_import.cpp
  loader.cpp
  json_reader.cpp
)
add_library(shadecheck::scene ALIAS shadecheck_scene)
target_include_directories(shadecheck_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(shadecheck_scene
  PUBLIC Eigen3::Eigen shadecheck::util
  PRIVATE nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader fmt::fmt
          shadecheck::warnings shadecheck::sanitizers)
