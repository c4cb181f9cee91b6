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
/// interpolated normal at a facet point q is exactly the radial direction of
/// q, and every facet point lies in the shell r − depth ≤ |q − c| ≤ r.
/// Along each camera ray Blender therefore shades, with the same V, a point
/// q at most the ray's reach into that shell beyond the true hit p, with the
/// true radial normal of q. The equation evaluated exactly at q (for every t
/// of that reach, on a grid) against its value at p, plus what the 16-bit
/// custom normals add (kCustomNormalTurn), bounds |Blender − native| at p;
/// the bound is the largest over the pixels validate calls interior (those
/// whose 3×3 neighbourhood's rays all hit the sphere), each evaluated at its
/// own ray. Nearer the silhouette the ray may hit the sphere but miss the
/// mesh, or the reverse.
#include <optional>

#include "scene/scene.h"

namespace shadecheck::exporters::blender {

inline constexpr double kSphereTolerancePixels = 0.05;
inline constexpr int kSphereMaxRings = 512;
/// How far Blender's stored custom normal can turn, radians: half a step of
/// each of the two 16-bit angles it is stored as (BKE unit_float_to_short:
/// alpha over [0, pi], beta over [0, 2 pi]), added.
inline constexpr double kCustomNormalTurn =
    0.5 * 3.14159265358979323846 / 32767 + 0.5 * 2 * 3.14159265358979323846 / 32767;
/// Cycles' shadow_terminator_geometry_offset for sphere meshes: without it a
/// facet's shadow ray near the terminator hits its neighbours.
inline constexpr double kSphereTerminatorOffset = 0.1;

struct SphereTessellation {
    int rings = 0, segments = 0;
    double depth = 0;         ///< world units, the largest facet depth below the sphere
    double depth_pixels = 0;  ///< depth in pixels at the sphere's nearest point
    /// Pixels whose 3×3 neighbourhood's rays all hit the sphere (where the
    /// shading bound is evaluated, each at its own ray).
    int interior_pixels = 0;
    /// |Blender − native| (absolute, image units) on those pixels;
    /// empty when the object's transform is not a similarity (an ellipsoid).
    std::optional<double> shading_bound;
    scene::TriangleMesh world;  ///< the mesh in world space (scene axes)
};

SphereTessellation tessellate_sphere(const scene::Scene& s, int object_index);

/// The largest depth below a sphere of radius r of any triangle of `m` (whose
/// vertices lie on it): r − √(r² − ρ²) for each triangle's planar circumradius ρ.
double facet_depth(const scene::TriangleMesh& m, double r);

}  // namespace shadecheck::exporters::blender
