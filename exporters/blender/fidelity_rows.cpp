#include "exporters/blender/fidelity_rows.h"

#include <fmt/format.h>

#include <Eigen/Core>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>

#include "exporters/blender/specular.h"
#include "exporters/lobe.h"
#include "exporters/povray/fade.h"
#include "exporters/povray/mesh_shading.h"
#include "renderer/illumination.h"

namespace shadecheck::exporters::blender {

namespace {

using scene::LightType;

/// "m=1: 2e-05, m=3: ..." for one highlight.
std::string residual_list(bool blinn) {
    std::string out;
    for (const SpecularResidual& r : kSpecularResidual)
        out +=
            fmt::format("{}m={}: {:.2g}", out.empty() ? "" : ", ", r.m, blinn ? r.blinn : r.phong);
    return out;
}

void camera_rows(const scene::Scene& s, FidelityTable& t) {
    const bool ortho = s.camera.type == scene::CameraType::orthographic;
    t.add({ortho ? "camera.orthographic" : "camera.perspective", "camera", Fidelity::exact,
           ortho ? "ORTHO camera, sensor_fit VERTICAL, ortho_scale = height"
                 : "PERSP camera, sensor_fit VERTICAL, angle_y = fov_y",
           std::nullopt});
    t.add({"image", "image", Fidelity::exact,
           "1 sample: Cycles' first sample lands 0.25/511 px right of and above the pixel "
           "centre (its filter table's even size), which a camera shift undoes; BOX filter; no "
           "bounces, denoising, adaptive sampling, clamping or "
           "light threshold; 32-bit float OpenEXR written scene-linear",
           std::nullopt});
}

void material_rows(const scene::Scene& s, FidelityTable& t) {
    const auto [ambient, diffuse, phong, blinn] = terms_used(s);
    if (ambient)
        t.add({"ambient", "", Fidelity::exact,
               "Emission closure Ia*ka*Od gated by Is Camera Ray, sample_as_light off, in the "
               "ambient pass only (world black to every other ray)",
               std::nullopt});
    if (diffuse)
        t.add({"diffuse", "", Fidelity::exact,
               "Diffuse BSDF, roughness 0 (Lambert, albedo/pi); the light factors below cancel "
               "the 1/pi",
               std::nullopt});
    for (const bool b : {false, true}) {
        if (!(b ? blinn : phong)) continue;
        t.add({b ? "specular.blinn" : "specular.phong", "", Fidelity::exact,
               fmt::format("the classical term in material nodes, not a Glossy fit: per light pass "
                           "the Diffuse BSDF colour is kd*Od + ks*Os*spec/(N.L) with spec = "
                           "max({},0)^m from the Geometry node, so Cycles' light evaluation gives "
                           "Ip*f_att*S*[kd*Od*(N.L) + ks*Os*spec] with shadows; measured "
                           "relative residual {}",
                           b ? "N.H" : "R.V", residual_list(b)),
               Bound{specular_residual(b), BoundKind::relative}});
    }
}

void light_rows(const scene::Scene& s, scene::ShadowMode mode, FidelityTable& t) {
    for (std::size_t l = 0; l < s.lights.size(); ++l) {
        const scene::Light& light = s.lights[l];
        const std::string subject = fmt::format("lights[{}]", l);
        if (light.type == LightType::directional) {
            t.add({"light.directional", subject, Fidelity::exact,
                   "SUN, angle 0, strength pi*max(Ip), colour Ip/max(Ip) (a sun of strength S "
                   "gives Kd*S*cos/pi)",
                   std::nullopt});
            continue;
        }
        t.add({"light.point", subject, Fidelity::exact,
               "POINT, radius 0, energy 4*pi^2*max(Ip), colour Ip/max(Ip) (energy P gives "
               "Kd*P*cos/(4*pi^2*d^2))",
               std::nullopt});
        const scene::Attenuation& a = light.attenuation;
        const char* how =
            a.model == scene::AttenuationModel::none ? "light node tree: Emission strength = Light "
                                                       "Falloff Constant (d^2), cancelling 1/d^2"
            : a.model == scene::AttenuationModel::inverse_square
                ? "Cycles' own 1/d^2 (no node tree)"
                : "light node tree: strength = min(d^2/(c1 + c2*d + c3*d^2), d^2) from Light "
                  "Falloff Linear (d) and Constant (d^2) and Math nodes";
        const char* tag = a.model == scene::AttenuationModel::none ? "attenuation.none"
                          : a.model == scene::AttenuationModel::inverse_square
                              ? "attenuation.inverse_square"
                              : "attenuation.quadratic";
        t.add({tag, subject, Fidelity::exact, how, std::nullopt});
    }
    if (s.lights.size() > 1)
        t.add({"lights.multiple", "", Fidelity::exact,
               "Cycles picks one light at random per sample: each light is rendered on its own "
               "in the same Blender process and the linear images are added",
               std::nullopt});
    bool any = false;
    for (const scene::Light& l : s.lights) any |= l.shadows && mode != scene::ShadowMode::none;
    if (any)
        t.add({"shadows", "",
               mode == scene::ShadowMode::map ? Fidelity::approximate : Fidelity::exact,
               std::string(mode == scene::ShadowMode::map
                               ? "native shadow maps against Cycles' shadow rays: they differ "
                                 "by the map's resolution and bias near shadow edges; "
                               : "") +
                   "cast_shadow per light, one shadow ray per light sample, shadow terminator "
                   "offsets 0 (spheres: see shape.sphere)",
               std::nullopt});
}

void scene_rows(const scene::Scene& s, FidelityTable& t) {
    if (s.depth_cue)
        t.add({"depth_cue", "", Fidelity::exact,
               "compositor on the Z pass (view-axis depth): s from Math nodes, clamped; "
               "I' = s*I on every term, (1-s)*I_dc added in the ambient term only; background "
               "(Z = 1e10) untouched",
               std::nullopt});
    if ((s.background > 0).any())
        t.add({"background", "", Fidelity::exact,
               "World Background colour, seen by camera rays in the ambient pass only",
               std::nullopt});
    const ShapesUsed shapes = shapes_used(s);
    for (const auto& [name, count] : shapes.count) {
        if (name == "sphere") continue;  // one row per sphere
        const std::string how = name == "plane" ? "two triangles, the square's corners"
                                : name == "box" ? "twelve triangles"
                                                : "triangle mesh in world space (single-precision "
                                                  "vertices in Blender)";
        t.add({"shape." + name, fmt::format("{} object(s)", count), Fidelity::exact, how,
               std::nullopt});
    }
    if (shapes.transformed)
        t.add({"transform", "", Fidelity::exact,
               "vertices and normals transformed as native before export", std::nullopt});
}

/// Cycles 3.4's ensure_valid_reflection(Ng, I, N) keeps N when the view
/// reflected about it stays above the surface: Ng·R >= min(0.9·Ng·I, 0.01);
/// otherwise it turns N towards Ng just enough. This margin, at a point,
/// with Ng and N turned to the side the viewer sees.
double reflection_margin(const Vec3& Ng, const Vec3& N, const Vec3& V) {
    const double side = Ng.dot(V) >= 0 ? 1.0 : -1.0;
    const Vec3 g = side * Ng, n = side * N;
    const Vec3 R = 2 * n.dot(V) * n - V;
    return g.dot(R) - std::min(0.9 * g.dot(V), 0.01);
}

/// Image-plane positions in pixels (up to an offset, which distances ignore).
struct Projector {
    const scene::Scene& s;
    Vec3 f, right, up;
    double focal;  ///< pixels per unit of tangent (perspective) or per world unit (orthographic)
    explicit Projector(const scene::Scene& sc) : s(sc) {
        const scene::Camera& cam = s.camera;
        f = (cam.look_at - cam.position).normalized();
        right = f.cross(cam.up).normalized();
        up = right.cross(f);
        focal = cam.type == scene::CameraType::orthographic
                    ? s.image.height / cam.height
                    : s.image.height / (2 * std::tan(cam.fov_y_deg * std::numbers::pi / 360.0));
    }
    Eigen::Vector2d operator()(const Vec3& P) const {
        const Vec3 d = P - s.camera.position;
        const double z = s.camera.type == scene::CameraType::orthographic ? 1.0 : d.dot(f);
        return focal * Eigen::Vector2d(d.dot(right), d.dot(up)) / std::max(z, 1e-12);
    }
    Vec3 view(const Vec3& P) const {
        return s.camera.type == scene::CameraType::orthographic
                   ? Vec3(-f)
                   : Vec3((s.camera.position - P).normalized());
    }
};

double segment_distance(const Eigen::Vector2d& p, const Eigen::Vector2d& a,
                        const Eigen::Vector2d& b) {
    const Eigen::Vector2d ab = b - a;
    const double len2 = ab.squaredNorm();
    const double u = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
    return (p - (a + u * ab)).norm();
}

/// The mesh's silhouette edges on the image plane: edges between a triangle
/// that faces the camera and one that does not, and open edges (vertices
/// merged by position, so UV seams are not edges).
std::vector<std::array<Eigen::Vector2d, 2>> silhouette(const scene::TriangleMesh& m,
                                                       const Projector& to_image) {
    std::map<std::array<long long, 3>, std::uint32_t> ids;
    const auto id = [&](const Vec3& p) {
        const std::array<long long, 3> key{std::llround(p.x() * 1e7), std::llround(p.y() * 1e7),
                                           std::llround(p.z() * 1e7)};
        return ids.emplace(key, std::uint32_t(ids.size())).first->second;
    };
    std::map<std::pair<std::uint32_t, std::uint32_t>, std::vector<int>> edges;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto& tri = m.triangles[t];
        const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
        const Vec3 centre = (a + b + c) / 3.0;
        const int facing = (b - a).cross(c - a).dot(to_image.view(centre)) >= 0 ? 1 : -1;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t i = id(m.positions[tri[k]]), j = id(m.positions[tri[(k + 1) % 3]]);
            if (i == j) continue;
            edges[{std::min(i, j), std::max(i, j)}].push_back(facing);
        }
    }
    std::vector<Vec3> by_id(ids.size());
    for (const auto& [key, i] : ids)
        by_id[i] = Vec3(double(key[0]), double(key[1]), double(key[2])) * 1e-7;
    std::vector<std::array<Eigen::Vector2d, 2>> out;
    for (const auto& [e, sides] : edges) {
        bool front = false, back = false;
        for (const int side : sides) (side > 0 ? front : back) = true;
        if (sides.size() == 1 || (front && back))
            out.push_back({to_image(by_id[e.first]), to_image(by_id[e.second])});
    }
    return out;
}

