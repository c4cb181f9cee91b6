#pragma once
/// Turns a visible-surface result into a pixel: the one shading path that the
/// rasterizer and the ray tracer share. Flat evaluates the equation once per
/// face (at its centroid, with the face normal), Gouraud at the vertices and
/// interpolates the colours, Phong interpolates normals and positions and
/// evaluates per pixel. Analytic shapes are always evaluated per pixel.
///
/// Two-sided lighting on meshes follows the side of the triangle that is seen
/// (as OpenGL's two-sided lighting does): where the eye sees a triangle's back
/// (Ng·V < 0) its shading normals are negated, whole. The interpolated normal
/// is not flipped pixel by pixel, so a silhouette triangle whose vertex
/// normals turn away from the eye keeps a continuous shading (POV-Ray flips
/// per pixel instead; the difference is confined to silhouette pixels).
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
        std::vector<Color> vertex;  ///< gouraud: one per vertex, or three per triangle,
                                    ///< lit from the front (the vertex normal as given)
        std::vector<Color> vertex_back;  ///< the same lit with the normals negated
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

/// Evaluates the equation at a point with a normal N (not necessarily unit)
/// that the caller has oriented; a zero or non-finite N leaves only the
/// ambient term. Shared by the shading modes and `auto`.
Color evaluate_at(const World& world, const scene::Material& material, const Vec3& P,
                  const Vec3& N);

/// +1 when the viewer sees the front of triangle `tri` (the side its
/// counter-clockwise normal points to), −1 when it sees the back.
double seen_side(const World& world, const scene::TriangleMesh& mesh, std::uint32_t tri);

/// The geometric (face) normal of a triangle, unit; zero for a degenerate one.
Vec3 face_normal(const scene::TriangleMesh& mesh, std::uint32_t tri);

}  // namespace shadecheck::renderer
