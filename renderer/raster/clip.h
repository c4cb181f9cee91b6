#pragma once
/// Sutherland–Hodgman clipping of triangles in camera space, carrying the
/// barycentric weights of the original triangle so that every clipped vertex
/// still knows where it lies on it.
#include "renderer/camera.h"

namespace shadecheck::renderer::raster {

struct ClipVertex {
    Vec3 p;  ///< camera space (x right, y up, z view depth)
    Vec3 b;  ///< weights of the original triangle's vertices 0, 1, 2
};

/// A convex polygon of at most kMaxClipVertices vertices.
inline constexpr int kMaxClipVertices = 16;
struct ClipPolygon {
    ClipVertex v[kMaxClipVertices];
    int count = 0;
};

/// The half-spaces a triangle is clipped to: z ≥ near, and a guard band
/// `guard` times the image's half extents wide on each side, so projected
/// coordinates stay within a range the fixed-point rasterizer handles.
struct ClipVolume {
    double near;
    double half_w, half_h;  ///< at unit depth (perspective) or world units (orthographic)
    bool orthographic;
    double guard = 2.0;
};

ClipVolume clip_volume(const CameraModel& camera);

/// Whether the points a, b, c all lie inside the volume (then clip_triangle
/// returns the triangle unchanged).
bool inside_volume(const Vec3& a, const Vec3& b, const Vec3& c, const ClipVolume& volume);

/// Clips triangle (a, b, c) to the volume; returns the polygon (count 0 when
/// nothing is inside, 3 when nothing was cut).
ClipPolygon clip_triangle(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c,
                          const ClipVolume& volume);

}  // namespace shadecheck::renderer::raster