/// How far Cycles' smooth shading of a mesh can differ from native Phong.
struct SmoothMeshBound {
    /// Points where ensure_valid_reflection may act, ≥ kBandPixels from the
    /// silhouette (so on pixels validate holds to this row's bound).
    std::size_t bent_inside = 0;
    std::size_t bent_band = 0;  ///< ... and those within the silhouette band
    bool over_budget = false;   ///< the search stopped at kBendingBudget (treated as bent)
    double quantisation = 0;    ///< |Blender − native| from the 16-bit normals alone
};

/// validate's interior pixels have their 3×3 neighbourhood on the object: a
/// point nearer than 1 px to the silhouette is in the edge band. Less the
/// sampling's slack (samples ~0.15 px apart on silhouette triangles here).
constexpr double kBandPixels = 0.85;

/// Distance evaluations (sample × silhouette edge) a mesh may cost before its
/// search stops: a large OBJ is then treated as one Cycles may bend.
constexpr double kBendingBudget = 5e7;

/// Counts where ensure_valid_reflection may act: on a 20×20 barycentric grid
/// per triangle, the interpolated normal's margin below 0.01 (slack between
/// samples), split by distance to the silhouette; stops at the first point
/// inside the band.
void count_bending(const scene::TriangleMesh& m, const Projector& to_image, SmoothMeshBound& out) {
    std::vector<std::array<Eigen::Vector2d, 2>> edges;
    bool edges_ready = false;
    double cost = 0;
    constexpr int kGrid = 20;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto& tri = m.triangles[t];
        const Vec3 &a = m.positions[tri[0]], &b = m.positions[tri[1]], &c = m.positions[tri[2]];
        const Vec3 Ng = (b - a).cross(c - a).normalized();
        if (!Ng.allFinite()) continue;
        for (int u = 0; u <= kGrid; ++u)
            for (int v = 0; u + v <= kGrid; ++v) {
                const double wb = double(u) / kGrid, wc = double(v) / kGrid, wa = 1 - wb - wc;
                const Vec3 P = wa * a + wb * b + wc * c;
                const Vec3 N =
                    (wa * m.normals[tri[0]].normalized() + wb * m.normals[tri[1]].normalized() +
                     wc * m.normals[tri[2]].normalized())
                        .normalized();
                if (reflection_margin(Ng, N, to_image.view(P)) >= 0.01) continue;
                if (!edges_ready) edges = silhouette(m, to_image), edges_ready = true;
                const Eigen::Vector2d p = to_image(P);
                double d = std::numeric_limits<double>::infinity();
                for (const auto& e : edges) d = std::min(d, segment_distance(p, e[0], e[1]));
                (d < kBandPixels ? out.bent_band : out.bent_inside) += 1;
                cost += double(edges.size());
                if (out.bent_inside > 0) return;
                if (cost > kBendingBudget) {
                    out.over_budget = true;
                    return;
                }
            }
    }
}

