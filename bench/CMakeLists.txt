
# Raster speed: triangles/s and pixels/s on the teapot (issue 2's benchmark).
add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE shadecheck::renderer fmt::fmt shadecheck::warnings shadecheck::allocator)

# Ray-tracing speed: BVH build, primary and shadow rays/s, time per ray against triangle count,
# and the same rays through Embree side by side (issue 19).
add_executable(raytrace_bench raytrace_bench.cpp)
# Embree (libembree-dev) is a benchmark-only dependency: the bench traces the
# same rays through it; nothing else links it.
find_package(embree 3.13 REQUIRED)
target_link_libraries(raytrace_bench PRIVATE shadecheck::renderer embree TBB::tbb fmt::fmt
  shadecheck::warnings)

# Comparison speed: a 2048x2048 EXR pair through every metric (issue 6's benchmark).
add_executable(compare_bench compare_bench.cpp)
target_link_libraries(compare_bench PRIVATE shadecheck::compare OpenImageIO::OpenImageIO fmt::fmt shadecheck::warnings shadecheck::allocator)

# POV-Ray against native raster and raytrace: render-only and whole-process times, ratios (issue 4).
# Links the allocator the shadecheck command ships with, so that native times
# are the command's (glibc's malloc would fault every large buffer in again).
add_executable(povray_bench povray_bench.cpp closed_form.cpp)
target_link_libraries(povray_bench PRIVATE shadecheck::reference shadecheck::renderer TBB::tbb
  fmt::fmt shadecheck::warnings shadecheck::allocator)
target_compile_definitions(povray_bench PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes"
  SHADECHECK_BINARY="$<TARGET_FILE:shadecheck>")
add_dependencies(povray_bench shadecheck)

# Blender Cycles beside native and POV-Ray per built-in scene: render-only and whole-process times (issue 5).
add_executable(blender_bench blender_bench.cpp)
target_link_libraries(blender_bench PRIVATE shadecheck::reference shadecheck::renderer TBB::tbb
  fmt::fmt shadecheck::warnings shadecheck::allocator)
target_compile_definitions(blender_bench PRIVATE SHADECHECK_SCENES="${PROJECT_SOURCE_DIR}/scenes")
