#pragma once
/// The ray tracer's acceleration structure: a bounding volume hierarchy over
/// every primitive of a World (the triangles of all its meshes and its
/// spheres), numbered as World numbers them (MeshInstance::first_primitive +
/// triangle index, SphereInstance::primitive).
///
/// Build: binned surface-area heuristic (16 bins per axis, on centroids),
/// leaves of at most 4 primitives, subtrees built in parallel with TBB.
/// Primitives with a non-finite vertex (or a sphere with non-finite bounds)
/// are left out: no ray can hit them (the watertight triangle test rejects them too).
/// Zero-area triangles stay in and are never hit.
///
/// Layout: 32-byte nodes, world-space bounds stored as floats rounded outward
/// (so a node always contains its primitives); the two children of an inner
/// node are adjacent. Leaves index a reordered primitive array that holds a
/// copy of each triangle's world-space vertices, so the Bvh does not refer
/// back to the World once built.
///
/// Traversal: iterative with a fixed-size stack (no allocation per ray),
/// children visited nearest entry first, box tests in double precision with
/// the interval widened by a few ulps so that no hit is culled by rounding.
/// Queries are const and safe to call from many threads at once.
#include <cstdint>
#include <optional>
#include <vector>

#include "renderer/geometry.h"
#include "renderer/surface_hit.h"
#include "renderer/world.h"

namespace shadecheck::renderer::raytrace {

class TriangleRay;

struct BvhStats {
    std::size_t primitives = 0;  ///< primitives in the tree
    std::size_t skipped = 0;     ///< primitives left out (non-finite geometry)
    std::size_t nodes = 0;       ///< inner nodes + leaves
    std::size_t leaves = 0;
    int max_depth = 0;         ///< edges from the root to the deepest leaf
    double build_seconds = 0;  ///< wall-clock time of the constructor
};

class Bvh {
  public:
    /// Builds over `world`'s primitives (world space). The Bvh keeps copies
    /// of what it needs; `world` may be destroyed afterwards.
    explicit Bvh(const World& world);

    /// The nearest hit along a world-space ray with t in (t_min, t_max),
    /// t measured in units of |ray.d| (the ray parameter, for every primitive).
    /// Triangles fill (primitive, b1, b2, t) with b1, b2 the barycentric
    /// weights of vertices 1 and 2 (TriangleHit's
    /// convention, no back-face culling; computed by the watertight test of
    /// raytrace/triangle.h); spheres fill (primitive, 0, 0, t) with
    /// SphereGeometry::intersect.
    /// Empty on a miss or for a non-finite ray.
    std::optional<SurfaceHit> closest_hit(const Ray& ray, double t_min, double t_max) const;

    /// Whether any primitive other than `skip` is hit with t in (t_min, t_max)
    /// (shadow rays: `skip` is the primitive the ray leaves from).
    bool any_hit(const Ray& ray, double t_min, double t_max,
                 std::uint32_t skip = kNoPrimitive) const;

    BvhStats stats() const { return m_stats; }

    /// 32 bytes: world-space bounds (bounds[0] the low corner, bounds[1] the
    /// high one; floats rounded outward), then either the first child (inner
    /// node, `count` = 0; children at `index` and `index` + 1) or the first
    /// primitive slot (leaf, `count` slots from `index`, 1 ≤ count ≤ 4).
    struct Node {
        float bounds[2][3];
        std::uint32_t index;
        std::uint32_t count;
    };
    static_assert(sizeof(Node) == 32);

  private:
    /// A triangle's world-space vertices, in leaf order.
    struct Triangle {
        Vec3 p0, p1, p2;
    };
    template <bool kAnyHit>
    bool traverse(const Ray& ray, double t_min, double t_max, std::uint32_t skip,
                  SurfaceHit* hit) const;
    /// Intersects slot `slot` with (t_min, t_max); on a hit narrows t_max.
    bool intersect_slot(std::uint32_t slot, const Ray& ray, const TriangleRay& tri_ray,
                        double t_min, double& t_max, SurfaceHit* hit) const;

    std::vector<Node> m_nodes;                ///< root at 0; empty for an empty world
    std::vector<std::uint32_t> m_primitives;  ///< World primitive id per slot
    std::vector<Triangle> m_triangles;        ///< per slot (unused for sphere slots)
    std::vector<SphereGeometry> m_spheres;    ///< by primitive − m_first_sphere
    std::uint32_t m_first_sphere = 0;         ///< World::triangle_count()
    BvhStats m_stats;
};

}  // namespace shadecheck::renderer::raytrace
