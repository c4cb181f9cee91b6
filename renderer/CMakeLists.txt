add_library(shadecheck_renderer STATIC
  illumination.cpp
  camera.cpp
  geometry.cpp
  world.cpp
  shading_choice.cpp
  surface_shader.cpp
  shade_batch.cpp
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
# The batch shader's loops overlap (and vectorise) only at -O3, with sqrt
# inlined and both sides of a select evaluated. None of these flags changes a
# value: nothing reads errno or the floating-point exception flags, and FMA
# contraction stays off, so its results are the scalar path's bit for bit.
set_source_files_properties(shade_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
