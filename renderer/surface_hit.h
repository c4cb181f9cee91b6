#pragma once
/// The record that visibility (the rasterizer, the ray tracer's BVH) hands
/// to shading: which primitive a pixel's center sees, and where on it.
#include <cstdint>
#include <limits>

namespace shadecheck::renderer {

/// The primitive index of "nothing was hit".
inline constexpr std::uint32_t kNoPrimitive = std::numeric_limits<std::uint32_t>::max();

/// The surface seen through one pixel center: a triangle with the weights
/// (b1, b2) of its vertices 1 and 2, or a sphere; t is the ray parameter
/// (required for spheres). Primitives are numbered as World numbers them.
struct SurfaceHit {
    std::uint32_t primitive = kNoPrimitive;
    double b1 = 0, b2 = 0;
    double t = 0;
};

}  // namespace shadecheck::renderer
