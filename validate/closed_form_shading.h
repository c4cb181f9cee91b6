#pragma once
/// The closed-form checks of flat and Gouraud shading. POV-Ray and Cycles
/// interpolate normals, so they cannot check Gouraud shading (they are
/// compared with native "as Phong"), and they shade a flat face per pixel,
/// so they check native flat only within a derived bound. These checks
/// evaluate each mode from its definition, apart from the renderer's shading
/// path, for every pixel whose primary ray (the ray tracer's visibility) hits
/// a mesh shaded that way:
///
/// - flat: the unshadowed equation (renderer/illumination.h, evaluate_at)
///   once per face, at its centroid, with the face normal turned to the side
///   the eye sees;
/// - Gouraud: the unshadowed equation at each of the triangle's three
///   vertices with that vertex's own normal (the face normal where the mesh
///   has none), negated when the eye sees the triangle's back, and the three
///   colours weighted by the hit's barycentric coordinates;
///
/// depth cue applied at the pixel's depth. They catch what the shared path
/// could get wrong without the references seeing it: a vertex lit with
/// another vertex's normal, swapped weights, the wrong side, a face lit at a
/// corner instead of its centroid, one mode in place of the other.
#include <array>
#include <cstdint>
#include <vector>

#include "compare/image.h"
#include "renderer/camera.h"
#include "renderer/render.h"
#include "scene/scene.h"

namespace shadecheck::validate {

struct ClosedFormShading {
    scene::Shading mode = scene::Shading::gouraud;  ///< flat or gouraud
    /// RGB, the scene's size, valid where `covered`; 0 elsewhere until
    /// fill_uncovered() copies a native render's values there.
    compare::Image image;
    std::vector<std::uint8_t> covered;  ///< 1 where a mesh shaded `mode` is seen
    std::size_t pixels = 0;             ///< covered pixels
};

/// The closed-form images of the meshes of `s`, one per mode (flat, then
/// gouraud) that some mesh uses as the renderer resolves the scene's and the
/// objects' shading; empty when no mesh is shaded flat or Gouraud. Without
/// shadows (shadows are checked by the references): compare with a native
/// raytrace without shadows.
std::vector<ClosedFormShading> closed_form_shading(const scene::Scene& s);

/// A pixel position on a triangle, from the definitions: the affine
/// (screen-space) weights λ' of raster position (x, y) in the triangle's
/// projected vertices, which the classic scan-line Gouraud interpolates
/// colours with, and the camera-space depths z of its vertices, from which
/// the perspective-correct weights are λ_k = (λ'_k / z_k) / Σ_j λ'_j / z_j.
struct ScreenWeights {
    std::array<Vec2, 3> raster;  ///< the vertices on screen, raster units
    std::array<double, 3> z;     ///< their camera-space depths
    std::array<double, 3> screen;
    /// Twice the projected triangle's signed area; 0 when it is seen edge-on
    /// (the weights are then not finite).
    double den = 0;
    std::array<double, 3> perspective() const;
    /// How far (x, y) lies outside the projected triangle, in pixels (0 inside).
    double outside() const;
};
ScreenWeights screen_weights(const renderer::CameraModel& camera, const std::array<Vec3, 3>& world,
                             double x, double y);

/// Copies `native`'s values into the pixels `form` does not cover (they are
/// not compared: they only keep the error maps quiet there).
void fill_uncovered(ClosedFormShading& form, const renderer::Render& native);

}  // namespace shadecheck::validate