/// Where ensure_valid_reflection may act (count_bending), and per triangle
/// the change of every light's term when the interpolated normal turns by
/// kCustomNormalTurn / |interpolated normal| (R by twice that), over the
/// range of angles its vertices span.
SmoothMeshBound smooth_mesh_bound(const scene::Scene& s, int index, const scene::TriangleMesh& m) {
    const scene::Camera& cam = s.camera;
    const bool ortho = cam.type == scene::CameraType::orthographic;
    const Vec3 forward = (cam.look_at - cam.position).normalized();
    const scene::Object& object = s.objects[std::size_t(index)];
    SmoothMeshBound out;
    for (std::size_t t = 0; t < m.triangle_count(); ++t) {
        const auto& tri = m.triangles[t];
        const int mi = m.material_ids.empty() ? object.material : m.material_ids[t];
        const scene::Material& mat = s.materials[std::size_t(mi)];
        double spread = 1;  // the least pairwise N·N' bounds |interpolated N|²
        for (int k = 0; k < 3; ++k)
            spread = std::min(spread, m.normals[tri[k]].normalized().dot(
                                          m.normals[tri[(k + 1) % 3]].normalized()));
        const double turn = kCustomNormalTurn / std::sqrt(std::max(spread, 0.1));
        Color sum = Color::Zero();
        for (const scene::Light& l : s.lights) {
            double phi_lo = 4, phi_hi = -1, th_lo = 4, th_hi = -1, f = 0;
            double jump = 4;  // at N·L = 0, R = −L: the highlight's angle where it switches
            for (int k = 0; k < 3; ++k) {
                const Vec3& P = m.positions[tri[k]];
                const Vec3 N = m.normals[tri[k]].normalized();
                const Vec3 V = ortho ? Vec3(-forward) : Vec3((cam.position - P).normalized());
                const auto [L, fk] = povray::native_light_at(l, P);
                const double side = N.dot(V) >= 0 ? 1.0 : -1.0;
                const Vec3 n = side * N;
                const double phi = angle(n, L);
                const double th =
                    mat.highlight == scene::Highlight::phong
                        ? angle(renderer::phong_reflection(n, L, renderer::lambert_cosine(n, L)), V)
                        : angle(n, (L + V).normalized());
                phi_lo = std::min(phi_lo, phi), phi_hi = std::max(phi_hi, phi);
                th_lo = std::min(th_lo, th), th_hi = std::max(th_hi, th);
                jump = std::min(jump, mat.highlight == scene::Highlight::phong
                                          ? angle(-L, V)
                                          : angle(n, (L + V).normalized()));
                f = std::max(f, fk);
            }
            const double spec_turn = mat.highlight == scene::Highlight::phong ? 2 * turn : turn;
            double d_spec = lobe_change(th_lo, th_hi, spec_turn, mat.m);
            if (phi_hi >= std::numbers::pi / 2 - turn && phi_lo <= std::numbers::pi / 2 + turn)
                d_spec =
                    std::max(d_spec, lobe(jump - 2 * spec_turn, mat.m));  // spec = 0 past N·L = 0
            sum += l.intensity * f * (mat.kd * mat.Od * turn + mat.ks * mat.Os * d_spec);
        }
        out.quantisation = std::max(out.quantisation, sum.maxCoeff());
    }
    count_bending(m, Projector(s), out);
    return out;
}

}  // namespace

