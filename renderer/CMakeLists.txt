# The illumination equation's terms (illumination.h), header-only: the
# renderer and the exporters' derived bounds share them, and the exporters
# must not link the renderer.
add_library(shadecheck_illumination INTERFACE)
add_library(shadecheck::illumination ALIAS shadecheck_illumination)
target_link_libraries(shadecheck_illumination INTERFACE shadecheck::scene)

add_library(shadecheck_renderer STATIC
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
  terms.cpp
  display.cpp
  image_io.cpp
)
add_library(shadecheck::renderer ALIAS shadecheck_renderer)
target_link_libraries(shadecheck_renderer
  PUBLIC shadecheck::scene shadecheck::illumination TBB::tbb
  PRIVATE fmt::fmt shadecheck::warnings shadecheck::sanitizers)
# The batch shader's loops overlap (and vectorise) only at -O3, with sqrt
# inlined and both sides of a select evaluated. None of these flags changes a
# value: nothing reads errno or the floating-point exception flags, and FMA
# contraction stays off, so its results are the scalar path's bit for bit.
set_source_files_properties(shade_batch.cpp PROPERTIES
  COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math;-ffp-contract=off")
