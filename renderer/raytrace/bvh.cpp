#include "renderer/raytrace/bvh.h"

#include <tbb/parallel_invoke.h>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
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
/// The builder splits down to leaves of at most kBuildLeaf primitives; the
/// collapse into wide nodes makes a leaf of any subtree of at most kMaxLeaf,
/// and splits such leaves again into the lanes its node has left.
constexpr std::uint32_t kBuildLeaf = 2;
constexpr std::uint32_t kMaxLeaf = 4;
/// Below this many primitives a subtree is built on the calling thread.
constexpr std::uint32_t kParallelBuild = 4096;
/// From this depth on, splits halve the primitive count (object median), so
/// no tree is deeper than kMedianDepth + 33 whatever the input.
constexpr int kMedianDepth = 64;
/// A wide node has at most four children, so a traversal pushes at most three
/// per level of a tree at most kMedianDepth + 33 deep.
constexpr int kStackSize = 3 * (kMedianDepth + 33) + 4;
/// Relative widening of a ray–box interval: a few ulps more than the rounding
/// of (bound − o)·(1/d), so a box is never culled by rounding (pbrt's 2γ₃).
constexpr double kSlack = 8 * std::numeric_limits<double>::epsilon();
/// The float box test's widening: relative, 2^-20 = 16 float ulps (folded
/// into 1/d), and 2^-120 absolute (a product below FLT_MIN loses its
/// relative bound, by at most 2^-150).
constexpr float kFloatSlack = 0x1p-20f;
constexpr float kFloatFloor = 0x1p-120f;
/// The float test's range: coordinates (bounds, ray origin) within ±2^60 and
/// direction components 0 or within 2^±60, so every product (b − o)·(1/d)
/// is below 2^121 and none overflows.
constexpr double kFloatRange = 0x1p60;
constexpr double kMiss = std::numeric_limits<double>::infinity();
constexpr float kFloatMax = std::numeric_limits<float>::max();
constexpr float kFloatInf = std::numeric_limits<float>::infinity();

constexpr float kFloatMin = std::numeric_limits<float>::min();  // smallest normal

/// A float ≤ x and a float ≥ x (x finite), the nearest ones except that
/// subnormal results are moved outward to 0 or ±FLT_MIN: subnormal operands
/// would slow every box test that reads them.
/// The next float above f (f finite, not FLT_MAX), as std::nextafter(f, +∞).
float next_up(float f) {
    if (f == 0) return std::numeric_limits<float>::denorm_min();
    const auto bits = std::bit_cast<std::uint32_t>(f);
    return std::bit_cast<float>(f > 0 ? bits + 1 : bits - 1);
}
float next_down(float f) {
    return -next_up(-f);
}