void Rows::sphere(int index, const SphereTessellation& t) {
    FidelityEntry e{
        "shape.sphere", fmt::format("objects[{}]", index), Fidelity::approximate,
        fmt::format("Blender has no analytic sphere: UV mesh {} rings x {} segments, "
                    "radial custom normals, every facet within {:.3g} world units "
                    "({:.3g} px <= {} px) inside the sphere; shadow_terminator_geometry_offset {} "
                    "keeps facets from shadowing their neighbours near the "
                    "terminator (not part of the bound)",
                    t.rings, t.segments, t.depth, t.depth_pixels, kSphereTolerancePixels,
                    kSphereTerminatorOffset),
        std::nullopt};
    if (t.shading_bound) {
        e.why += fmt::format(
            "; derived shading bound {:.3g} (absolute) on interior pixels (the {} whose 3x3 "
            "neighbourhood's rays hit the sphere, each at its own ray): along each ray Blender "
            "shades a facet point within the "
            "shell of the facet depth, with its own radial normal and the same V; the bound "
            "is the largest change of the equation between the true hit and any point of "
            "that reach (evaluated exactly), plus what the 16-bit custom normals add",
            *t.shading_bound, t.interior_pixels);
        e.bound = Bound{*t.shading_bound, BoundKind::absolute};
    } else {
        e.why += "; transform is not a similarity (an ellipsoid): no derived shading bound";
    }
    m_objects.push_back(std::move(e));
}

