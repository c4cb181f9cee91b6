#pragma once
/// The closed-form Gouraud check. POV-Ray and Cycles interpolate normals, so
/// they cannot check Gouraud shading (they are compared with native "as
/// Phong"). This check evaluates Gouraud from its definition, apart from the
/// renderer's shading path: for every pixel whose primary ray (the ray
/// tracer's visibility) hits a Gouraud-shaded mesh, the unshadowed equation
/// (renderer/illumination.h, evaluate_at) at each of the triangle's three
/// vertices with that vertex's own normal (the face normal where the mesh has
/// none), negated when the eye sees the triangle's back, and the three
/// colours weighted by the hit's barycentric coordinates; depth cue applied
/// at the pixel's depth. It catches what the shared path could get wrong
/// without the references seeing it: a vertex lit with another vertex's
/// normal, swapped weights, the wrong side, the centroid instead of the
/// vertices.
#include <cstdint>
#include <vector>

#include "compare/image.h"
#include "renderer/render.h"
#include "scene/scene.h"

namespace shadecheck::validate {

/// Whether any mesh object of the scene is shaded Gouraud.
bool has_gouraud(const scene::Scene& s);

struct GouraudReference {
    /// RGB, the scene's size. Outside `covered` it holds `native`'s own values
    /// (not compared: they only keep the error maps quiet there).
    compare::Image image;
    std::vector<std::uint8_t> covered;  ///< 1 where a Gouraud mesh is seen
    std::size_t pixels = 0;             ///< covered pixels
};

/// The closed-form Gouraud image of `s` without shadows (shadows are checked
/// by the references), to be compared with a native raytrace without shadows.
GouraudReference gouraud_closed_form(const scene::Scene& s, const renderer::Render& native);

}  // namespace shadecheck::validate
