#include "renderer/raytrace/bvh.h"

#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cassert>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>

#include "renderer/parallel.h"
#include "renderer/raytrace/triangle.h"

namespace shadecheck::renderer::raytrace {

namespace {

constexpr int kBins = 16;
constexpr std::uint32_t kMaxLeaf = 4;
/// Below this many primitives a subtree is built on the calling thread.
constexpr std::uint32_t kParallelBuild = 4096;
/// From this depth on, splits halve the primitive count (object median), so
/// no tree is deeper than kMedianDepth + 33 whatever the input.
constexpr int kMedianDepth = 64;
constexpr int kStackSize = 128;
static_assert(kStackSize > kMedianDepth + 33);
/// Relative widening of a ray–box interval: a few ulps more than the rounding
/// of (bound − o)·(1/d), so a box is never culled by rounding (pbrt's 2γ₃).
constexpr double kSlack = 8 * std::numeric_limits<double>::epsilon();
constexpr double kMiss = std::numeric_limits<double>::infinity();
constexpr float kFloatMax = std::numeric_limits<float>::max();
constexpr float kFloatInf = std::numeric_limits<float>::infinity();

constexpr float kFloatMin = std::numeric_limits<float>::min();  // smallest normal

/// A float ≤ x and a float ≥ x (x finite), the nearest ones except that
/// subnormal results are moved outward to 0 or ±FLT_MIN: subnormal operands
/// would slow every box test that reads them.
float round_down(double x) {
    if (x > double(kFloatMax)) return kFloatMax;
    if (x < -double(kFloatMax)) return -kFloatInf;
    float f = float(x);
    if (double(f) > x) f = std::nextafter(f, -kFloatInf);
    if (f != 0 && std::abs(f) < kFloatMin) f = f > 0 ? 0.0f : -kFloatMin;
    return f;
}
float round_up(double x) {
    if (x > double(kFloatMax)) return kFloatInf;
    if (x < -double(kFloatMax)) return -kFloatMax;
    float f = float(x);
    if (double(f) < x) f = std::nextafter(f, kFloatInf);
    if (f != 0 && std::abs(f) < kFloatMin) f = f < 0 ? 0.0f : kFloatMin;
    return f;
}

/// Float bounds; empty when lo > hi.
struct Box {
    float lo[3] = {kFloatInf, kFloatInf, kFloatInf};
    float hi[3] = {-kFloatInf, -kFloatInf, -kFloatInf};

    void grow(const Box& b) {
        for (int a = 0; a < 3; ++a)
            lo[a] = std::min(lo[a], b.lo[a]), hi[a] = std::max(hi[a], b.hi[a]);
    }
    void grow(const float p[3]) {
        for (int a = 0; a < 3; ++a) lo[a] = std::min(lo[a], p[a]), hi[a] = std::max(hi[a], p[a]);
    }
    /// Half the surface area (the SAH's measure); 0 for an empty box, +∞ for an unbounded one.
    double half_area() const {
        if (lo[0] > hi[0]) return 0;
        const double dx = double(hi[0]) - lo[0], dy = double(hi[1]) - lo[1],
                     dz = double(hi[2]) - lo[2];
        return dx * dy + dy * dz + dz * dx;
    }
};

/// One primitive as the build sees it: bounds, centroid (finite), World id.
struct PrimRef {
    Box box;
    float c[3];
    std::uint32_t id;
};

/// Rounds double bounds outward; false when they are not finite.
bool make_ref(const Vec3& lo, const Vec3& hi, std::uint32_t id, PrimRef& ref) {
    if (!lo.allFinite() || !hi.allFinite()) return false;
    for (int a = 0; a < 3; ++a) {
        ref.box.lo[a] = round_down(lo[a]);
        ref.box.hi[a] = round_up(hi[a]);
        const double c = 0.5 * lo[a] + 0.5 * hi[a];
        ref.c[a] = float(std::clamp(c, -double(kFloatMax), double(kFloatMax)));
    }
    ref.id = id;
    return true;
}

/// Every primitive of the world, in World order, non-finite ones dropped.
std::vector<PrimRef> gather(const World& world, std::size_t& skipped) {
    std::vector<PrimRef> refs(world.primitive_count());
    for (const MeshInstance& m : world.meshes()) {
        const auto& pos = m.mesh.positions;
        parallel_chunks(std::size_t(0), m.mesh.triangles.size(), kItemGrain, [&](std::size_t t) {
            const auto& tri = m.mesh.triangles[t];
            PrimRef& ref = refs[m.first_primitive + t];
            ref.id = kNoPrimitive;
            if (tri[0] >= pos.size() || tri[1] >= pos.size() || tri[2] >= pos.size()) return;
            const Vec3 &a = pos[tri[0]], &b = pos[tri[1]], &c = pos[tri[2]];
            make_ref(a.cwiseMin(b).cwiseMin(c), a.cwiseMax(b).cwiseMax(c),
                     m.first_primitive + std::uint32_t(t), ref);
        });
    }
    for (const SphereInstance& s : world.spheres()) {
        const Eigen::AlignedBox3d b = s.geometry.bounds();
        PrimRef& ref = refs[s.primitive];
        ref.id = kNoPrimitive;
        make_ref(b.min(), b.max(), s.primitive, ref);
    }
    const auto end = std::remove_if(refs.begin(), refs.end(),
                                    [](const PrimRef& r) { return r.id == kNoPrimitive; });
    skipped = std::size_t(refs.end() - end);
    refs.erase(end, refs.end());
    return refs;
}

/// A range of primitives with its bounds and the bounds of its centroids.
struct Range {
    std::uint32_t begin = 0, end = 0;
    Box box, centroids;

