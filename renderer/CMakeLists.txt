add_library(shadecheck_renderer STATIC
  illumination.cpp
  camera.cpp
  geometry.cpp
  world.cpp
  shading_choice.cpp
  surface_shader.cpp
  raster/clip.cpp
  raster/rasterizer.cpp
  raster/shadow_map.cpp
  raytrace/triangle.cpp
  raytrace/bvh.cpp
  raytrace/raytracer.cpp
  raytrace/ray_shadows.cpp
  render.cpp
  display.cpp
  image_io.cpp
)
add_library(shadecheck::renderer ALIAS shadecheck_renderer)
target_link_libraries(shadecheck_renderer
  PUBLIC shadecheck::scene TBB::tbb
  PRIVATE OpenImageIO::OpenImageIO fmt::fmt shadecheck::warnings shadecheck::sanitizers)
