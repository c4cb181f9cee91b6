#pragma once
/// Turns a visible-surface result into a pixel: the one shading path that the
/// rasterizer and the ray tracer share. Flat evaluates the equation once per
/// face (at its centroid, with the face normal), Gouraud at the vertices and
/// interpolates the colours, Phong interpolates normals and positions and
/// evaluates per pixel. Analytic shapes are always evaluated per pixel.
#include <vector>

#include "renderer/world.h"

namespace shadecheck::renderer {

/// The surface seen through one pixel center: a triangle with the weights
/// (b1, b2) of its vertices 1 and 2, or a sphere at ray parameter t.
struct SurfaceHit {
    std::uint32_t primitive = kNoPrimitive;
    double b1 = 0, b2 = 0;
    double t = 0;
};

struct PixelSample {
    Color rgb = Color::Zero();  ///< linear, depth cue applied
    double depth = 0;           ///< view-axis depth
    Vec3 normal = Vec3::Zero(); ///< shading normal, facing the viewer
    std::uint32_t object_id = 0;  ///< object index + 1; 0 is background
};

class SurfaceShader {
public:
    /// Precomputes flat face colours and Gouraud vertex colours (in parallel).
    explicit SurfaceShader(const World& world);
    /// `primary` is the pixel's camera ray (used for spheres).
    PixelSample shade(const SurfaceHit& hit, const Ray& primary) const;

    /// Colour evaluations made while precomputing (a cost measure).
    std::size_t precomputed_evaluations() const { return m_evaluations; }

private:
    struct MeshColours {
        std::vector<Color> face;    ///< flat: one per triangle
        std::vector<Color> vertex;  ///< gouraud: one per vertex, or three per triangle
        bool per_corner = false;
    };
    PixelSample shade_triangle(const MeshInstance& mesh, const MeshColours& colours,
                               std::uint32_t tri, double b1, double b2) const;
    PixelSample shade_sphere(const SphereInstance& sphere, const Ray& primary, double t) const;
    Color finish(const Color& I, double depth) const;

    const World& m_world;
    std::vector<MeshColours> m_colours;  ///< per World::meshes() entry
    std::size_t m_evaluations = 0;
};

/// Evaluates the equation at a point with a (not necessarily unit) normal,
/// flipped to face the viewer. Shared by the shading modes and `auto`.
Color evaluate_at(const World& world, const scene::Material& material, const Vec3& P,
                  const Vec3& N);

/// The geometric (face) normal of a triangle, unit; zero for a degenerate one.
Vec3 face_normal(const scene::TriangleMesh& mesh, std::uint32_t tri);

}  // namespace shadecheck::renderer
