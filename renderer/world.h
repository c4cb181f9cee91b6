#pragma once
/// A scene made ready to render: geometry in world space, shading modes
/// resolved per object, one numbering of primitives shared by every method.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "renderer/camera.h"
#include "renderer/geometry.h"
#include "renderer/surface_hit.h"
#include "scene/scene.h"

namespace shadecheck::renderer {

/// How Gouraud colours are interpolated across a triangle (docs/renderer.md,
/// "Screen-space Gouraud"). `perspective`: with the perspective-correct
/// weights λ of the point seen (linear in 1/z on screen), as OpenGL does.
/// `screen`: with the weights λ' of the pixel centre's 2D position in the
/// triangle's projected vertices, affine on screen: the classic incremental
/// scan-line Gouraud of the lecture notes. They are related by
/// λ_i = (λ'_i/z_i) / Σ_j λ'_j/z_j, z_i the vertices' view depths, so they are
/// the same for an orthographic camera, where every w is 1.
enum class GouraudInterpolation { perspective, screen };

/// A mesh object's triangles in world space, with the shading mode it uses.
struct MeshInstance {
    int object = 0;  ///< index into Scene::objects
    scene::TriangleMesh mesh;
    /// face_normal(mesh, t) per triangle (unit, or zero for a degenerate one),
    /// computed once: the shader reads one per mesh pixel.
    std::vector<Vec3> face_normals;
    scene::Shading shading = scene::Shading::phong;  ///< flat, gouraud or phong
    std::uint32_t first_primitive = 0;               ///< global index of triangle 0
    bool analytic = false;                           ///< a plane or box: evaluated per pixel
};

struct SphereInstance {
    int object = 0;
    SphereGeometry geometry;
    std::uint32_t primitive = 0;
};

/// What shading an object got and why (the `auto` report).
struct ShadingChoice {
    int object = 0;
    std::string shape;
    scene::Shading requested = scene::Shading::phong;
    scene::Shading used = scene::Shading::phong;
    std::string reason;
};

/// Resolves a primitive index into its mesh and triangle or its sphere.
struct PrimitiveRef {
    const MeshInstance* mesh = nullptr;
    std::uint32_t triangle = 0;
    const SphereInstance* sphere = nullptr;
};

class World {
  public:
    /// `shading` is the requested mode for meshes (objects' own `shading` wins).
    World(const scene::Scene& scene, scene::Shading shading,
          GouraudInterpolation gouraud = GouraudInterpolation::perspective);

    const scene::Scene& scene() const { return m_scene; }
    const CameraModel& camera() const { return m_camera; }
    const std::vector<MeshInstance>& meshes() const { return m_meshes; }
    const std::vector<SphereInstance>& spheres() const { return m_spheres; }
    const std::vector<ShadingChoice>& choices() const { return m_choices; }
    /// Input that was repaired or left out, one line each (zero or non-finite
    /// vertex normals, non-finite vertices, zero-area triangles).
    const std::vector<std::string>& warnings() const { return m_warnings; }
    std::uint32_t triangle_count() const { return m_triangle_count; }
    std::uint32_t primitive_count() const {
        return m_triangle_count + std::uint32_t(m_spheres.size());
    }
    /// World-space axis-aligned bounds of everything drawn: the union of the
    /// finite mesh positions and of the finite SphereGeometry::bounds().
    /// Empty (isEmpty()) for a world with no finite geometry.
    const Eigen::AlignedBox3d& bounds() const { return m_bounds; }

    GouraudInterpolation gouraud_interpolation() const { return m_gouraud; }
    /// Whether visibility hands shading the screen-space weights λ' of
    /// triangle `t` of `mesh` (SurfaceHit::b1, b2) rather than the
    /// perspective-correct ones: for `screen` interpolation, a perspective
    /// camera, a Gouraud mesh, and all three vertices at view depth ≥ near
    /// (a triangle reaching before the near plane has no projected triangle
    /// to take affine weights in: it keeps the perspective-correct ones).
    /// The rasterizer, the ray tracer and the shader all ask this.
    bool screen_weights(const MeshInstance& mesh, std::uint32_t t) const {
        return m_gouraud == GouraudInterpolation::screen &&
               mesh.shading == scene::Shading::gouraud && !m_camera.orthographic() &&
               vertices_beyond_near(mesh, t);
    }
    /// The perspective-correct weights (b1, b2) of the point whose
    /// screen-space weights on triangle `t` are (s1, s2):
    /// λ_i = (λ'_i/z_i) / Σ_j λ'_j/z_j.
    void perspective_from_screen(const MeshInstance& mesh, std::uint32_t t, double s1, double s2,
                                 double& b1, double& b2) const;

    PrimitiveRef resolve(std::uint32_t primitive) const;
    /// The material of a triangle (OBJ/MTL per-face materials) or of an object.
    const scene::Material& material(const MeshInstance& mesh, std::uint32_t triangle) const;
    const scene::Material& material_of_object(int object) const;

  private:
    bool vertices_beyond_near(const MeshInstance& mesh, std::uint32_t t) const;

    const scene::Scene& m_scene;
    CameraModel m_camera;
    std::vector<MeshInstance> m_meshes;
    std::vector<SphereInstance> m_spheres;
    std::vector<ShadingChoice> m_choices;
    std::vector<std::string> m_warnings;
    std::uint32_t m_triangle_count = 0;
    Eigen::AlignedBox3d m_bounds;
    GouraudInterpolation m_gouraud = GouraudInterpolation::perspective;
};

}  // namespace shadecheck::renderer
