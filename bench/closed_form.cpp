#include "closed_form.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "renderer/camera.h"
#include "renderer/illumination.h"
#include "tests/support/interior.h"

namespace shadecheck::bench {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Triangle {
    Vec3 p[3];
    Vec3 n[3];  ///< unit vertex normals, or the face normal three times
    Vec3 ng;    ///< unit face normal (counter-clockwise side)
    int object;
};

struct Quadric {
    Affine object_from_world;
    Eigen::Matrix3d normal_from_object;
    Vec3 center;
    double radius;
    int object;
};

/// What a pixel-centre ray sees.
struct Hit {
    double t = kInf;
    int object = -1;
    int triangle = -1;  ///< −1 for a sphere
    int sphere = -1;
    double b1 = 0, b2 = 0;
};

struct Geometry {
    std::vector<Triangle> triangles;
    std::vector<Quadric> spheres;
    double scale = 1;  ///< the scene's extent, for the shadow-ray offset
};

Geometry gather(const scene::Scene& s, bool& exact) {
    Geometry g;
    Eigen::AlignedBox3d box;
    for (std::size_t o = 0; o < s.objects.size(); ++o) {
        const scene::Object& obj = s.objects[o];
        if (const auto* sp = std::get_if<scene::Sphere>(&obj.shape)) {
            const Affine& w = obj.world_from_object;
            g.spheres.push_back(
                {w.inverse(), w.linear().inverse().transpose(), sp->center, sp->radius, int(o)});
            box.extend(w * sp->center);
            continue;
        }
        const scene::Shading shading = obj.shading.value_or(s.render.shading);
        if (!scene::is_analytic(obj.shape) && shading != scene::Shading::phong) exact = false;
        const scene::TriangleMesh m = scene::transformed(obj.mesh, obj.world_from_object);
        for (const auto& t : m.triangles) {
            Triangle tri;
            for (int k = 0; k < 3; ++k) tri.p[k] = m.positions[t[std::size_t(k)]];
            const Vec3 n = (tri.p[1] - tri.p[0]).cross(tri.p[2] - tri.p[0]);
            if (!(n.norm() > 0)) continue;
            tri.ng = n.normalized();
            const bool smooth = m.has_vertex_normals() && !scene::is_analytic(obj.shape);
            for (int k = 0; k < 3; ++k) tri.n[k] = smooth ? m.normals[t[std::size_t(k)]] : tri.ng;
            tri.object = int(o);
            g.triangles.push_back(tri);
            for (const Vec3& p : tri.p) box.extend(p);
        }
    }
    if (!box.isEmpty()) g.scale = std::max(box.diagonal().norm(), box.max().cwiseAbs().maxCoeff());
    return g;
}

/// Möller–Trumbore, t in (t_min, t_max).
bool hit_triangle(const Triangle& tri, const Vec3& o, const Vec3& d, double t_min, double t_max,
                  double& t, double& b1, double& b2) {
    const Vec3 e1 = tri.p[1] - tri.p[0], e2 = tri.p[2] - tri.p[0];
    const Vec3 pv = d.cross(e2);
    const double det = e1.dot(pv);
    if (det == 0) return false;
    const double inv = 1.0 / det;
    const Vec3 tv = o - tri.p[0];
    b1 = tv.dot(pv) * inv;
    if (b1 < 0 || b1 > 1) return false;
    const Vec3 qv = tv.cross(e1);
    b2 = d.dot(qv) * inv;
    if (b2 < 0 || b1 + b2 > 1) return false;
    t = e2.dot(qv) * inv;
    return t > t_min && t < t_max;
}

/// The roots of |o' + t·d' − c|² = r² in object space, t the world parameter.
bool hit_sphere(const Quadric& q, const Vec3& o_w, const Vec3& d_w, double t_min, double t_max,
                double& t) {
    const Vec3 o = q.object_from_world * o_w - q.center;
    const Vec3 d = q.object_from_world.linear() * d_w;
    const double a = d.squaredNorm(), b = o.dot(d), c = o.squaredNorm() - q.radius * q.radius;
    const double disc = b * b - a * c;
    if (disc < 0) return false;
    const double r = std::sqrt(disc);
    const double qq = b > 0 ? -(b + r) : -(b - r);
    double t0 = qq / a, t1 = qq != 0 ? c / qq : t0;
    if (t0 > t1) std::swap(t0, t1);
    if (t0 > t_min && t0 < t_max) return t = t0, true;
    if (t1 > t_min && t1 < t_max) return t = t1, true;
    return false;
}

Hit nearest(const Geometry& g, const Vec3& o, const Vec3& d, double t_min) {
    Hit h;
    for (std::size_t k = 0; k < g.triangles.size(); ++k) {
        double t, b1, b2;
        if (hit_triangle(g.triangles[k], o, d, t_min, h.t, t, b1, b2))
            h = {t, g.triangles[k].object, int(k), -1, b1, b2};
    }
    for (std::size_t k = 0; k < g.spheres.size(); ++k) {
        double t;
        if (hit_sphere(g.spheres[k], o, d, t_min, h.t, t))
            h = {t, g.spheres[k].object, -1, int(k), 0, 0};
    }
    return h;
}

/// Whether anything but triangle `skip` crosses the segment o + t·d, t in (t_min, t_max).
bool occluded(const Geometry& g, const Vec3& o, const Vec3& d, double t_min, double t_max,
              int skip) {
    for (std::size_t k = 0; k < g.triangles.size(); ++k) {
        double t, b1, b2;
        if (int(k) != skip && hit_triangle(g.triangles[k], o, d, t_min, t_max, t, b1, b2))
            return true;
    }
    for (const Quadric& q : g.spheres) {
        double t;
        if (hit_sphere(q, o, d, t_min, t_max, t)) return true;
    }
    return false;
}

}  // namespace

