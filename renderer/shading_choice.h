#pragma once
/// `auto` shading (docs/design.md, "Principles": `auto` shading reports its choice): the cheapest
/// method whose error stays within tolerance for this mesh, this camera and these lights.
#include <string>

#include "renderer/world.h"

namespace shadecheck::renderer {

struct AutoShading {
    scene::Shading shading;
    std::string reason;
};

/// Largest colour difference (absolute, linear) from per-pixel Phong that
/// `auto` accepts for Gouraud, relative to max(1, brightest sample).
inline constexpr double kAutoGouraudTolerance = 1e-3;

/// - flat, when it is exact: the mesh is faceted (no vertex normals, or all
///   equal to the face normals), the camera is orthographic and every light is
///   directional, so the equation is constant across each face;
/// - gouraud, when interpolating vertex colours stays within
///   kAutoGouraudTolerance of per-pixel Phong on a 5×5 barycentric grid of
///   every triangle (so no highlight is narrower than a triangle);
/// - phong otherwise.
AutoShading choose_shading(const World& world, const MeshInstance& mesh);

}  // namespace shadecheck::renderer