float round_down(double x) {
    if (x > double(kFloatMax)) return kFloatMax;
    if (x < -double(kFloatMax)) return -kFloatInf;
    float f = float(x);
    if (double(f) > x) f = next_down(f);
    if (f != 0 && std::abs(f) < kFloatMin) f = f > 0 ? 0.0f : -kFloatMin;
    return f;
}
float round_up(double x) {
    if (x > double(kFloatMax)) return kFloatInf;
    if (x < -double(kFloatMax)) return -kFloatMax;
    float f = float(x);
    if (double(f) < x) f = next_up(f);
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

/// A node of the binary tree the builder makes (then collapsed into Bvh::Node):
/// bounds[0] the low corner, bounds[1] the high one; an inner node
/// (`count` = 0) has its children at `index` and `index` + 1, a leaf `count`
/// slots from `index`.
struct BuildNode {
    float bounds[2][3];
    std::uint32_t index;
    std::uint32_t count;
    std::uint32_t first, size;  ///< the subtree's slots (every node)
    std::uint8_t axis;          ///< inner node: the left child lies below the right one on it
};

/// Top-down binned-SAH builder writing into a preallocated node array; the
/// two children of a node are allocated together, so subtrees can be built
/// concurrently. Each node costs one binning pass (all three axes) and one
/// partitioning pass, which also bounds the two halves.
class Builder {
  public:
    Builder(std::vector<PrimRef>& refs, BuildNode* nodes) : m_refs(refs), m_nodes(nodes) {}

    void build(std::uint32_t node, const Range& r, int depth) {
        BuildNode& n = m_nodes[node];
        for (int a = 0; a < 3; ++a) n.bounds[0][a] = r.box.lo[a], n.bounds[1][a] = r.box.hi[a];
        n.first = r.begin;
        n.size = r.count();
        if (r.count() <= kBuildLeaf) {
            n.index = r.begin;
            n.count = r.count();
            m_leaves.fetch_add(1, std::memory_order_relaxed);
            update_depth(depth);
            return;
        }
        Range left, right;
        n.axis = std::uint8_t(split(r, depth, left, right));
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

    /// Splits `r`; returns the axis along which `left` lies below `right`.
    int split(const Range& r, int depth, Range& left, Range& right) {
        Binning binning[3];
        for (int a = 0; a < 3; ++a) {
            const double extent = double(r.centroids.hi[a]) - r.centroids.lo[a];
            if (extent > 0 && std::isfinite(extent))
                binning[a] = {r.centroids.lo[a], kBins / extent};
        }
        // Ranges that fit a leaf are split only to fill a wide node's spare
        // lanes (Collapser): halving them is enough, and spares the binning.
        const Split best = depth < kMedianDepth && r.count() > kMaxLeaf ? sah(r, binning) : Split{};
        if (best.axis >= 0 && partition(r, binning[best.axis], best, left, right)) return best.axis;
        return median_split(r, left, right);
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
    int median_split(const Range& r, Range& left, Range& right) {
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
        return a;
    }

    void update_depth(int depth) {
        int seen = m_max_depth.load(std::memory_order_relaxed);
        while (depth > seen && !m_max_depth.compare_exchange_weak(seen, depth)) {
        }
    }

    std::vector<PrimRef>& m_refs;
    BuildNode* m_nodes;
    std::atomic<std::uint32_t> m_next{1};
    std::atomic<std::size_t> m_leaves{0};
    std::atomic<int> m_max_depth{0};
};

/// Half the surface area of a build node's box (the collapse's measure).
double half_area(const BuildNode& n) {
    Box b;
    for (int a = 0; a < 3; ++a) b.lo[a] = n.bounds[0][a], b.hi[a] = n.bounds[1][a];
    return b.half_area();
}

/// Collapses the binary tree into 4-wide nodes: each wide node takes its
/// binary node's two children, then replaces the inner child of largest area
/// by its two children until it has four (or only leaves). Children keep the
/// binary tree's left-to-right order.
class Collapser {
  public:
    Collapser(const BuildNode* binary, std::vector<Bvh::Node>& out)
        : m_binary(binary), m_out(out) {}

    /// Writes the wide node of inner binary node `b` (and its subtree); returns its index.
    std::uint32_t collapse(std::uint32_t b) {
        std::uint32_t kids[4] = {m_binary[b].index, m_binary[b].index + 1, 0, 0};
        int k = 2;
        while (k < 4) {
            int best = -1;
            double best_area = -1;
            // First the largest subtree too big for a leaf, then (lanes to
            // spare) the largest leaf-sized one that the builder split.
            for (int pass = 0; pass < 2 && best < 0; ++pass) {
                for (int i = 0; i < k; ++i) {
                    const BuildNode& c = m_binary[kids[i]];
                    if (c.count > 0) continue;
                    if (pass == 0 && c.size <= kMaxLeaf) continue;
                    const double area = half_area(c);
                    if (best < 0 || area > best_area) best = i, best_area = area;
                }
            }
            if (best < 0) break;
            const BuildNode& c = m_binary[kids[best]];
            for (int i = k; i > best + 1; --i) kids[i] = kids[i - 1];
            kids[best] = c.index;
            kids[best + 1] = c.index + 1;
            ++k;
        }
        const auto index = std::uint32_t(m_out.size());
        m_out.emplace_back();
        {
            Bvh::Node& n = m_out.back();
            for (int row = 0; row < 6; ++row)
                for (int lane = 0; lane < 4; ++lane)
                    n.bounds[row][lane] = row % 2 ? -kFloatInf : kFloatInf;  // empty
            n.children = std::uint8_t(k);
            n.axis = m_binary[b].axis;
            for (int i = 0; i < 4; ++i) n.index[i] = 0, n.count[i] = 0;
            for (int i = 0; i < k; ++i) {
                const BuildNode& c = m_binary[kids[i]];
                for (int a = 0; a < 3; ++a) {
                    n.bounds[2 * a][i] = c.bounds[0][a];
                    n.bounds[2 * a + 1][i] = c.bounds[1][a];
                }
                const bool leaf = c.size <= kMaxLeaf;
                n.count[i] = std::uint8_t(leaf ? c.size : 0);
                n.index[i] = c.first;  // a leaf's first slot; replaced below for inner nodes
            }
        }
        for (int i = 0; i < k; ++i)
            if (m_binary[kids[i]].size > kMaxLeaf) {
                const std::uint32_t child = collapse(kids[i]);
                m_out[index].index[i] = child;  // m_out may have grown: index again
            }
        return index;
    }

  private:
    const BuildNode* m_binary;
    std::vector<Bvh::Node>& m_out;
};

/// The box test in double, one child at a time: the fallback for rays and
/// worlds outside the float test's range. 1/d with zero components as +0 (so
/// 1/d = +∞ and the sign picks the near bound consistently) and the near
/// bound's row per axis.
class DoubleBoxes {
  public:
    DoubleBoxes(const Ray& ray, double t_min, double t_max) : m_t0(t_min), m_t1(t_max) {
        for (int a = 0; a < 3; ++a) {
            m_o[a] = ray.o[a];
            m_inv[a] = 1.0 / (ray.d[a] == 0 ? 0.0 : ray.d[a]);
            m_near[a] = 2 * a + (m_inv[a] < 0 ? 1 : 0);
        }
    }
    void set_t_max(double t_max) { m_t1 = t_max; }

    /// The children of `n` the ray may hit (bit per child) and a lower bound
    /// of each one's entry distance (for those hit).
    unsigned test(const Bvh::Node& n, float entry[4]) const {
        unsigned mask = 0;
        for (int lane = 0; lane < n.children; ++lane) {
            const double t = entry_of(n, lane);
            if (t == kMiss) continue;
            mask |= 1u << lane;
            entry[lane] = round_down(t);
        }
        return mask;
    }

  private:
    /// Entry distance of the ray into child `lane`'s box within [t0, t1], or
    /// kMiss. A NaN slab (origin on a bound plane with d = 0 on that axis)
    /// leaves the interval unchanged: the comparisons are written so that NaN loses.
    double entry_of(const Bvh::Node& n, int lane) const {
        double t0 = m_t0, t1 = m_t1;
        for (int a = 0; a < 3; ++a) {
            const double tn = (double(n.bounds[m_near[a]][lane]) - m_o[a]) * m_inv[a];
            const double tf = (double(n.bounds[m_near[a] ^ 1][lane]) - m_o[a]) * m_inv[a];
            t0 = tn > t0 ? tn : t0;
            t1 = tf < t1 ? tf : t1;
        }
        t0 -= std::abs(t0) * kSlack;
        t1 += std::abs(t1) * kSlack;
        return t0 <= t1 ? t0 : kMiss;
    }

    double m_o[3], m_inv[3];
    int m_near[3];
    double m_t0, m_t1;
};

/// The four boxes of a node at once in float, for t_min ≥ 0. Conservative:
/// with b a bound, o the ray's origin and d its direction, a slab distance
/// is computed as (b − o′)·(1/d)·(1 ∓ kFloatSlack), o′ the origin rounded to
/// a float on the side that can only make a near distance smaller and a far
/// one larger, the factor below 1 for near distances and above 1 for far
/// ones. Its four roundings ((b − o′), 1/d in double, the scaled 1/d to
/// float, the product: under 5 float ulps in all) are far less than
/// kFloatSlack (16 ulps), so a near distance ≥ 0 comes out below the exact
/// one and a far one ≥ 0 above it; negative ones keep their sign, and with
/// t_min ≥ 0 those cannot decide a box that holds a hit in (t_min, t_max).
/// Products below FLT_MIN lose the relative bound (an absolute error of at
/// most 2^-150), which kFloatFloor covers. t_min is rounded down, t_max up.
/// So every t the exact slab test accepts lies in the float interval, which
/// widens the double test's by far more than its own slack: a box the double
/// test enters is never culled. Valid when |b|, |o| ≤ 2^60 and each d_a is
/// 0 or within 2^±60 (usable()): no product overflows, and the only
/// infinities are those of d_a = 0 (1/d = +∞, with (b − o′) = 0 giving a NaN
/// that leaves the interval unchanged, as in the double test).
class FloatBoxes {
  public:
    static bool usable(const Ray& ray, double t_min) {
        if (!(t_min >= 0)) return false;
        for (int a = 0; a < 3; ++a) {
            const double d = std::abs(ray.d[a]);
            if (!(std::abs(ray.o[a]) <= kFloatRange)) return false;
            if (d != 0 && !(d >= 1 / kFloatRange && d <= kFloatRange)) return false;
        }
        return true;
    }

    FloatBoxes(const Ray& ray, double t_min, double t_max) {
        for (int a = 0; a < 3; ++a) {
            // d = ±0 as +0: 1/d = +∞ and the low bound is the near one.
            const double inv = 1.0 / (ray.d[a] == 0 ? 0.0 : ray.d[a]);
            const bool negative = inv < 0;
            m_near[a] = 2 * a + (negative ? 1 : 0);
            // Near distance (b − o′)/d: o′ ≥ o for d > 0, o′ ≤ o for d < 0.
            const float up = above(ray.o[a]), down = below(ray.o[a]);
            set(m_org_near[a], negative ? down : up);
            set(m_org_far[a], negative ? up : down);
            set(m_inv_near[a], float(inv * (1 - double(kFloatSlack))));
            set(m_inv_far[a], float(inv * (1 + double(kFloatSlack))));
        }
        set(m_t0, below(std::min(t_min, double(kFloatMax))));
        set_t_max(t_max);
    }
    void set_t_max(double t_max) { set(m_t1, above(std::max(t_max, -double(kFloatMax)))); }

    unsigned test(const Bvh::Node& n, float entry[4]) const {
#if defined(__SSE2__)
        __m128 t0 = m_t0.v, t1 = m_t1.v;
        for (int a = 0; a < 3; ++a) {
            const __m128 bn = _mm_load_ps(n.bounds[m_near[a]]);
            const __m128 bf = _mm_load_ps(n.bounds[m_near[a] ^ 1]);
            const __m128 tn = _mm_mul_ps(_mm_sub_ps(bn, m_org_near[a].v), m_inv_near[a].v);
            const __m128 tf = _mm_mul_ps(_mm_sub_ps(bf, m_org_far[a].v), m_inv_far[a].v);
            t0 = _mm_max_ps(tn, t0);  // a NaN tn gives t0
            t1 = _mm_min_ps(tf, t1);
        }
        const __m128 floor = _mm_set1_ps(kFloatFloor);
        t0 = _mm_sub_ps(t0, floor);
        t1 = _mm_add_ps(t1, floor);
        _mm_storeu_ps(entry, t0);
        // Empty lanes (+∞ low bounds, −∞ high ones) give t0 = +∞, t1 = −∞: never hit.
        return unsigned(_mm_movemask_ps(_mm_cmple_ps(t0, t1)));
#else
        unsigned mask = 0;
        for (int lane = 0; lane < n.children; ++lane) {
            float t0 = m_t0.f[0], t1 = m_t1.f[0];
            for (int a = 0; a < 3; ++a) {
                const float tn =
                    (n.bounds[m_near[a]][lane] - m_org_near[a].f[0]) * m_inv_near[a].f[0];
                const float tf =
                    (n.bounds[m_near[a] ^ 1][lane] - m_org_far[a].f[0]) * m_inv_far[a].f[0];
                t0 = tn > t0 ? tn : t0;
                t1 = tf < t1 ? tf : t1;
            }
            t0 -= kFloatFloor;
            t1 += kFloatFloor;
            entry[lane] = t0;
            if (t0 <= t1) mask |= 1u << lane;
        }
        return mask;
#endif
    }

  private:
    /// A float ≥ x and a float ≤ x, without branches (x ≤ FLT_MAX, resp.
    /// x ≥ −FLT_MAX, or ±∞): x is moved by more than half a float ulp plus
    /// half the subnormal spacing before rounding to nearest.
    static double margin(double x) {
        return std::abs(x) * 0x1p-22 + 0x1p-140;
    }
    static float above(double x) {
        return float(x + margin(x));
    }
    static float below(double x) {
        return float(x - margin(x));
    }

    /// A float in all four lanes.
    union alignas(16) Splat {
#if defined(__SSE2__)
        __m128 v;
#endif
        float f[4];
    };
    /// One 16-byte store (four 4-byte ones would stall the 16-byte load that
    /// reads them back).
    static void set(Splat& s, float x) {
#if defined(__SSE2__)
        s.v = _mm_set1_ps(x);
#else
        for (float& f : s.f) f = x;
#endif
    }

    Splat m_org_near[3], m_org_far[3], m_inv_near[3], m_inv_far[3], m_t0, m_t1;
    int m_near[3];
};

}  // namespace

Bvh::Bvh(const World& world) {
    const auto start = std::chrono::steady_clock::now();
    m_first_sphere = world.triangle_count();
    for (const SphereInstance& s : world.spheres()) m_spheres.push_back(s.geometry);

    std::vector<PrimRef> refs = gather(world, m_stats.skipped);
    const auto n = std::uint32_t(refs.size());
    m_stats.primitives = n;
    if (n > 0) {
        // At most 2n − 1 nodes; left uninitialised until built.
        const auto binary = std::make_unique_for_overwrite<BuildNode[]>(2 * std::size_t(n) - 1);
        Builder builder(refs, binary.get());
        const Range all = bound(refs, 0, n);
        builder.build(0, all, 0);
        m_stats.nodes = builder.nodes_used();
        m_stats.leaves = builder.leaves();
        m_stats.max_depth = builder.max_depth();
        if (binary[0].size <= kMaxLeaf) {
            m_root_count = binary[0].size;
        } else {
            // Each wide node replaces at least one inner binary node.
            m_nodes.reserve(m_stats.nodes - m_stats.leaves);
            Collapser(binary.get(), m_nodes).collapse(0);
            m_nodes.shrink_to_fit();
        }
        m_float_boxes = true;
        for (int a = 0; a < 3; ++a)
            m_float_boxes = m_float_boxes && std::abs(all.box.lo[a]) <= kFloatRange &&
                            std::abs(all.box.hi[a]) <= kFloatRange;
    }
    m_stats.wide_nodes = m_nodes.size();

    // Leaf order: primitive ids and a copy of each triangle's vertices.
    m_slots.resize(n);
    parallel_chunks(std::uint32_t(0), n, std::uint32_t(kItemGrain), [&](std::uint32_t slot) {
        const std::uint32_t id = refs[slot].id;
        m_slots[slot].primitive = id;
        if (id >= m_first_sphere) {
            for (Vec3& v : m_slots[slot].p) v = Vec3::Zero();
            return;
        }
        const PrimitiveRef ref = world.resolve(id);
        const auto& tri = ref.mesh->mesh.triangles[ref.triangle];
        const auto& pos = ref.mesh->mesh.positions;
        for (int k = 0; k < 3; ++k) m_slots[slot].p[k] = pos[tri[std::size_t(k)]];
    });
    m_stats.bytes = m_nodes.capacity() * sizeof(Node) + m_slots.capacity() * sizeof(Slot) +
                    m_spheres.capacity() * sizeof(SphereGeometry);
    m_stats.build_seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

template <int kz>
bool Bvh::intersect_slot(const Slot& slot, const Ray& ray, const TriangleRay& tri_ray, double t_min,
                         double& t_max, SurfaceHit* hit) const {
    const std::uint32_t id = slot.primitive;
    if (id >= m_first_sphere) {
        const auto t = m_spheres[id - m_first_sphere].intersect(ray, t_min, t_max);
        if (!t) return false;
        t_max = *t;
        if (hit) *hit = {id, 0, 0, *t};
        return true;
    }
    // kz < 0: the permutation is chosen here (a one-leaf tree).
    std::optional<TriangleHit> h;
    if constexpr (kz < 0) {
        h = tri_ray.intersect(slot.p[0], slot.p[1], slot.p[2], t_min, t_max);
    } else {
        h = tri_ray.intersect_axis<kz>(slot.p[0], slot.p[1], slot.p[2], t_min, t_max);
    }
    if (!h) return false;
    t_max = h->t;
    if (hit) *hit = {id, h->b1, h->b2, h->t};
    return true;
}

template <bool kAnyHit, int kz, class Boxes>
bool Bvh::traverse(const Ray& ray, const TriangleRay& tri_ray, Boxes& boxes, double t_min,
                   double t_max, std::uint32_t skip, SurfaceHit* hit) const {
    bool found = false;
    // Tests a leaf's primitives; true when an any-hit query is answered.
    const auto leaf = [&](std::uint32_t first, std::uint32_t count) {
        // Triangles whose edge signs already reject them, two at a time.
        unsigned pass = ~0u;
        if (count > 1) {
            const Slot* sl = &m_slots[first];
            pass = tri_ray.edge_test_pair<kz>(sl[0].p, sl[1].p);
            if (count > 2)
                pass |= tri_ray.edge_test_pair<kz>(sl[2].p, sl[count > 3 ? 3 : 2].p) << 2;
        }
        for (std::uint32_t s = first; s < first + count; ++s) {
            if (m_slots[s].primitive == skip) continue;
            if (!(pass >> (s - first) & 1) && m_slots[s].primitive < m_first_sphere) continue;
            if (intersect_slot<kz>(m_slots[s], ray, tri_ray, t_min, t_max, hit)) {
                if constexpr (kAnyHit) return true;
                found = true;
                boxes.set_t_max(t_max);
            }
        }
        return false;
    };
    // A subtree still to visit: a node (count = 0) or a leaf, and a lower
    // bound of the distance at which the ray enters its box.
    struct Pending {
        std::uint32_t index, count;
        float t;
    };
    Pending stack[kStackSize];
    int top = 0;
    const bool positive[3] = {ray.d.x() >= 0, ray.d.y() >= 0, ray.d.z() >= 0};
    Pending current{0, 0, 0};
    alignas(16) float entry[4];
    for (;;) {
        if (current.count > 0) {
            if (leaf(current.index, current.count)) return true;
        } else {
            const Node& n = m_nodes[current.index];
            unsigned mask = boxes.test(n, entry);
            if constexpr (kAnyHit) {
                // Leaves at once (a hit ends the query), inner children for
                // later, not sorted by distance but in the order of the node's
                // first split along the ray: leaves from the near side, inner
                // children from the far side (the farthest visited next, the
                // others pushed). An occluder is rarely next to the point a
                // shadow ray leaves.
                const bool up = positive[n.axis];
                int next = -1;  // the last inner child: visited next, without the stack
                while (mask) {
                    const int lane = up ? std::countr_zero(mask) : 31 - std::countl_zero(mask);
                    mask &= ~(1u << lane);
                    if (n.count[lane] > 0) {
                        if (leaf(n.index[lane], n.count[lane])) return true;
                    } else {
                        if (next >= 0) {
                            assert(top < kStackSize);
                            stack[top++] = {n.index[next], 0, 0};
                        }
                        next = lane;
                    }
                }
                if (next >= 0) {
                    current = {n.index[next], 0, 0};
                    continue;
                }
            } else if (mask) {
                // Nearest entry first: push the others farthest first. One
                // and two children hit are the common cases.
                const auto child = [&](int lane) {
                    return Pending{n.index[lane], n.count[lane], entry[lane]};
                };
                const int l0 = std::countr_zero(mask);
                mask &= mask - 1;
                if (mask == 0) {
                    current = child(l0);
                    continue;
                }
                const int l1 = std::countr_zero(mask);
                mask &= mask - 1;
                if (mask == 0) {
                    const bool first = entry[l0] <= entry[l1];
                    assert(top < kStackSize);
                    stack[top++] = child(first ? l1 : l0);
                    current = child(first ? l0 : l1);
                    continue;
                }
                Pending hits[4] = {child(l0), child(l1)};
                if (hits[1].t < hits[0].t) std::swap(hits[0], hits[1]);
                int k = 2;
                while (mask) {
                    const int lane = std::countr_zero(mask);
                    mask &= mask - 1;
                    const Pending p = child(lane);
                    int i = k++;
                    for (; i > 0 && hits[i - 1].t > p.t; --i) hits[i] = hits[i - 1];
                    hits[i] = p;
                }
                for (int i = k - 1; i > 0; --i) {
                    assert(top < kStackSize);
                    stack[top++] = hits[i];
                }
                current = hits[0];
                continue;
            }
        }
        // Pop the next subtree that may still hold a nearer hit.
        for (;;) {
            if (top == 0) return found;
            current = stack[--top];
            if constexpr (kAnyHit) break;
            if (double(current.t) < t_max) break;
        }
    }
}

/// traverse with the triangle test's axis permutation fixed for the whole ray.
template <bool kAnyHit, class Boxes>
bool Bvh::dispatch(const Ray& ray, Boxes& boxes, double t_min, double t_max, std::uint32_t skip,
                   SurfaceHit* hit) const {
    const TriangleRay tri_ray(ray);
    switch (tri_ray.kz()) {
        case 0:
            return traverse<kAnyHit, 0>(ray, tri_ray, boxes, t_min, t_max, skip, hit);
        case 1:
            return traverse<kAnyHit, 1>(ray, tri_ray, boxes, t_min, t_max, skip, hit);
        default:
            return traverse<kAnyHit, 2>(ray, tri_ray, boxes, t_min, t_max, skip, hit);
    }
}

template <bool kAnyHit>
bool Bvh::query(const Ray& ray, double t_min, double t_max, std::uint32_t skip,
                SurfaceHit* hit) const {
    if (!(t_min < t_max) || !ray.o.allFinite() || !ray.d.allFinite()) return false;
    if (m_nodes.empty()) {
        // A one-leaf tree (a few primitives): a box test would only cost.
        if (m_root_count == 0) return false;
        const TriangleRay tri_ray(ray);
        bool found = false;
        for (std::uint32_t s = 0; s < m_root_count; ++s) {
            if (m_slots[s].primitive == skip) continue;
            if (intersect_slot<-1>(m_slots[s], ray, tri_ray, t_min, t_max, hit)) {
                if constexpr (kAnyHit) return true;
                found = true;
            }
        }
        return found;
    }
    if (m_float_boxes && FloatBoxes::usable(ray, t_min)) {
        FloatBoxes boxes(ray, t_min, t_max);
        return dispatch<kAnyHit>(ray, boxes, t_min, t_max, skip, hit);
    }
    DoubleBoxes boxes(ray, t_min, t_max);
    return dispatch<kAnyHit>(ray, boxes, t_min, t_max, skip, hit);
}

bool Bvh::float_boxes(const Ray& ray, double t_min) const {
    return !m_nodes.empty() && m_float_boxes && ray.o.allFinite() && ray.d.allFinite() &&
           FloatBoxes::usable(ray, t_min);
}

std::optional<SurfaceHit> Bvh::closest_hit(const Ray& ray, double t_min, double t_max) const {
    SurfaceHit hit;
    if (!query<false>(ray, t_min, t_max, kNoPrimitive, &hit)) return std::nullopt;
    return hit;
}

bool Bvh::any_hit(const Ray& ray, double t_min, double t_max, std::uint32_t skip) const {
    return query<true>(ray, t_min, t_max, skip, nullptr);
}

}  // namespace shadecheck::renderer::raytrace