    std::uint32_t count() const { return end - begin; }
    void add(const PrimRef& r) { box.grow(r.box), centroids.grow(r.c); }
};

Range bound(const std::vector<PrimRef>& refs, std::uint32_t begin, std::uint32_t end) {
    Range r{begin, end, {}, {}};
    for (std::uint32_t k = begin; k < end; ++k) r.add(refs[k]);
    return r;
}

/// Top-down binned-SAH builder writing into a preallocated node array; the
/// two children of a node are allocated together, so subtrees can be built
/// concurrently. Each node costs one binning pass (all three axes) and one
/// partitioning pass, which also bounds the two halves.
class Builder {
  public:
    Builder(std::vector<PrimRef>& refs, Bvh::Node* nodes) : m_refs(refs), m_nodes(nodes) {}

    void build(std::uint32_t node, const Range& r, int depth) {
        Bvh::Node& n = m_nodes[node];
        for (int a = 0; a < 3; ++a) n.bounds[0][a] = r.box.lo[a], n.bounds[1][a] = r.box.hi[a];
        if (r.count() <= kMaxLeaf) {
            n.index = r.begin;
            n.count = r.count();
            m_leaves.fetch_add(1, std::memory_order_relaxed);
            update_depth(depth);
            return;
        }
        Range left, right;
        split(r, depth, left, right);
        const std::uint32_t child = m_next.fetch_add(2, std::memory_order_relaxed);
        n.index = child;
        n.count = 0;
        auto build_left = [&] { build(child, left, depth + 1); };
        auto build_right = [&] { build(child + 1, right, depth + 1); };
        if (r.count() >= kParallelBuild) {
            tbb::parallel_invoke(build_left, build_right);
        } else {
            build_left();
            build_right();
        }
    }

    std::uint32_t nodes_used() const { return m_next.load(); }
    std::size_t leaves() const { return m_leaves.load(); }
    int max_depth() const { return m_max_depth.load(); }

  private:
    struct Bin {
        Box box;
        std::uint32_t count = 0;
    };
    /// Maps a centroid coordinate on one axis to its bin.
    struct Binning {
        double lo = 0, scale = 0;  ///< scale = 0: the axis has no extent
        int operator()(float c) const {
            const double x = (double(c) - lo) * scale;
            return x >= kBins ? kBins - 1 : (x > 0 ? int(x) : 0);
        }
    };
    struct Split {
        double cost = kMiss;
        int axis = -1, bin = 0;
    };

    void split(const Range& r, int depth, Range& left, Range& right) {
        Binning binning[3];
        for (int a = 0; a < 3; ++a) {
            const double extent = double(r.centroids.hi[a]) - r.centroids.lo[a];
            if (extent > 0 && std::isfinite(extent))
                binning[a] = {r.centroids.lo[a], kBins / extent};
        }
        const Split best = depth < kMedianDepth ? sah(r, binning) : Split{};
        if (best.axis >= 0 && partition(r, binning[best.axis], best, left, right)) return;
        median_split(r, left, right);
    }

    /// The cheapest SAH split (cost = Σ half area × count) over all axes.
    Split sah(const Range& r, const Binning binning[3]) const {
        std::array<std::array<Bin, kBins>, 3> bins;
        for (std::uint32_t k = r.begin; k < r.end; ++k) {
            const PrimRef& ref = m_refs[k];
            for (int a = 0; a < 3; ++a) {
                Bin& b = bins[std::size_t(a)][std::size_t(binning[a](ref.c[a]))];
                b.box.grow(ref.box);
                ++b.count;
            }
        }
        Split best;
        for (int a = 0; a < 3; ++a) {
            if (binning[a].scale == 0) continue;
            const auto& bn = bins[std::size_t(a)];
            // Right-to-left sweep: the cost of everything above each plane.
            std::array<double, kBins> right_cost{};
            Box acc;
            std::uint32_t count = 0;
            for (int b = kBins - 1; b > 0; --b) {
                acc.grow(bn[std::size_t(b)].box);
                count += bn[std::size_t(b)].count;
                right_cost[std::size_t(b)] = count ? acc.half_area() * count : kMiss;
            }
            acc = Box{};
            count = 0;
            for (int b = 0; b + 1 < kBins; ++b) {
                acc.grow(bn[std::size_t(b)].box);
                count += bn[std::size_t(b)].count;
                if (count == 0) continue;
                const double cost = acc.half_area() * count + right_cost[std::size_t(b) + 1];
                if (cost < best.cost) best = {cost, a, b};
            }
        }
        return best;
    }

