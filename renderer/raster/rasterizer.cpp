#include "renderer/raster/rasterizer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>

#include <tbb/task_arena.h>

#include "renderer/parallel.h"
#include "renderer/raster/clip.h"

namespace shadecheck::renderer::raster {

namespace {

// Vertices snap to 1/16384 pixel for coverage. Projected vertices lie in the
// guard band (twice the image's extent, so |x|, |y| < 1.5 × 8192 for the
// largest image the loader accepts): coordinates stay below 2^28, their
// differences below 2^29, and an edge function (a sum of two products of
// differences) below 2^59, well inside int64. At 1/256 pixel (8 bits) a pixel
// centre up to 1/512 pixel from a shared edge could be covered by the
// triangle the exact ray does not hit, and interpolated there a little
// outside it: 4.0e-5 of error on the teapot against the closed form.
constexpr int kSubpixelBits = 14;
constexpr std::int64_t kSubpixel = std::int64_t(1) << kSubpixelBits;
constexpr int kBandRows = 16;
constexpr std::uint32_t kChunk = 1024;  // triangles per set-up task

/// A triangle ready for scan conversion. Coverage uses the snapped integer
/// vertices; interpolation uses planes through the exact projected vertices.
struct ScreenTriangle {
    std::int64_t x[3], y[3];  ///< fixed point, positive orientation
    double ref_x, ref_y;      ///< exact raster position of the plane reference point
    /// Planes (value at ref, d/dx, d/dy) of b1·w, b2·w and w, where w = 1/z
    /// for perspective (perspective-correct) and for orthographic b1, b2, z.
    /// With `affine`, the first two are the screen-space weights b1', b2'
    /// themselves (World::screen_weights), the third still w.
    double plane[3][3];
    std::uint32_t primitive;
    bool affine;
    int x0, x1, y0, y1;  ///< inclusive pixel bounds, clamped to the image
};

/// std::llround (half away from zero), inline. Exact for |x| < 2^52: the
/// fraction x − trunc(x) of a double is representable. set_up() rounds only
/// finite positions inside the guard band (|x| < 2^29 in fixed point).
std::int64_t round_half_away(double x) {
    const auto t = std::int64_t(x);
    const double f = x - double(t);
    return t + std::int64_t(f >= 0.5) - std::int64_t(f <= -0.5);
}

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
    return a >= 0 ? a / b : -((-a + b - 1) / b);
}

/// First and last pixel whose center (i + ½) lies in [lo, hi] (fixed point).
void pixel_span(std::int64_t lo, std::int64_t hi, int limit, int& first, int& last) {
    first =
        int(std::max<std::int64_t>(0, floor_div(lo - kSubpixel / 2 + kSubpixel - 1, kSubpixel)));
    last = int(std::min<std::int64_t>(limit - 1, floor_div(hi - kSubpixel / 2, kSubpixel)));
}

bool set_up(const Vec2 r[3], const double attr[3][3], std::uint32_t primitive, bool affine,
            int width, int height, ScreenTriangle& t) {
    const double den = (r[1].x() - r[0].x()) * (r[2].y() - r[0].y()) -
                       (r[2].x() - r[0].x()) * (r[1].y() - r[0].y());
    if (den == 0 || !std::isfinite(den)) return false;
    for (int k = 0; k < 3; ++k) {
        t.x[k] = round_half_away(r[k].x() * kSubpixel);
        t.y[k] = round_half_away(r[k].y() * kSubpixel);
    }
    const std::int64_t area =
        (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.x[2] - t.x[0]) * (t.y[1] - t.y[0]);
    if (area == 0) return false;
    if (area < 0) {
        std::swap(t.x[1], t.x[2]);
        std::swap(t.y[1], t.y[2]);
    }
    t.ref_x = r[0].x();
    t.ref_y = r[0].y();
    for (int a = 0; a < 3; ++a) {
        const double q0 = attr[0][a], q1 = attr[1][a], q2 = attr[2][a];
        t.plane[a][0] = q0;
        t.plane[a][1] =
            ((q1 - q0) * (r[2].y() - r[0].y()) - (q2 - q0) * (r[1].y() - r[0].y())) / den;
        t.plane[a][2] =
            ((q2 - q0) * (r[1].x() - r[0].x()) - (q1 - q0) * (r[2].x() - r[0].x())) / den;
    }
    t.primitive = primitive;
    t.affine = affine;
    pixel_span(std::min({t.x[0], t.x[1], t.x[2]}), std::max({t.x[0], t.x[1], t.x[2]}), width, t.x0,
               t.x1);
    pixel_span(std::min({t.y[0], t.y[1], t.y[2]}), std::max({t.y[0], t.y[1], t.y[2]}), height, t.y0,
               t.y1);
    return t.x0 <= t.x1 && t.y0 <= t.y1;
}

/// A mesh vertex in camera space, with its raster position and the w (1/z,
/// or 1 for orthographic) it is interpolated with: what set-up needs of it,
/// computed once per vertex instead of once per triangle using it.
struct CameraVertex {
    Vec3 pc;
    Vec2 raster;
    double w;
};

/// Clips and projects one world triangle; appends 0 or more screen triangles.
/// With `affine` (World::screen_weights) the weights interpolated are the
/// screen-space ones of the whole projected triangle.
void set_up_triangle(const CameraModel& camera, const ClipVolume& volume, const CameraVertex* cv[3],
                     std::uint32_t primitive, bool affine, std::vector<ScreenTriangle>& out) {
    const bool orthographic = camera.orthographic();
    Vec2 r[3];
    double attr[3][3];
    if (inside_volume(cv[0]->pc, cv[1]->pc, cv[2]->pc, volume)) {
        // Nothing to clip: the vertices' own values, the weights (1, 0, 0),
        // (0, 1, 0), (0, 0, 1) (the same numbers as the general path below).
        for (int i = 0; i < 3; ++i) {
            r[i] = cv[i]->raster;
            const double weight = affine ? 1.0 : cv[i]->w;
            attr[i][0] = (i == 1 ? 1.0 : 0.0) * weight;
            attr[i][1] = (i == 2 ? 1.0 : 0.0) * weight;
            attr[i][2] = orthographic ? cv[i]->pc.z() : cv[i]->w;
        }
        ScreenTriangle t;
        if (set_up(r, attr, primitive, affine, camera.width(), camera.height(), t))
            out.push_back(t);
        return;
    }
    const ClipPolygon poly = clip_triangle({cv[0]->pc, Vec3(1, 0, 0)}, {cv[1]->pc, Vec3(0, 1, 0)},
                                           {cv[2]->pc, Vec3(0, 0, 1)}, volume);
    for (int k = 1; k + 1 < poly.count; ++k) {
        const ClipVertex* v[3] = {&poly.v[0], &poly.v[k], &poly.v[k + 1]};
        for (int i = 0; i < 3; ++i) {
            r[i] = camera.raster_from_camera(v[i]->p);
            const double w = orthographic ? 1.0 : 1.0 / v[i]->p.z();
            if (affine) {
                // The screen-space weights of a point of the triangle with
                // weights b: λ'_k = b_k·z_k / Σ_j b_j·z_j (the whole triangle
                // is beyond the near plane; only the guard band clipped it).
                const double q0 = v[i]->b.x() * cv[0]->pc.z(), q1 = v[i]->b.y() * cv[1]->pc.z(),
                             q2 = v[i]->b.z() * cv[2]->pc.z();
                attr[i][0] = q1 / (q0 + q1 + q2);
                attr[i][1] = q2 / (q0 + q1 + q2);
            } else {
                attr[i][0] = v[i]->b.y() * w;
                attr[i][1] = v[i]->b.z() * w;
            }
            attr[i][2] = orthographic ? v[i]->p.z() : w;
        }
        ScreenTriangle t;
        if (set_up(r, attr, primitive, affine, camera.width(), camera.height(), t))
            out.push_back(t);
    }
}

/// `primary`: the world's own camera, where screen-space Gouraud applies (not
/// a shadow map's).
std::vector<ScreenTriangle> set_up_all(const World& world, const CameraModel& camera,
                                       bool primary) {
    const ClipVolume volume = clip_volume(camera);
    struct Task {
        const MeshInstance* mesh;
        std::uint32_t begin, end;
        const std::vector<CameraVertex>* cv;
    };
    std::vector<std::vector<CameraVertex>> camera_vertices(world.meshes().size());
    std::vector<Task> tasks;
    for (std::size_t m = 0; m < world.meshes().size(); ++m) {
        const auto& mesh = world.meshes()[m];
        auto& cv = camera_vertices[m];
        cv.resize(mesh.mesh.positions.size());
        parallel_chunks(std::size_t(0), cv.size(), kItemGrain, [&](std::size_t i) {
            const Vec3 pc = camera.camera_from_world(mesh.mesh.positions[i]);
            // Used only when the vertex is inside the clip volume (z ≥ near > 0).
            cv[i] = {pc, camera.raster_from_camera(pc), camera.orthographic() ? 1.0 : 1.0 / pc.z()};
        });
        for (std::uint32_t b = 0; b < mesh.mesh.triangle_count(); b += kChunk)
            tasks.push_back(
                {&mesh, b,
                 std::min<std::uint32_t>(b + kChunk, std::uint32_t(mesh.mesh.triangle_count())),
                 &cv});
    }
    std::vector<std::vector<ScreenTriangle>> per_task(tasks.size());
    const bool screen = primary && world.gouraud_interpolation() == GouraudInterpolation::screen;
    parallel_chunks(std::size_t(0), tasks.size(), std::size_t(1), [&](std::size_t k) {
        const Task& task = tasks[k];
        per_task[k].reserve(task.end - task.begin);
        for (std::uint32_t t = task.begin; t < task.end; ++t) {
            const auto& tri = task.mesh->mesh.triangles[t];
            const CameraVertex* cv[3] = {&(*task.cv)[tri[0]], &(*task.cv)[tri[1]],
                                         &(*task.cv)[tri[2]]};
            const bool affine = screen && world.screen_weights(*task.mesh, t);
            set_up_triangle(camera, volume, cv, task.mesh->first_primitive + t, affine,
                            per_task[k]);
        }
    });
    std::vector<ScreenTriangle> all;
    std::size_t total = 0;
    for (const auto& v : per_task) total += v.size();
    all.reserve(total);
    for (const auto& v : per_task) all.insert(all.end(), v.begin(), v.end());
    return all;
}

/// Scan-converts one triangle into rows [row0, row1) of the buffer.
std::size_t draw_triangle(const ScreenTriangle& t, bool orthographic, int row0, int row1,
                          VisibilityBuffer& vb) {
    std::int64_t A[3], B[3], bias[3];
    for (int k = 0; k < 3; ++k) {
        const int n = (k + 1) % 3;
        A[k] = -(t.y[n] - t.y[k]);
        B[k] = t.x[n] - t.x[k];
        // Top-left rule: a center exactly on an edge belongs to the triangle for
        // which this edge is a "top" or "left" one; its neighbour sees −A, −B.
        bias[k] = (A[k] > 0 || (A[k] == 0 && B[k] > 0)) ? 0 : 1;
    }
    std::size_t fragments = 0;
    // Weights are b·w / w (perspective-correct) or taken as they are
    // (orthographic, or screen-space Gouraud's affine b'): one choice per triangle.
    const bool unit_w = orthographic || t.affine;
    const int j0 = std::max(t.y0, row0), j1 = std::min(t.y1, row1 - 1);
    for (int j = j0; j <= j1; ++j) {
        const std::int64_t py = std::int64_t(j) * kSubpixel + kSubpixel / 2;
        const std::int64_t px0 = std::int64_t(t.x0) * kSubpixel + kSubpixel / 2;
        // The row's covered pixels, from each edge's value at x0 and its step
        // per pixel: one interval, exactly the centres the per-pixel test
        // E_k ≥ bias_k would accept (E_k is linear in i), found without
        // testing each pixel.
        std::int64_t first = t.x0, last = t.x1;
        for (int k = 0; k < 3 && first <= last; ++k) {
            const std::int64_t E = B[k] * (py - t.y[k]) + A[k] * (px0 - t.x[k]);
            const std::int64_t step = A[k] * kSubpixel;
            if (step > 0) {  // E + n·step ≥ bias from n = ⌈(bias − E)/step⌉ on
                if (const std::int64_t need = bias[k] - E; need > 0)
                    first = std::max(first, t.x0 + (need + step - 1) / step);
            } else if (step < 0) {  // up to n = ⌊(E − bias)/−step⌋
                const std::int64_t room = E - bias[k];
                last = room < 0 ? first - 1 : std::min(last, t.x0 + room / -step);
            } else if (E < bias[k]) {
                last = first - 1;
            }
        }
        if (first > last) continue;
        fragments += std::size_t(last - first + 1);
        const double dy = j + 0.5 - t.ref_y;
        for (int i = int(first); i <= int(last); ++i) {
            const double dx = i + 0.5 - t.ref_x;
            const auto plane = [&](int a) {
                return t.plane[a][0] + t.plane[a][1] * dx + t.plane[a][2] * dy;
            };
            const double q2 = plane(2);
            const double z = orthographic ? q2 : 1.0 / q2;
            const std::size_t p = vb.index(i, j);
            if (z < vb.depth[p] && z > 0) {  // the weights only for a fragment that is kept
                vb.depth[p] = z;
                const double w = unit_w ? 1.0 : z;
                if (!vb.hits.empty()) vb.hits[p] = {t.primitive, plane(0) * w, plane(1) * w, 0};
            }
        }
    }
    return fragments;
}

/// Pixel bounds of a sphere on screen: of its world box, clipped to the near
/// plane for perspective (the impostor keeps only hits beyond it), so a
/// sphere that reaches behind the eye costs only the pixels it can cover.
/// Empty (x0 > x1) when the box lies wholly before the near plane; the whole
/// image for non-finite bounds.
void sphere_bounds(const CameraModel& camera, const SphereGeometry& g, int& x0, int& x1, int& y0,
                   int& y1) {
    const Eigen::AlignedBox3d box = g.bounds();
    Vec3 pc[8];
    for (int c = 0; c < 8; ++c)
        pc[c] = camera.camera_from_world(box.corner(Eigen::AlignedBox3d::CornerType(c)));
    double lo_x = 1e300, hi_x = -1e300, lo_y = 1e300, hi_y = -1e300;
    const auto add = [&](const Vec3& p) {
        const Vec2 r = camera.raster_from_camera(p);
        lo_x = std::min(lo_x, r.x()), hi_x = std::max(hi_x, r.x());
        lo_y = std::min(lo_y, r.y()), hi_y = std::max(hi_y, r.y());
    };
    bool finite = true;
    for (int c = 0; c < 8; ++c) finite &= pc[c].allFinite();
    const double near = camera.near();
    for (int c = 0; c < 8 && finite; ++c) {
        if (camera.orthographic() || pc[c].z() >= near) {
            add(pc[c]);
            continue;
        }
        // A corner before the near plane: the box edges from it (corners
        // differing in one bit) that cross the plane add their crossing.
        for (int bit = 1; bit < 8; bit <<= 1) {
            const Vec3& q = pc[c ^ bit];
            if (q.z() < near) continue;
            const double s = (near - pc[c].z()) / (q.z() - pc[c].z());
            Vec3 x = pc[c] + s * (q - pc[c]);
            x.z() = near;
            add(x);
        }
    }
    if (finite && lo_x > hi_x) {  // no part of the box beyond the near plane
        x0 = y0 = 0, x1 = y1 = -1;
        return;
    }
    if (!finite || !std::isfinite(lo_x + hi_x + lo_y + hi_y)) {
        x0 = y0 = 0;
        x1 = camera.width() - 1;
        y1 = camera.height() - 1;
        return;
    }
    // One pixel of margin; clamped so that a box off screen gives an empty span.
    x0 = int(std::clamp(std::floor(lo_x - 1), 0.0, double(camera.width())));
    y0 = int(std::clamp(std::floor(lo_y - 1), 0.0, double(camera.height())));
    x1 = int(std::clamp(std::ceil(hi_x + 1), -1.0, double(camera.width() - 1)));
    y1 = int(std::clamp(std::ceil(hi_y + 1), -1.0, double(camera.height() - 1)));
}

/// Ray-casts a sphere impostor over its screen bounds within rows [row0, row1).
void draw_sphere(const CameraModel& camera, const SphereInstance& s, const int bounds[4], int row0,
                 int row1, VisibilityBuffer& vb) {
    for (int j = std::max(bounds[2], row0); j <= std::min(bounds[3], row1 - 1); ++j) {
        for (int i = bounds[0]; i <= bounds[1]; ++i) {
            const Ray ray = camera.ray(i + 0.5, j + 0.5);
            const double cos_axis = ray.d.dot(camera.forward());
            const auto t = s.geometry.intersect(ray, camera.near() / cos_axis,
                                                std::numeric_limits<double>::infinity());
            if (!t) continue;
            const double z = *t * cos_axis;
            const std::size_t p = vb.index(i, j);
            if (z < vb.depth[p]) {
                vb.depth[p] = z;
                if (!vb.hits.empty()) vb.hits[p] = {s.primitive, 0, 0, *t};
            }
        }
    }
}

}  // namespace

