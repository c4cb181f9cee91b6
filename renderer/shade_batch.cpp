// SurfaceShader::shade_batch: the Phong pixels of one mesh, a batch at a time.
//
// The same evaluation as shade_triangle: every value comes from the same
// inline functions (renderer/illumination.h, interpolate() of geometry.h,
// CameraModel::to_viewer), called once per lane, so each sample is shade()'s
// bit for bit by construction (tests/renderer/shade_batch_test.cpp checks it
// on every kind of light, attenuation, highlight, depth cue and shadow). What
// changes is the order of the work: each step runs over the whole batch in a
// loop of its own over structure-of-arrays planes, so the square roots and
// divisions of different pixels overlap (and vectorise) instead of forming
// one dependent chain per pixel. The file is built with -O3 and flags that
// change no value (renderer/CMakeLists.txt).
#include "renderer/geometry.h"
#include "renderer/illumination.h"
#include "renderer/surface_shader.h"

namespace shadecheck::renderer {

namespace {

constexpr int kB = SurfaceShader::kBatch;

/// x, y, z planes of a batch of vectors.
struct Planes {
    alignas(64) double x[kB], y[kB], z[kB];
    Vec3 operator[](int q) const { return {x[q], y[q], z[q]}; }
    void set(int q, const Vec3& v) { x[q] = v.x(), y[q] = v.y(), z[q] = v.z(); }
};

/// r, g, b planes of a batch of colours.
struct ColorPlanes {
    alignas(64) double r[kB], g[kB], b[kB];
    Color operator[](int q) const { return {r[q], g[q], b[q]}; }
    void set(int q, const Color& c) { r[q] = c[0], g[q] = c[1], b[q] = c[2]; }
};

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

    // P, the raw interpolated vertex normal, the face normal.
    const bool smooth = mesh.has_vertex_normals();
    Planes P, N, G, V;
    for (int q = 0; q < n; ++q) {
        const std::uint32_t t = hits[q]->primitive - inst.first_primitive;
        const double b1 = hits[q]->b1, b2 = hits[q]->b2;
        const auto& tri = mesh.triangles[t];
        P.set(q, interpolate(mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]],
                             b1, b2));
        // No vertex normals: a zero one, for which the normal choice gives Ng.
        N.set(q, smooth ? interpolate(mesh.normals[tri[0]], mesh.normals[tri[1]],
                                      mesh.normals[tri[2]], b1, b2)
                        : Vec3::Zero());
        G.set(q, inst.face_normals[t]);
    }
    for (int q = 0; q < n; ++q) V.set(q, camera.to_viewer(P[q]));
    // The seen side's face normal Ng (kept in G, for the shadow oracle) and the
    // shading normal N chosen from it.
    alignas(64) bool lit[kB];
    for (int q = 0; q < n; ++q) {
        const double side = seen_side(G[q], V[q]);
        // side·Ng_front by components: the same products, and the loop vectorises.
        const Vec3 Ng(side * G.x[q], side * G.y[q], side * G.z[q]);
        G.set(q, Ng);
        N.set(q, mesh_shading_normal(N[q], side, Ng));
        lit[q] = usable(N[q]);
    }

    ColorPlanes I;
    const Color ambient = ambient_term(scene.ambient, material);
    for (int q = 0; q < n; ++q) I.set(q, ambient);

    const bool highlight = has_highlight(material);
    Planes L;
    alignas(64) double d[kB], n_dot_l[kB], c[kB], spec[kB];
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
        const scene::Light& light = scene.lights[l];
        for (int q = 0; q < n; ++q) {
            const LightVector lv = light_vector(light, P[q]);
            L.set(q, lv.L);
            d[q] = lv.d;
        }
        for (int q = 0; q < n; ++q) n_dot_l[q] = lambert_cosine(N[q], L[q]);
        if (highlight) {
            // highlight_cosine, its choice taken out of the loop (which then vectorises).
            if (material.highlight == scene::Highlight::phong)
                for (int q = 0; q < n; ++q) c[q] = phong_cosine(N[q], L[q], V[q], n_dot_l[q]);
            else
                for (int q = 0; q < n; ++q) c[q] = blinn_cosine(N[q], L[q], V[q]);
            for (int q = 0; q < n; ++q) spec[q] = specular_power(n_dot_l[q], c[q], material.m);
        } else {
            for (int q = 0; q < n; ++q) spec[q] = 0.0;
        }
        for (int q = 0; q < n; ++q) {
            const Color direct =
                lit[q] ? direct_term(light, material, n_dot_l[q], spec[q], d[q]) : Color::Zero();
            I.set(q, add_light(I[q], direct,
                               [&] { return visibility(l, P[q], G[q], hits[q]->primitive); }));
        }
    }

    const auto object_id = std::uint32_t(inst.object + 1);
    for (int q = 0; q < n; ++q) {
        const double depth = camera.view_depth(P[q]);
        out[q] = {finish(I[q], depth), depth, N[q], object_id};
    }
}

}  // namespace shadecheck::renderer