    /// Moves bins ≤ best.bin to the front, bounding both halves on the way;
    /// false when one half would be empty.
    bool partition(const Range& r, const Binning& binning, const Split& best, Range& left,
                   Range& right) {
        const int a = best.axis;
        auto goes_left = [&](const PrimRef& p) { return binning(p.c[a]) <= best.bin; };
        left = {r.begin, r.begin, {}, {}};
        right = {r.end, r.end, {}, {}};
        std::uint32_t i = r.begin, j = r.end;
        for (;;) {
            while (i < j && goes_left(m_refs[i])) left.add(m_refs[i++]);
            while (i < j && !goes_left(m_refs[j - 1])) right.add(m_refs[--j]);
            if (i >= j) break;
            std::swap(m_refs[i], m_refs[j - 1]);
            left.add(m_refs[i++]);
            right.add(m_refs[--j]);
        }
        left.end = right.begin = i;
        return i > r.begin && i < r.end;
    }

    /// Halves the range at the median centroid of the widest centroid axis.
    void median_split(const Range& r, Range& left, Range& right) {
        int a = 0;
        for (int k = 1; k < 3; ++k)
            if (double(r.centroids.hi[k]) - r.centroids.lo[k] >
                double(r.centroids.hi[a]) - r.centroids.lo[a])
                a = k;
        const std::uint32_t mid = r.begin + r.count() / 2;
        std::nth_element(m_refs.begin() + r.begin, m_refs.begin() + mid, m_refs.begin() + r.end,
                         [a](const PrimRef& x, const PrimRef& y) { return x.c[a] < y.c[a]; });
        left = bound(m_refs, r.begin, mid);
        right = bound(m_refs, mid, r.end);
    }

    void update_depth(int depth) {
        int seen = m_max_depth.load(std::memory_order_relaxed);
        while (depth > seen && !m_max_depth.compare_exchange_weak(seen, depth)) {
        }
    }

    std::vector<PrimRef>& m_refs;
    Bvh::Node* m_nodes;
    std::atomic<std::uint32_t> m_next{1};
    std::atomic<std::size_t> m_leaves{0};
    std::atomic<int> m_max_depth{0};
};

/// A ray prepared for box tests: 1/d with zero components as +0 (so 1/d = +∞
/// and the sign picks the near bound consistently) and the near bound per axis.
struct RayBox {
    double o[3], inv[3];
    int near[3];

