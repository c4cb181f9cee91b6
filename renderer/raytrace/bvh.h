#pragma once
/// The ray tracer's acceleration structure: a bounding volume hierarchy over
/// every primitive of a World (the triangles of all its meshes and its
/// spheres), numbered as World numbers them (MeshInstance::first_primitive +
/// triangle index, SphereInstance::primitive).
///
/// Build: binned surface-area heuristic (16 bins per axis, on centroids),
/// split down to leaves of at most 2 primitives, subtrees built in parallel
/// with TBB; the binary tree is then collapsed into 4-wide nodes (each node
/// takes the children of its largest inner children until it has four; a
/// subtree of at most 4 primitives becomes one leaf, split again only into a
/// node's spare lanes).
/// Primitives with a non-finite vertex (or a sphere with non-finite bounds)
/// are left out: no ray can hit them (the watertight triangle test rejects them too).
/// Zero-area triangles stay in and are never hit.
///
/// Layout: 128-byte nodes holding the boxes of their (up to) four children
/// side by side, world-space floats rounded outward (so a box always
/// contains its primitives). Leaves index a reordered slot array that holds
/// a copy of each triangle's world-space vertices, so the Bvh does not refer
/// back to the World once built.
///
/// Traversal: iterative with a fixed-size stack (no allocation per ray);
/// the four boxes of a node are tested at once in float (SSE), the ray's
/// origin rounded outward and each interval widened by more than the
/// rounding of the test, so that a box holding a hit is never culled; rays
/// or worlds outside the range where that bound holds (coordinates beyond
/// 2^60, direction components beyond 2^±60, t_min < 0) take the same tree
/// with the double-precision box test. The closest hit visits children
/// nearest entry first; any-hit visits the far side of each node's split
/// first, without sorting, and stops at the first hit. Triangle hits come
/// from the watertight test in double (raytrace/triangle.h), so t and the
/// barycentric weights do not depend on the tree.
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
    std::size_t nodes = 0;       ///< of the binary tree built first: inner nodes + leaves
    std::size_t leaves = 0;
    int max_depth = 0;           ///< of the binary tree: edges from the root to the deepest leaf
    std::size_t wide_nodes = 0;  ///< 4-wide nodes the binary tree collapsed into (0: one leaf)
    std::size_t bytes = 0;       ///< memory held by the Bvh (nodes, slots, vertex copies)
    double build_seconds = 0;    ///< wall-clock time of the constructor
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

    /// Whether a query with this ray and t_min tests boxes in float (else in
    /// double: rays or worlds beyond 2^60, direction components beyond
    /// 2^±60, t_min < 0); a one-leaf tree tests no box. For tests.
    bool float_boxes(const Ray& ray, double t_min) const;

    /// 128 bytes: the boxes of up to four children, bounds[2·axis + side][child]
    /// (side 0 the low bound, 1 the high one; floats rounded outward), then
    /// per child either its node (`count` = 0) or its leaf's slots (`count`
    /// slots from `index`, 1 ≤ count ≤ 4). Children from `children` on are empty.
    struct alignas(64) Node {
        float bounds[6][4];
        std::uint32_t index[4];
        std::uint8_t count[4];
        std::uint8_t children;
        std::uint8_t axis;  ///< children lie in order along it (their first split's axis)
    };
    static_assert(sizeof(Node) == 128);

  private:
    /// One primitive in leaf order: a triangle's world-space vertices (unused
    /// for a sphere) beside its World id, so that a leaf is read in one sweep.
    struct Slot {
        Vec3 p[3];
        std::uint32_t primitive;
    };
    template <bool kAnyHit, int kz, class Boxes>
    bool traverse(const Ray& ray, const TriangleRay& tri_ray, Boxes& boxes, double t_min,
                  double t_max, std::uint32_t skip, SurfaceHit* hit) const;
    template <bool kAnyHit, class Boxes>
    bool dispatch(const Ray& ray, Boxes& boxes, double t_min, double t_max, std::uint32_t skip,
                  SurfaceHit* hit) const;
    template <bool kAnyHit>
    bool query(const Ray& ray, double t_min, double t_max, std::uint32_t skip,
               SurfaceHit* hit) const;
    /// Intersects slot `slot` with (t_min, t_max); on a hit narrows t_max.
    template <int kz>
    bool intersect_slot(const Slot& slot, const Ray& ray, const TriangleRay& tri_ray, double t_min,
                        double& t_max, SurfaceHit* hit) const;

    std::vector<Node> m_nodes;       ///< root at 0; empty for an empty world or a one-leaf tree
    std::uint32_t m_root_count = 0;  ///< slots of a one-leaf tree (no nodes), from slot 0
    bool m_float_boxes = false;      ///< the world's bounds are within the float test's range
    std::vector<Slot> m_slots;
    std::vector<SphereGeometry> m_spheres;  ///< by primitive − m_first_sphere
    std::uint32_t m_first_sphere = 0;       ///< World::triangle_count()
    BvhStats m_stats;
};

}  // namespace shadecheck::renderer::raytrace