void Rows::mesh(int index, const scene::TriangleMesh& world, scene::Shading mode) {
    const std::string subject = fmt::format("objects[{}]", index);
    switch (mode) {
        case scene::Shading::flat: {
            const double bound = povray::flat_shading_bound(m_scene, index, world);
            FidelityEntry e{"shading.flat", subject,
                            bound == 0 ? Fidelity::exact : Fidelity::approximate,
                            "faceted mesh: Cycles evaluates the face normal per pixel, native flat "
                            "once per face at its centroid; they differ as L, V and f_att vary "
                            "across a face (bound from each face's bounding ball)",
                            Bound{bound, BoundKind::absolute}};
            if (!std::isfinite(bound)) {
                e.status = Fidelity::unsupported;
                e.bound.reset();
            }
            m_objects.push_back(std::move(e));
            return;
        }
        case scene::Shading::gouraud:
            m_objects.push_back({"shading.gouraud", subject, Fidelity::unsupported,
                                 "Cycles has no Gouraud shading: exported smooth (normals "
                                 "interpolated per pixel, Phong), which differs wherever lighting "
                                 "is not linear across a triangle",
                                 std::nullopt});
            return;
        case scene::Shading::automatic:
            m_objects.push_back({"shading.auto", subject, Fidelity::unsupported,
                                 "auto is decided per mesh by the native renderer at render time: "
                                 "exported smooth; compare with an explicit shading mode",
                                 std::nullopt});
            return;
        case scene::Shading::phong:
            break;
    }
    if (!world.has_vertex_normals()) {
        m_objects.push_back(
            {"shading.phong", subject, Fidelity::exact,
             "faceted mesh (no vertex normals): the face normal per pixel, as native",
             std::nullopt});
        return;
    }
    // Two causes, kept apart: the 16-bit custom normals (derived, per mesh)
    // and ensure_valid_reflection (measured: it acts only where the view
    // reflected about the normal would go below the surface).
    const SmoothMeshBound b = smooth_mesh_bound(m_scene, index, world);
    FidelityEntry e{
        "shading.phong", subject, Fidelity::approximate,
        fmt::format("smooth mesh with custom split normals, interpolated barycentrically and "
                    "renormalised per pixel as native Phong, but Blender stores a custom normal "
                    "as two 16-bit angles per corner (BKE unit_float_to_short): each can turn "
                    "by {:.3g} rad, which changes this mesh's shading by <= {:.3g} (derived per "
                    "triangle from the angles its vertices' N.L and highlight span)",
                    kCustomNormalTurn, b.quantisation),
        Bound{b.quantisation, BoundKind::absolute}};
    if (b.bent_inside > 0 || b.over_budget) {
        e.why += fmt::format(
            "; and Cycles 3.4 turns a normal towards the face where the view reflected about "
            "it would go below the surface (ensure_valid_reflection), which this camera {} "
            "(grazing views, internal silhouettes): bound {:g} absolute, measured on the "
            "built-in teapot-phong at 256x256 ({:g} on interior pixels, off creases and shadow "
            "edges); not tight: the "
            "bending's effect is not derived, so another mesh or camera may stay far below "
            "that measurement",
            b.over_budget ? std::string("may make possible inside the silhouette band (the "
                                        "search stopped at its budget: a large mesh)")
                          : fmt::format("makes possible at sampled points of this mesh >= {} "
                                        "px inside its silhouette",
                                        kBandPixels),
            kSmoothMeshBound, kSmoothMeshMeasured);
        e.bound->value = std::max(b.quantisation, kSmoothMeshBound);
    } else {
        e.why += fmt::format(
            "; ensure_valid_reflection can act only within {} px of the silhouette ({} sampled "
            "points), in the edge band outside the interior pixels this bound is for",
            kBandPixels, b.bent_band);
    }
    m_objects.push_back(std::move(e));
}

FidelityTable Rows::finish() const {
    FidelityTable t;
    t.renderer = "blender";
    camera_rows(m_scene, t);
    material_rows(m_scene, t);
    light_rows(m_scene, m_mode, t);
    scene_rows(m_scene, t);
    for (const FidelityEntry& e : m_objects) t.add(e);
    t.add({"output.precision", "", Fidelity::exact,
           "32-bit float OpenEXR per term, added in double and stored as float", std::nullopt});
    return t;
}

}  // namespace shadecheck::exporters::blender