    explicit RayBox(const Ray& ray) {
        for (int a = 0; a < 3; ++a) {
            o[a] = ray.o[a];
            inv[a] = 1.0 / (ray.d[a] == 0 ? 0.0 : ray.d[a]);
            near[a] = inv[a] < 0 ? 1 : 0;
        }
    }
};

/// Entry distance of the ray into the node's box within [t0, t1], or kMiss.
/// A NaN slab (origin on a bound plane with d = 0 on that axis) leaves the
/// interval unchanged: the comparisons are written so that NaN loses.
inline double entry(const Bvh::Node& n, const RayBox& r, double t0, double t1) {
    for (int a = 0; a < 3; ++a) {
        const double tn = (double(n.bounds[r.near[a]][a]) - r.o[a]) * r.inv[a];
        const double tf = (double(n.bounds[1 - r.near[a]][a]) - r.o[a]) * r.inv[a];
        t0 = tn > t0 ? tn : t0;
        t1 = tf < t1 ? tf : t1;
    }
    t0 -= std::abs(t0) * kSlack;
    t1 += std::abs(t1) * kSlack;
    return t0 <= t1 ? t0 : kMiss;
}

}  // namespace

Bvh::Bvh(const World& world) {
    const auto start = std::chrono::steady_clock::now();
    m_first_sphere = world.triangle_count();
    for (const SphereInstance& s : world.spheres()) m_spheres.push_back(s.geometry);

    std::vector<PrimRef> refs = gather(world, m_stats.skipped);
    const auto n = std::uint32_t(refs.size());
    m_stats.primitives = n;
    if (n > 0) {
        // At most 2n − 1 nodes; left uninitialised until built, then copied.
        const auto nodes = std::make_unique_for_overwrite<Node[]>(2 * std::size_t(n) - 1);
        Builder builder(refs, nodes.get());
        builder.build(0, bound(refs, 0, n), 0);
        m_nodes.assign(nodes.get(), nodes.get() + builder.nodes_used());
        m_stats.leaves = builder.leaves();
        m_stats.max_depth = builder.max_depth();
    }
    m_stats.nodes = m_nodes.size();

    // Leaf order: primitive ids and a copy of each triangle's vertices.
    m_primitives.resize(n);
    m_triangles.resize(n);
    parallel_chunks(std::uint32_t(0), n, std::uint32_t(kItemGrain), [&](std::uint32_t slot) {
        const std::uint32_t id = refs[slot].id;
        m_primitives[slot] = id;
        if (id >= m_first_sphere) return;
        const PrimitiveRef ref = world.resolve(id);
        const auto& tri = ref.mesh->mesh.triangles[ref.triangle];
        const auto& pos = ref.mesh->mesh.positions;
        m_triangles[slot] = {pos[tri[0]], pos[tri[1]], pos[tri[2]]};
    });
    m_stats.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

bool Bvh::intersect_slot(std::uint32_t slot, const Ray& ray, const TriangleRay& tri_ray,
                         double t_min, double& t_max, SurfaceHit* hit) const {
    const std::uint32_t id = m_primitives[slot];
    if (id >= m_first_sphere) {
        const auto t = m_spheres[id - m_first_sphere].intersect(ray, t_min, t_max);
        if (!t) return false;
        t_max = *t;
        if (hit) *hit = {id, 0, 0, *t};
        return true;
    }
    const Triangle& tri = m_triangles[slot];
    const auto h = tri_ray.intersect(tri.p0, tri.p1, tri.p2, t_min, t_max);
    if (!h) return false;
    t_max = h->t;
    if (hit) *hit = {id, h->b1, h->b2, h->t};
    return true;
}

template <bool kAnyHit>
bool Bvh::traverse(const Ray& ray, double t_min, double t_max, std::uint32_t skip,
                   SurfaceHit* hit) const {
    if (m_nodes.empty() || !(t_min < t_max) || !ray.o.allFinite() || !ray.d.allFinite())
        return false;
    const TriangleRay tri_ray(ray);
    bool found = false;
    // Tests a leaf's primitives; true when an any-hit query is answered.
    const auto leaf = [&](const Node& n) {
        for (std::uint32_t s = n.index; s < n.index + n.count; ++s) {
            if (m_primitives[s] == skip) continue;
            if (intersect_slot(s, ray, tri_ray, t_min, t_max, hit)) {
                if constexpr (kAnyHit) return true;
                found = true;
            }
        }
        return false;
    };
    // A one-leaf tree (a few primitives): the root's box test would only cost.
    if (m_nodes[0].count > 0) return leaf(m_nodes[0]) || found;
    const RayBox rb(ray);
    if (entry(m_nodes[0], rb, t_min, t_max) == kMiss) return false;
    struct Pending {
        std::uint32_t node;
        double t;  // entry distance when pushed
    };
    Pending stack[kStackSize];
    int top = 0;
    std::uint32_t current = 0;
    for (;;) {
        const Node& n = m_nodes[current];
        if (n.count > 0) {
            if (leaf(n)) return true;
        } else {
            // Visit the child the ray enters first; keep the other for later.
            const double ta = entry(m_nodes[n.index], rb, t_min, t_max);
            const double tb = entry(m_nodes[n.index + 1], rb, t_min, t_max);
            const bool a_first = ta <= tb;
            const double t_near = a_first ? ta : tb, t_far = a_first ? tb : ta;
            if (t_near != kMiss) {
                if (t_far != kMiss) {
                    assert(top < kStackSize);
                    stack[top++] = {a_first ? n.index + 1 : n.index, t_far};
                }
                current = a_first ? n.index : n.index + 1;
                continue;
            }
        }
        // Pop the next subtree that may still hold a nearer hit.
        for (;;) {
            if (top == 0) return found;
            const Pending p = stack[--top];
            if (p.t <= t_max) {
                current = p.node;
                break;
            }
        }
    }
}

std::optional<SurfaceHit> Bvh::closest_hit(const Ray& ray, double t_min, double t_max) const {
    SurfaceHit hit;
    if (!traverse<false>(ray, t_min, t_max, kNoPrimitive, &hit)) return std::nullopt;
    return hit;
}

bool Bvh::any_hit(const Ray& ray, double t_min, double t_max, std::uint32_t skip) const {
    return traverse<true>(ray, t_min, t_max, skip, nullptr);
}

}  // namespace shadecheck::renderer::raytrace
