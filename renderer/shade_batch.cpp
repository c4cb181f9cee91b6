// SurfaceShader::shade_batch: the Phong pixels of one mesh, a batch at a time.
//
// The same equation as shade_triangle → direct_term (illumination.cpp), with
// the same operations in the same order, so every value is bit-identical
// (tests/renderer/shade_batch_test.cpp holds it to that on every kind of
// light, attenuation, highlight, depth cue and shadow). What changes is the
// order of the work: each step runs over the whole batch in a loop of its
// own over structure-of-arrays planes, so the square roots and divisions of
// different pixels overlap (and vectorise) instead of forming one dependent
// chain per pixel. The file is built with -O3 and flags that change no value
// (renderer/CMakeLists.txt).
#include <cmath>
#include <limits>

#include "renderer/illumination.h"
#include "renderer/surface_shader.h"

namespace shadecheck::renderer {

namespace {

constexpr int kB = SurfaceShader::kBatch;

/// x, y, z planes of a batch of vectors.
struct Planes {
    alignas(64) double x[kB], y[kB], z[kB];
};

/// Eigen's order for a 3-vector dot product: (a0·b0 + a1·b1) + a2·b2.
inline double dot3(double ax, double ay, double az, double bx, double by, double bz) {
    return ax * bx + ay * by + az * bz;
}

/// v ← v.normalized() as Eigen computes it: v / √(v·v) when v·v > 0, else v.
void normalize(Planes& v, int n) {
    for (int q = 0; q < n; ++q) {
        const double sq = dot3(v.x[q], v.y[q], v.z[q], v.x[q], v.y[q], v.z[q]);
        const double len = std::sqrt(sq);
        const bool scale = sq > 0;
        v.x[q] = scale ? v.x[q] / len : v.x[q];
        v.y[q] = scale ? v.y[q] / len : v.y[q];
        v.z[q] = scale ? v.z[q] / len : v.z[q];
    }
}

}  // namespace

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
__attribute__((target_clones("arch=x86-64-v3", "default")))
#endif
void SurfaceShader::shade_batch(int mesh_index, const SurfaceHit* const* hits, int n,
                                PixelSample* out) const {
    const MeshInstance& inst = m_world.meshes()[std::size_t(mesh_index)];
    const scene::TriangleMesh& mesh = inst.mesh;
    const scene::Material& material = m_world.material_of_object(inst.object);
    const scene::Scene& scene = m_world.scene();
    const CameraModel& camera = m_world.camera();
    const Vec3& eye = camera.position();

    // P and the raw interpolated normal, as interpolate(): ((b0·a + b1·b) + b2·c).
    const bool smooth = mesh.has_vertex_normals();
    Planes P, N, G, V;
    for (int q = 0; q < n; ++q) {
        const std::uint32_t t = hits[q]->primitive - inst.first_primitive;
        const double b1 = hits[q]->b1, b2 = hits[q]->b2, b0 = 1.0 - b1 - b2;
        const auto& tri = mesh.triangles[t];
        const Vec3 &pa = mesh.positions[tri[0]], &pb = mesh.positions[tri[1]], &pc = mesh.positions[tri[2]];
        P.x[q] = b0 * pa.x() + b1 * pb.x() + b2 * pc.x();
        P.y[q] = b0 * pa.y() + b1 * pb.y() + b2 * pc.y();
        P.z[q] = b0 * pa.z() + b1 * pb.z() + b2 * pc.z();
        if (smooth) {
            const Vec3 &na = mesh.normals[tri[0]], &nb = mesh.normals[tri[1]], &nc = mesh.normals[tri[2]];
            N.x[q] = b0 * na.x() + b1 * nb.x() + b2 * nc.x();
            N.y[q] = b0 * na.y() + b1 * nb.y() + b2 * nc.y();
            N.z[q] = b0 * na.z() + b1 * nb.z() + b2 * nc.z();
        } else {
            N.x[q] = N.y[q] = N.z[q] = 0.0;  // no vertex normals: N is Ng below
        }
        const Vec3& g = inst.face_normals[t];
        G.x[q] = g.x(), G.y[q] = g.y(), G.z[q] = g.z();
    }
    // V = camera.to_viewer(P).
    if (camera.orthographic()) {
        for (int q = 0; q < n; ++q)
            V.x[q] = -camera.forward().x(), V.y[q] = -camera.forward().y(), V.z[q] = -camera.forward().z();
    } else {
        for (int q = 0; q < n; ++q)
            V.x[q] = eye.x() - P.x[q], V.y[q] = eye.y() - P.y[q], V.z[q] = eye.z() - P.z[q];
        normalize(V, n);
    }
    // The seen side, Ng = side·Ng_front, and N as shade_triangle picks it: the
    // unit interpolated normal turned to the seen side, or Ng where that is
    // zero or not finite (unit_or_zero gave zero).
    alignas(64) bool lit[kB];
    for (int q = 0; q < n; ++q) {
        const double side = dot3(G.x[q], G.y[q], G.z[q], V.x[q], V.y[q], V.z[q]) < 0 ? -1.0 : 1.0;
        G.x[q] = side * G.x[q], G.y[q] = side * G.y[q], G.z[q] = side * G.z[q];
        const double len = std::sqrt(dot3(N.x[q], N.y[q], N.z[q], N.x[q], N.y[q], N.z[q]));
        const bool unit = len > 0 && std::isfinite(len);
        const double ux = unit ? N.x[q] / len : 0.0, uy = unit ? N.y[q] / len : 0.0,
                     uz = unit ? N.z[q] / len : 0.0;
        const bool use_n = ux != 0 || uy != 0 || uz != 0;
        N.x[q] = use_n ? side * ux : G.x[q];
        N.y[q] = use_n ? side * uy : G.y[q];
        N.z[q] = use_n ? side * uz : G.z[q];
        // usable(N): a unit normal (|N| ≈ 1) or a face normal, unit or zero,
        // so "finite and non-zero length" is "not the zero vector".
        lit[q] = N.x[q] != 0 || N.y[q] != 0 || N.z[q] != 0;
    }

    const Color ambient = ambient_term(scene.ambient, material);
    alignas(64) double I[3][kB];
    for (int q = 0; q < n; ++q) I[0][q] = ambient[0], I[1][q] = ambient[1], I[2][q] = ambient[2];

    const Color kd_Od = material.kd * material.Od, ks_Os = material.ks * material.Os;
    const bool phong = material.highlight == scene::Highlight::phong;
    Planes L;
    alignas(64) double d[kB], n_dot_l[kB], c[kB], spec[kB];
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
        const scene::Light& light = scene.lights[l];
        // L and d, as light_vector().
        if (light.type == scene::LightType::directional) {
            for (int q = 0; q < n; ++q) {
                L.x[q] = -light.direction.x(), L.y[q] = -light.direction.y(), L.z[q] = -light.direction.z();
                d[q] = std::numeric_limits<double>::infinity();
            }
        } else {
            for (int q = 0; q < n; ++q) {
                const double tx = light.position.x() - P.x[q], ty = light.position.y() - P.y[q],
                             tz = light.position.z() - P.z[q];
                const double len = std::sqrt(dot3(tx, ty, tz, tx, ty, tz));
                const bool any = len > 0;
                L.x[q] = any ? tx / len : 0.0;
                L.y[q] = any ? ty / len : 1.0;
                L.z[q] = any ? tz / len : 0.0;
                d[q] = len;
            }
        }
        // max(N·L, 0) and the highlight's cosine, as direct_term / specular_factor.
        for (int q = 0; q < n; ++q) n_dot_l[q] = dot3(N.x[q], N.y[q], N.z[q], L.x[q], L.y[q], L.z[q]);
        if (material.ks != 0) {
            if (phong) {
                for (int q = 0; q < n; ++q) {
                    const double k = 2.0 * n_dot_l[q];
                    const double rx = k * N.x[q] - L.x[q], ry = k * N.y[q] - L.y[q], rz = k * N.z[q] - L.z[q];
                    c[q] = dot3(rx, ry, rz, V.x[q], V.y[q], V.z[q]);
                }
            } else {
                for (int q = 0; q < n; ++q) {
                    const double hx = L.x[q] + V.x[q], hy = L.y[q] + V.y[q], hz = L.z[q] + V.z[q];
                    const double len = std::sqrt(dot3(hx, hy, hz, hx, hy, hz));
                    c[q] = len > 0 ? dot3(N.x[q], N.y[q], N.z[q], hx, hy, hz) / len : 0.0;
                }
            }
            for (int q = 0; q < n; ++q)
                spec[q] = n_dot_l[q] > 0 && c[q] > 0 ? std::pow(c[q], material.m) : 0.0;
        } else {
            for (int q = 0; q < n; ++q) spec[q] = 0.0;
        }
        const bool shadowed = m_shadows && light.shadows;
        for (int q = 0; q < n; ++q) {
            if (!lit[q] || n_dot_l[q] <= 0) continue;  // as direct_term (a NaN goes on)
            const double att = attenuation_factor(light, d[q]);
            double direct[3];
            for (int ch = 0; ch < 3; ++ch)
                direct[ch] = att * light.intensity[ch] * (kd_Od[ch] * n_dot_l[q] + ks_Os[ch] * spec[q]);
            if (direct[0] == 0 && direct[1] == 0 && direct[2] == 0) continue;
            const double S =
                shadowed ? m_shadows->visibility(l, Vec3(P.x[q], P.y[q], P.z[q]),
                                                 Vec3(G.x[q], G.y[q], G.z[q]), hits[q]->primitive)
                         : 1.0;
            for (int ch = 0; ch < 3; ++ch) I[ch][q] += S * direct[ch];
        }
    }

    const auto object_id = std::uint32_t(inst.object + 1);
    const bool cue = scene.depth_cue.has_value();  // finish() is the identity without one
    for (int q = 0; q < n; ++q) {
        const Vec3 p(P.x[q], P.y[q], P.z[q]);
        const double depth = camera.view_depth(p);
        const Color rgb(I[0][q], I[1][q], I[2][q]);
        out[q] = {cue ? finish(rgb, depth) : rgb, depth, Vec3(N.x[q], N.y[q], N.z[q]), object_id};
    }
}

}  // namespace shadecheck::renderer