ClosedForm closed_form(const scene::Scene& s) {
    ClosedForm out;
    const int W = s.image.width, H = s.image.height;
    out.width = W, out.height = H;
    const Geometry g = gather(s, out.exact);
    const renderer::CameraModel camera(s.camera, W, H);
    const bool shadows = s.render.shadows != scene::ShadowMode::none;
    const std::size_t n = std::size_t(W) * std::size_t(H), L = s.lights.size();
    out.rgb.assign(3 * n, 0.0f);
    out.interior.assign(n, 0);
    // Per pixel: object (−1 background), unit normal, a bit per light for
    // "in shadow", and whether the two two-sided rules agree.
    std::vector<int> object(n, -1);
    std::vector<Vec3> normal(n, Vec3::Zero());
    std::vector<std::uint32_t> shadow_bits(n, 0);
    std::vector<std::uint8_t> sides_agree(n, 1);
    tbb::parallel_for(0, H, [&](int j) {
        for (int i = 0; i < W; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(W) + std::size_t(i);
            const renderer::Ray ray = camera.ray(i + 0.5, j + 0.5);
            // The renderers' near plane: view depth > near.
            const Hit h = nearest(g, ray.o, ray.d, camera.near() / ray.d.dot(camera.forward()));
            Color I = s.background;
            if (h.object >= 0) {
                const Vec3 P = ray.o + h.t * ray.d;
                const Vec3 V = camera.to_viewer(P);
                Vec3 N, Ng;
                if (h.sphere >= 0) {
                    const Quadric& q = g.spheres[std::size_t(h.sphere)];
                    N = (q.normal_from_object * (q.object_from_world * P - q.center)).normalized();
                    N = renderer::facing_viewer(N, V);
                    Ng = N;
                } else {
                    const Triangle& tri = g.triangles[std::size_t(h.triangle)];
                    const double b0 = 1 - h.b1 - h.b2;
                    const Vec3 ni =
                        (b0 * tri.n[0] + h.b1 * tri.n[1] + h.b2 * tri.n[2]).normalized();
                    const double side = tri.ng.dot(V) < 0 ? -1.0 : 1.0;
                    sides_agree[p] = (ni.dot(V) < 0 ? -1.0 : 1.0) == side;
                    N = side * ni;
                    Ng = side * tri.ng;
                }
                const scene::Material& mat =
                    s.materials[std::size_t(s.objects[std::size_t(h.object)].material)];
                const renderer::SurfacePoint sp{P, N, V};
                // The equation's own light sum, with S = 0 or 1 from an exact
                // segment test (recorded per pixel for the interior mask).
                const auto visibility = [&](std::size_t l) {
                    const scene::Light& light = s.lights[l];
                    if (!shadows || !light.shadows) return 1.0;
                    const renderer::LightVector lv = renderer::light_vector(light, P);
                    const double eps = 1e-9 * std::max(g.scale, P.cwiseAbs().maxCoeff());
                    const double side = Ng.dot(lv.L) >= 0 ? 1.0 : -1.0;
                    const Vec3 o = P + side * eps * Ng;
                    const double t_max =
                        light.type == scene::LightType::directional ? kInf : lv.d - eps;
                    if (!occluded(g, o, lv.L, 0.0, t_max, h.triangle)) return 1.0;
                    shadow_bits[p] |= 1u << (l % 32);
                    return 0.0;
                };
                I = renderer::sum_lights(
                    renderer::ambient_term(s.ambient, mat), L,
                    [&](std::size_t l) { return renderer::direct_term(s.lights[l], mat, sp); },
                    visibility);
                if (s.depth_cue)
                    I = renderer::apply_depth_cue(*s.depth_cue, I, camera.view_depth(P));
                object[p] = h.object;
                normal[p] = N;
            }
            for (int c = 0; c < 3; ++c) out.rgb[3 * p + std::size_t(c)] = float(I[c]);
        }
    });
    const std::vector<bool> interior = test::interior_mask(W, H, [&](std::size_t q, std::size_t k) {
        return object[k] == object[q] && shadow_bits[k] == shadow_bits[q] && sides_agree[k] &&
               (object[q] < 0 || normal[k].dot(normal[q]) >= 0.8);
    });
    out.interior.assign(interior.begin(), interior.end());
    return out;
}

double max_interior_error(const ClosedForm& reference, const float* rgb) {
    double worst = 0;
    for (std::size_t p = 0; p < reference.interior.size(); ++p) {
        if (!reference.interior[p]) continue;
        for (std::size_t c = 0; c < 3; ++c)
            worst = std::max(worst, double(std::abs(rgb[3 * p + c] - reference.rgb[3 * p + c])));
    }
    return worst;
}

}  // namespace shadecheck::bench
