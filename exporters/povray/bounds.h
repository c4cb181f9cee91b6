#pragma once
/// Conservative world-space extents of a scene's geometry, for the choices
/// that depend on where surfaces can be: how far a parallel light's plane
/// must stand back, and which distances an attenuated light can reach.
#include <optional>
#include <vector>

#include "scene/scene.h"

namespace shadecheck::exporters::povray {

using Box3 = Eigen::AlignedBox3d;

/// World-space axis-aligned bounds of every object, in scene order. Spheres
/// are bounded by their transformed object-space cube, other shapes by their
/// transformed triangle vertices: every surface point lies inside.
std::vector<Box3> object_bounds(const scene::Scene& scene);

/// The union of `boxes` (empty box for none).
Box3 scene_bounds(const std::vector<Box3>& boxes);

/// Distances from a point to the geometry: `min` ≤ the distance to the
/// nearest surface point, `max` ≥ the distance to the farthest one.
struct DistanceRange {
    double min = 0;
    double max = 0;
};

/// From the object bounds (min is 0 when p lies inside some box).
DistanceRange distance_range(const std::vector<Box3>& boxes, const Vec3& p);

/// An upper bound of every pixel value the scene can render, in scene units,
/// from the closed form: for each material, Ia·ka·Od plus, for each light,
/// Ip·f_att(d_min)·(kd·Od + ks·Os) (N·L and the highlight are at most 1,
/// shadows only remove light), per channel; the depth cue mixes toward its
/// colour, and a pixel that hits nothing is the background. d_min is each
/// point light's distance to the nearest object's bounds. None when the
/// bound is not finite: an inverse-square light inside some object's bounds,
/// or a value beyond float range. POV-Ray's exposure can come from it
/// instead of a probe render (`reference povray --exposure bound`).
std::optional<double> radiance_bound(const scene::Scene& scene);

}  // namespace shadecheck::exporters::povray
