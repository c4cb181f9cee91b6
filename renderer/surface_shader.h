#pragma once
/// Turns a visible-surface result into a pixel: the one shading path that the
/// rasterizer and the ray tracer share. Flat evaluates the equation once per
/// face (at its centroid, with the face normal), Gouraud at the vertices and
/// interpolates, Phong interpolates normals and positions and evaluates per
/// pixel. Analytic shapes are always evaluated per pixel.
///
/// Shadows: flat and Gouraud keep the ambient term and each light's direct
/// term apart (per face, per vertex), interpolate each, and take the shadow
/// term S per pixel: I = ambient + Σ S(P)·direct_l. Without shadows this is
/// exactly the interpolated total colour.
///
/// Two-sided lighting on meshes follows the side of the triangle that is seen
/// (as OpenGL's two-sided lighting does): where the eye sees a triangle's back
/// (Ng·V < 0) its shading normals are negated, whole. The interpolated normal
/// is not flipped pixel by pixel, so a silhouette triangle whose vertex
/// normals turn away from the eye keeps a continuous shading (POV-Ray flips
/// per pixel instead; the difference is confined to silhouette pixels).
#include <algorithm>
#include <span>
#include <vector>

#include "renderer/shadows.h"
#include "renderer/surface_hit.h"
#include "renderer/world.h"

namespace shadecheck::renderer {

struct PixelSample {
    Color rgb = Color::Zero();    ///< linear, depth cue applied
    double depth = 0;             ///< view-axis depth
    Vec3 normal = Vec3::Zero();   ///< shading normal, facing the viewer
    std::uint32_t object_id = 0;  ///< object index + 1; 0 is background
};

class SurfaceShader {
  public:
    /// Precomputes flat face terms and Gouraud vertex terms (in parallel),
    /// for the faces, and the vertices on the seen side, that `visible` hits
    /// (the visibility buffer the shader will be asked about); for every face
    /// and vertex, both sides, when `visible` is empty. `shadows` may be null
    /// (every light visible).
    SurfaceShader(const World& world, const ShadowOracle* shadows = nullptr,
                  std::span<const SurfaceHit> visible = {});
    /// The sample at pixel (i, j) (column, row from the top); its camera ray
    /// is formed only where a sphere needs it.
    PixelSample shade(const SurfaceHit& hit, int i, int j) const;
    /// The colour shade() gives a pixel that hits nothing.
    const Color& background() const { return m_world.scene().background; }

    /// The batch path (shade_batch.cpp): the largest batch shade_batch takes.
    static constexpr int kBatch = 64;
    /// The index (into World::meshes()) of the mesh holding triangle
    /// `primitive` when shade_batch serves it (a Phong mesh with one material),
    /// else −1 (spheres, flat and Gouraud meshes, per-face materials).
    /// Asked once per pixel: a binary search over the served meshes' ranges
    /// (in primitive order, as World numbers them).
    int batch_mesh(std::uint32_t primitive) const {
        const auto r =
            std::upper_bound(m_batch.begin(), m_batch.end(), primitive,
                             [](std::uint32_t p, const BatchRange& b) { return p < b.end; });
        return r != m_batch.end() && primitive >= r->first ? r->mesh : -1;
    }
    /// The samples shade() gives for `n` ≤ kBatch hits on triangles of mesh
    /// `mesh` (batch_mesh() of each), bit for bit, computed a step at a time
    /// over the whole batch.
    void shade_batch(int mesh, const SurfaceHit* const* hits, int n, PixelSample* out) const;

  private:
    /// Ambient and per-light direct terms, stride 1 + lights, for faces
    /// (flat) or vertices / triangle corners (Gouraud), front and back side.
    struct MeshTerms {
        std::vector<Color> front, back;
        bool per_corner = false;
    };
    /// `needed` per triangle: kFront and/or kBack for the side the eye sees
    /// (flat uses any bit), or empty for every triangle and both sides.
    MeshTerms precompute(const MeshInstance& inst, const std::vector<std::uint8_t>& needed) const;
    static constexpr std::uint8_t kFront = 1, kBack = 2;
    PixelSample shade_triangle(const MeshInstance& mesh, const MeshTerms& terms, std::uint32_t tri,
                               double b1, double b2) const;
    PixelSample shade_sphere(const SphereInstance& sphere, const Ray& primary, double t) const;
    /// I + Σ over lights of S·direct(l) (renderer/illumination.h's
    /// sum_lights), S from the oracle for shadowed lights at P on
    /// `primitive`, Ng its seen-side geometric normal.
    template <class Direct>
    Color add_lights(const Color& I, const Vec3& P, const Vec3& Ng, std::uint32_t primitive,
                     const Direct& direct) const;
    /// S for light l at P on `primitive` (1 for an unshadowed light or no oracle).
    double visibility(std::size_t l, const Vec3& P, const Vec3& Ng, std::uint32_t primitive) const {
        return m_shadows && m_world.scene().lights[l].shadows
                   ? m_shadows->visibility(l, P, Ng, primitive)
                   : 1.0;
    }
    Color finish(const Color& I, double depth) const;

    /// Primitives [first, end) of a mesh that shade_batch serves.
    struct BatchRange {
        std::uint32_t first, end;
        int mesh;
    };

    const World& m_world;
    const ShadowOracle* m_shadows;
    std::vector<BatchRange> m_batch;
    std::size_t m_stride;
    std::vector<MeshTerms> m_terms;  ///< per World::meshes() entry
};

/// Writes the ambient term and each light's unshadowed direct term (1 + L
/// colours) at P with a normal N the caller has oriented; a zero or
/// non-finite N gives zero direct terms.
void evaluate_terms(const World& world, const scene::Material& material, const Vec3& P,
                    const Vec3& N, Color* out);

/// The whole unshadowed equation at P with an oriented normal N.
Color evaluate_at(const World& world, const scene::Material& material, const Vec3& P,
                  const Vec3& N);

/// +1 when the viewer sees the front of triangle `tri` (the side its
/// counter-clockwise normal points to), −1 when it sees the back.
double seen_side(const World& world, const scene::TriangleMesh& mesh, std::uint32_t tri);

}  // namespace shadecheck::renderer