namespace {

/// Streamed (`done` set): each band is drawn into its own buffer, handed to
/// `done` and dropped; the returned buffer is empty. Otherwise the whole image.
VisibilityBuffer rasterize_bands(const World& world, const CameraModel& camera, RasterStats* stats,
                                 bool depth_only, const BlockDone& done, bool primary) {
    const int W = camera.width(), H = camera.height();
    VisibilityBuffer vb;
    if (!done) vb.clear(W, 0, H, depth_only);

    const std::vector<ScreenTriangle> tris = set_up_all(world, camera, primary);
    // Bin triangles by band of rows (counting sort keeps submission order).
    const int bands = (H + kBandRows - 1) / kBandRows;
    std::vector<std::uint32_t> offsets(std::size_t(bands) + 1, 0);
    for (const auto& t : tris)
        for (int b = t.y0 / kBandRows; b <= t.y1 / kBandRows; ++b) ++offsets[std::size_t(b) + 1];
    for (int b = 0; b < bands; ++b) offsets[std::size_t(b) + 1] += offsets[std::size_t(b)];
    std::vector<std::uint32_t> binned(offsets.back());
    std::vector<std::uint32_t> fill(offsets.begin(), offsets.end() - 1);
    for (std::uint32_t k = 0; k < tris.size(); ++k)
        for (int b = tris[k].y0 / kBandRows; b <= tris[k].y1 / kBandRows; ++b)
            binned[fill[std::size_t(b)]++] = k;

    std::vector<std::array<int, 4>> sphere_px(world.spheres().size());
    for (std::size_t s = 0; s < sphere_px.size(); ++s) {
        auto& bnd = sphere_px[s];
        sphere_bounds(camera, world.spheres()[s].geometry, bnd[0], bnd[1], bnd[2], bnd[3]);
    }

    std::atomic<std::size_t> fragments{0};
    // Streamed: one band buffer per thread, reused band after band (a band's
    // body runs start to end on one thread: nothing in it waits on TBB).
    std::vector<VisibilityBuffer> scratch(
        done ? std::size_t(tbb::this_task_arena::max_concurrency()) : 0);
    parallel_chunks(0, bands, 1, [&](int b) {
        const int row0 = b * kBandRows, row1 = std::min(H, row0 + kBandRows);
        VisibilityBuffer own;
        const int slot = tbb::this_task_arena::current_thread_index();
        VisibilityBuffer& band =
            slot >= 0 && std::size_t(slot) < scratch.size() ? scratch[std::size_t(slot)] : own;
        if (done) {
            if (depth_only)
                band.clear(W, row0, row1 - row0, true);
            else
                band.clear_depth(W, row0, row1 - row0);
        }
        VisibilityBuffer& target = done ? band : vb;
        std::size_t local = 0;
        for (std::uint32_t k = offsets[std::size_t(b)]; k < offsets[std::size_t(b) + 1]; ++k)
            local += draw_triangle(tris[binned[k]], camera.orthographic(), row0, row1, target);
        for (std::size_t s = 0; s < sphere_px.size(); ++s)
            draw_sphere(camera, world.spheres()[s], sphere_px[s].data(), row0, row1, target);
        fragments += local;
        if (done) done(band, 0, W, row0, row1);
    });
    if (stats) {
        stats->triangles_in = world.triangle_count();
        stats->triangles_set_up = tris.size();
        stats->fragments = fragments;
    }
    return vb;
}

}  // namespace

VisibilityBuffer rasterize(const World& world, RasterStats* stats) {
    return rasterize_bands(world, world.camera(), stats, false, {}, true);
}

void rasterize_streamed(const World& world, const BlockDone& done, RasterStats* stats) {
    rasterize_bands(world, world.camera(), stats, false, done, true);
}

void rasterize_streamed(const World& world, const CameraModel& camera, const BlockDone& done,
                        RasterStats* stats, bool depth_only) {
    rasterize_bands(world, camera, stats, depth_only, done, false);
}

VisibilityBuffer rasterize(const World& world, const CameraModel& camera, RasterStats* stats,
                           bool depth_only) {
    return rasterize_bands(world, camera, stats, depth_only, {}, false);
}

}  // namespace shadecheck::renderer::raster
