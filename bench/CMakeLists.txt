
# Raster speed: triangles/s and pixels/s on the teapot (issue 2's benchmark).
add_executable(raster_bench raster_bench.cpp)
target_link_libraries(raster_bench PRIVATE shadecheck::renderer fmt::fmt shadecheck::warnings)
