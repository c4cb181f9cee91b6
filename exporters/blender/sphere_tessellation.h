#pragma once
/// How finely an analytic sphere is tessellated for Blender, and how far the
/// result can then differ from the native analytic sphere (internal to
/// exporters/blender).
///
/// Screen-space bound: every point of the UV mesh lies within `depth` world
/// units inside the sphere (each flat triangle lies in its circumscribed disk,
/// at most r − √(r² − ρ²) below the surface for circumradius ρ), and
/// depth × (pixels per world unit at the sphere's nearest point) ≤
/// kSphereTolerancePixels. Rings and segments (segments = 2·rings) are the
/// fewest that meet it.
///
/// Shading bound: the vertices are c + r·n with radial normals n, so the
/// interpolated normal at a facet point P is exactly the radial direction of
/// P; Blender therefore shades, along each camera ray, a point P at most
/// t ≤ depth/cos α (α between ray and normal) from the true hit P*, with the
/// true radial normal of P. The change of the equation's value over that move
/// (normal turns by ≤ t·sin α/(r − depth), L and V by ≤ t/distance, f_att by
/// its slope over t) bounds |Blender − native| on pixels whose native N·V ≥
/// kSphereMinCosine (nearer the silhouette the ray may hit the sphere but
/// miss the mesh, or the reverse).
#include <optional>

#include "scene/scene.h"

namespace shadecheck::exporters::blender {

inline constexpr double kSphereTolerancePixels = 0.05;
inline constexpr double kSphereMinCosine = 0.3;
inline constexpr int kSphereMaxRings = 512;
/// Cycles' shadow_terminator_geometry_offset for sphere meshes: without it a
/// facet's shadow ray near the terminator hits its neighbours.
inline constexpr double kSphereTerminatorOffset = 0.1;

struct SphereTessellation {
    int rings = 0, segments = 0;
    double depth = 0;         ///< world units, the largest facet depth below the sphere
    double depth_pixels = 0;  ///< depth in pixels at the sphere's nearest point
    /// |Blender − native| (absolute, image units) where N·V ≥ kSphereMinCosine;
    /// empty when the object's transform is not a similarity (an ellipsoid).
    std::optional<double> shading_bound;
    scene::TriangleMesh world;  ///< the mesh in world space (scene axes)
};

SphereTessellation tessellate_sphere(const scene::Scene& s, int object_index);

/// The largest depth below a sphere of radius r of any triangle of `m` (whose
/// vertices lie on it): r − √(r² − ρ²) for each triangle's planar circumradius ρ.
double facet_depth(const scene::TriangleMesh& m, double r);

}  // namespace shadecheck::exporters::blender
