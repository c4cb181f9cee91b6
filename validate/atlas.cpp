// The failure atlas (docs/design.md, "Principles"): each regime is a scene under
// scenes/atlas/, a measurement, and the behaviour theory expects. A regime
// passes when the method fails the way theory says (and never with a NaN);
// the report shows its images, its error map and a sentence on why.
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <map>

#include "compare/error_maps.h"
#include "compare/png_writer.h"
#include "exporters/gl/exporter.h"
#include "renderer/display.h"
#include "renderer/raytrace/bvh.h"
#include "renderer/raytrace/raytracer.h"
#include "renderer/surface_shader.h"
#include "renderer/world.h"
#include "scene/loader.h"
#include "validate/closed_form_shading.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

struct Atlas {
    Context& c;
    const scene::Scene& s;
    std::string dir;
    Json rec;

    renderer::Render draw(const scene::Scene& sc, scene::Method m,
                          std::optional<scene::ShadowMode> sh = {}, std::optional<double> bias = {},
                          int resolution = 0) {
        renderer::RenderOptions o;
        o.method = m;
        o.shadows = sh;
        if (bias) o.shadow_map.bias = *bias;
        if (resolution) o.shadow_map.resolution = resolution;
        return renderer::render(sc, o);
    }
    void image(const std::string& label, const renderer::Render& r, const std::string& file,
               renderer::Display d = renderer::Display::clamp) {
        compare::Rgb8Image img{r.width, r.height, renderer::to_display_srgb8(r.rgb, d)};
        const fs::path p = c.options.out / dir / file;
        fs::create_directories(p.parent_path());
        compare::write_png(p, img);
        rec["images"].push_back({{"label", label}, {"file", dir + "/" + file}});
    }
    void error_map(const std::string& label, const renderer::Render& a, const renderer::Render& b,
                   const std::string& file) {
        compare::CompareOptions o;
        o.ssim = o.flip = o.shift = false;
        const compare::CompareResult r = compare::compare_images(to_image(a), to_image(b), o);
        const fs::path p = c.options.out / dir / file;
        compare::write_png(p, compare::abs_error_image(r, compare::default_scale(r)));
        rec["images"].push_back({{"label", label + fmt::format(" (|B−A|, full scale {:.3g})",
                                                               compare::default_scale(r))},
                                 {"file", dir + "/" + file}});
    }
    void verdict(bool ok, const std::string& measured) {
        rec["verdict"] = to_string(ok ? Verdict::pass : Verdict::failure);
        rec["reason"] = measured;
    }
};

std::size_t nonfinite(const renderer::Render& r) {
    return std::size_t(
        std::count_if(r.rgb.begin(), r.rgb.end(), [](float v) { return !std::isfinite(v); }));
}

double luminance(const renderer::Render& r, std::size_t p) {
    return 0.2126 * r.rgb[3 * p] + 0.7152 * r.rgb[3 * p + 1] + 0.0722 * r.rgb[3 * p + 2];
}

/// Interior pixel: this object and its 8 neighbours (2 pixels from any edge).
bool interior(const renderer::Render& r, int i, int j, int reach = 2) {
    const float id = r.object_id[std::size_t(j) * std::size_t(r.width) + std::size_t(i)];
    if (id <= 0) return false;
    for (int dj = -reach; dj <= reach; ++dj)
        for (int di = -reach; di <= reach; ++di) {
            const int x = i + di, y = j + dj;
            if (x < 0 || y < 0 || x >= r.width || y >= r.height ||
                r.object_id[std::size_t(y) * std::size_t(r.width) + std::size_t(x)] != id)
                return false;
        }
    return true;
}

double max_interior_diff(const renderer::Render& a, const renderer::Render& b) {
    double m = 0;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i)
            if (interior(a, i, j, 1) && interior(b, i, j, 1))
                for (int k = 0; k < 3; ++k) {
                    const std::size_t p =
                        3 * (std::size_t(j) * std::size_t(a.width) + std::size_t(i)) +
                        std::size_t(k);
                    m = std::max(m, double(std::abs(a.rgb[p] - b.rgb[p])));
                }
    return m;
}

/// Largest first (step) and second (kink) differences of luminance along rows,
/// on pixels where the smooth reference `lit` is above `floor` (away from the
/// terminator, where max(N·L, 0) kinks of its own) and faces the viewer
/// (N·V > 0.6: away from the limb, where a sphere's shading curves fast).
std::pair<double, double> steps_and_kinks(const renderer::Render& r, const renderer::Render& lit,
                                          double floor, const Vec3& V) {
    double step = 0, kink = 0;
    for (int j = 0; j < r.height; ++j)
        for (int i = 1; i + 1 < r.width; ++i) {
            if (!interior(r, i - 1, j, 3) || !interior(r, i, j, 3) || !interior(r, i + 1, j, 3))
                continue;
            const std::size_t p = std::size_t(j) * std::size_t(r.width) + std::size_t(i);
            if (luminance(lit, p - 1) < floor || luminance(lit, p + 1) < floor) continue;
            bool facing = true;
            for (std::size_t q : {p - 1, p, p + 1})
                facing &= lit.normal[3 * q] * V.x() + lit.normal[3 * q + 1] * V.y() +
                              lit.normal[3 * q + 2] * V.z() >
                          0.6;
            if (!facing) continue;
            const double l0 = luminance(r, p - 1), l1 = luminance(r, p), l2 = luminance(r, p + 1);
            step = std::max(step, std::abs(l2 - l1));
            kink = std::max(kink, std::abs(l2 - 2 * l1 + l0));
        }
    return {step, kink};
}

void gouraud_missed_highlight(Atlas& a) {
    scene::Scene phong = a.s, gouraud = a.s;
    phong.objects[0].shading = scene::Shading::phong;
    gouraud.objects[0].shading = scene::Shading::gouraud;
    const auto P = a.draw(phong, scene::Method::raytrace),
               G = a.draw(gouraud, scene::Method::raytrace);
    double peak_p = 0, peak_g = 0;
    for (std::size_t p = 0; p < P.object_id.size(); ++p)
        peak_p = std::max(peak_p, luminance(P, p)), peak_g = std::max(peak_g, luminance(G, p));
    a.image("A: Phong shading (per-pixel normals)", P, "phong.png");
    a.image("B: Gouraud shading (per-vertex colours)", G, "gouraud.png");
    a.error_map("Gouraud against Phong", P, G, "error.png");
    const bool ok = peak_g < 0.75 * peak_p && nonfinite(P) + nonfinite(G) == 0;
    a.verdict(ok, fmt::format("peak luminance: Phong {:.3f}, Gouraud {:.3f} ({:.0f}% of Phong)",
                              peak_p, peak_g, 100 * peak_g / std::max(1e-12, peak_p)));
}

void mach_bands(Atlas& a) {
    scene::Scene s = a.s;
    std::map<std::string, renderer::Render> r;
    for (auto sh : {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong}) {
        s.objects[0].shading = sh;
        r[scene::to_string(sh)] = a.draw(s, scene::Method::raytrace);
    }
    // The smooth answer: the analytic sphere (Phong on a mesh kinks too, more weakly).
    const auto ts = std::get<scene::TessellatedSphere>(s.objects[0].shape);
    s.objects[0].shape = scene::Sphere{ts.center, ts.radius};
    s.objects[0].mesh = {};
    r["analytic"] = a.draw(s, scene::Method::raytrace);
    const double floor = 0.25;  // well above the terminator (ambient 0.008, diffuse up to 0.51)
    const Vec3 V = (a.s.camera.position - a.s.camera.look_at).normalized();
    const renderer::Render& smooth = r["analytic"];
    const auto [fs_, fk] = steps_and_kinks(r["flat"], smooth, floor, V);
    const auto [gs, gk] = steps_and_kinks(r["gouraud"], smooth, floor, V);
    const auto [ps, pk] = steps_and_kinks(r["phong"], smooth, floor, V);
    const auto [as, ak] = steps_and_kinks(smooth, smooth, floor, V);
    for (const char* n : {"flat", "gouraud", "phong", "analytic"})
        a.image(n, r[n], std::string(n) + ".png");
    a.error_map("flat against the analytic sphere", smooth, r["flat"], "flat-error.png");
    a.error_map("Gouraud against the analytic sphere", smooth, r["gouraud"], "gouraud-error.png");
    const bool ok = fs_ > 4 * as && gk > 3 * ak && gs < fs_;
    a.verdict(ok,
              fmt::format(
                  "largest step between neighbours: flat {:.4f}, Gouraud {:.4f}, Phong {:.4f}, "
                  "analytic {:.4f}; largest kink (second difference): flat {:.4f}, Gouraud {:.4f}, "
                  "Phong {:.4f}, analytic {:.4f}",
                  fs_, gs, ps, as, fk, gk, pk, ak));
}

void shadow_acne(Atlas& a) {
    const auto ray = a.draw(a.s, scene::Method::raytrace, scene::ShadowMode::ray);
    const auto acne = a.draw(a.s, scene::Method::raster, scene::ShadowMode::map, 0.0, 512);
    const auto biased = a.draw(a.s, scene::Method::raster, scene::ShadowMode::map, 1.0, 512);
    auto wrong = [&](const renderer::Render& m) {
        std::size_t n = 0, total = 0;
        for (int j = 0; j < m.height; ++j)
            for (int i = 0; i < m.width; ++i) {
                if (!interior(ray, i, j)) continue;
                ++total;
                const std::size_t p = std::size_t(j) * std::size_t(m.width) + std::size_t(i);
                n += std::abs(luminance(m, p) - luminance(ray, p)) > 0.02;
            }
        return 100.0 * double(n) / double(std::max<std::size_t>(1, total));
    };
    const double p0 = wrong(acne), p1 = wrong(biased);
    a.image("A: shadow rays", ray, "ray.png");
    a.image("B: shadow map 512², bias 0 (acne)", acne, "bias0.png");
    a.image("C: shadow map 512², bias 1 texel", biased, "bias1.png");
    a.error_map("bias 0 against shadow rays", ray, acne, "bias0-error.png");
    a.error_map("bias 1 against shadow rays", ray, biased, "bias1-error.png");
    a.verdict(p0 > 5 && p1 < 1 && p1 < p0,
              fmt::format("object pixels off by > 0.02: bias 0 {:.2f}%, bias 1 {:.2f}%", p0, p1));
}

void inverse_square(Atlas& a) {
    scene::Scene clamped = a.s;
    clamped.lights[0].attenuation = {scene::AttenuationModel::quadratic, 1, 0, 1};
    const auto inv = a.draw(a.s, scene::Method::raytrace),
               q = a.draw(clamped, scene::Method::raytrace);
    const double max_inv = *std::max_element(inv.rgb.begin(), inv.rgb.end());
    const double max_q = *std::max_element(q.rgb.begin(), q.rgb.end());
    const double bound = a.s.materials[0].kd * a.s.lights[0].intensity.maxCoeff();
    a.image("1/d², clamp display (saturated)", inv, "inverse-square-clamp.png");
    a.image("1/d², log display: the falloff is visible", inv, "inverse-square-log.png",
            renderer::Display::log);
    a.image("min(1/(1+d²),1), clamp display", q, "clamped.png");
    a.error_map("clamped model against 1/d²", inv, q, "error.png");
    const bool ok =
        max_inv > 1000 && max_q <= bound * (1 + 1e-6) && nonfinite(inv) + nonfinite(q) == 0;
    a.verdict(
        ok,
        fmt::format("max 1/d² value {:.4g} (light 0.01 above the plane); clamped model max {:.4g} "
                    "<= kd·Ip = {:.3g}; non-finite values {}",
                    max_inv, max_q, bound, nonfinite(inv) + nonfinite(q)));
}

void grazing_terminator(Atlas& a) {
    scene::Scene analytic = a.s;
    const auto ts = std::get<scene::TessellatedSphere>(analytic.objects[0].shape);
    analytic.objects[0].shape = scene::Sphere{ts.center, ts.radius};
    analytic.objects[0].mesh = {};
    const Vec3 L = -a.s.lights[0].direction.normalized();
    auto self_shadowed = [&](const scene::Scene& sc, renderer::Render& shown) {
        shown = a.draw(sc, scene::Method::raytrace, scene::ShadowMode::ray);
        const auto off = a.draw(sc, scene::Method::raytrace, scene::ShadowMode::none);
        std::size_t n = 0;
        double worst_cos = 0;
        for (std::size_t p = 0; p < shown.object_id.size(); ++p) {
            if (shown.object_id[p] <= 0) continue;
            const double ndotl = shown.normal[3 * p] * L.x() + shown.normal[3 * p + 1] * L.y() +
                                 shown.normal[3 * p + 2] * L.z();
            if (ndotl > 0.02 && luminance(shown, p) < luminance(off, p) - 1e-3)
                ++n, worst_cos = std::max(worst_cos, ndotl);
        }
        return std::pair<std::size_t, double>{n, worst_cos};
    };
    renderer::Render tess, ana;
    const auto [nt, ct] = self_shadowed(a.s, tess);
    const auto [na, ca] = self_shadowed(analytic, ana);
    a.image("A: analytic sphere, shadow rays", ana, "analytic.png");
    a.image("B: 12×6 tessellated sphere, smooth normals, shadow rays", tess, "tessellated.png");
    a.error_map("tessellated against analytic", ana, tess, "error.png");
    a.verdict(
        nt > 0 && na == 0 && ct < 0.6,
        fmt::format("pixels lit by their shading normal but shadowed by the facets: tessellated {} "
                    "(largest N·L among them {:.3f}), analytic {}",
                    nt, ct, na));
}

void exponent_extremes(Atlas& a) {
    scene::Scene no_spec = a.s;
    for (auto& m : no_spec.materials) m.ks = 0;
    const auto r = a.draw(a.s, scene::Method::raytrace),
               d = a.draw(no_spec, scene::Method::raytrace);
    // spec term per pixel, split by sphere (object 1: m = 0.5, object 2: m = 1000)
    double jump = 0, peak = 0;
    std::size_t half = 0;
    std::vector<double> spec(r.object_id.size());
    for (std::size_t p = 0; p < spec.size(); ++p) spec[p] = luminance(r, p) - luminance(d, p);
    for (int j = 0; j < r.height; ++j)
        for (int i = 0; i + 1 < r.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(r.width) + std::size_t(i);
            if (r.object_id[p] == 1 && interior(r, i, j) && interior(r, i + 1, j))
                jump = std::max(jump, std::abs(spec[p + 1] - spec[p]));
            if (r.object_id[p] == 2) peak = std::max(peak, spec[p]);
        }
    for (std::size_t p = 0; p < spec.size(); ++p)
        half += r.object_id[p] == 2 && spec[p] > 0.5 * peak;
    a.image("m = 0.5 (left) and m = 1000 (right)", r, "render.png");
    a.image("without the specular term", d, "diffuse.png");
    a.error_map("specular term alone", d, r, "specular.png");
    const bool ok = jump > 0.05 && peak > 0.05 && half <= 40 && nonfinite(r) == 0;
    a.verdict(
        ok, fmt::format(
                "m = 0.5: the specular term jumps by {:.3f} between neighbours at the terminator; "
                "m = 1000: sampled peak {:.3f}, {} pixel(s) above half of it",
                jump, peak, half));
}

void degenerate_mesh(Atlas& a) {
    std::size_t bad = 0, warnings = 0;
    double worst = 0;
    renderer::Render shown;
    for (auto sh : {scene::Shading::flat, scene::Shading::gouraud, scene::Shading::phong}) {
        scene::Scene s = a.s;
        s.objects[0].shading = sh;
        const auto ra = a.draw(s, scene::Method::raster), rt = a.draw(s, scene::Method::raytrace);
        bad += nonfinite(ra) + nonfinite(rt);
        warnings = std::max(warnings, rt.warnings.size() + s.warnings.size());
        worst = std::max(worst, max_interior_diff(ra, rt));
        if (sh == scene::Shading::gouraud) {
            shown = rt;
            a.image("raster, Gouraud", ra, "raster.png");
            a.error_map("raster against raytrace", rt, ra, "error.png");
        }
    }
    a.image("raytrace, Gouraud", shown, "raytrace.png");
    a.rec["warnings"] = shown.warnings;
    a.verdict(
        bad == 0 && warnings > 0 && worst < 1e-4,
        fmt::format(
            "non-finite values {}; repair warnings {}; raster vs raytrace interior max |d| {:.3g}",
            bad, warnings, worst));
}

void near_plane(Atlas& a) {
    const auto ra = a.draw(a.s, scene::Method::raster), rt = a.draw(a.s, scene::Method::raytrace);
    const double worst = max_interior_diff(ra, rt);
    std::size_t covered = 0;
    for (float id : rt.object_id) covered += id > 0;
    a.image("raster (triangles clipped at the near plane)", ra, "raster.png");
    a.image("raytrace (hits nearer than the near plane ignored)", rt, "raytrace.png");
    a.error_map("raster against raytrace", rt, ra, "error.png");
    const double share = 100.0 * double(covered) / double(rt.object_id.size());
    a.verdict(
        worst < 1e-4 && nonfinite(ra) + nonfinite(rt) == 0 && share > 90,
        fmt::format(
            "interior max |raster − raytrace| {:.3g}; {:.1f}% of pixels covered; non-finite {}",
            worst, share, nonfinite(ra) + nonfinite(rt)));
}

void depth_cue(Atlas& a) {
    scene::Scene plain = a.s;
    plain.depth_cue.reset();
    const auto r = a.draw(a.s, scene::Method::raytrace),
               raster = a.draw(a.s, scene::Method::raster),
               i0 = a.draw(plain, scene::Method::raytrace);
    const auto& dc = *a.s.depth_cue;
    std::size_t object = 0, between = 0, outside = 0;
    for (std::size_t p = 0; p < r.object_id.size(); ++p) {
        if (r.object_id[p] <= 0) continue;
        ++object;
        const double den = i0.rgb[3 * p + 2] - dc.color.z(), num = r.rgb[3 * p + 2] - dc.color.z();
        if (std::abs(den) < 0.05) continue;
        const double s = num / den;
        outside += s < dc.s_far - 1e-4 || s > dc.s_near + 1e-4;
        between += s > dc.s_far + 0.05 && s < dc.s_near - 0.05;
    }
    a.image("raytrace", r, "raytrace.png");
    a.image("without depth cue", i0, "plain.png");
    a.error_map("raster against raytrace (the step moves by a sample)", r, raster, "error.png");
    const double pct = 100.0 * double(between) / double(std::max<std::size_t>(1, object));
    a.verdict(pct < 2 && outside == 0 && nonfinite(r) + nonfinite(raster) == 0,
              fmt::format(
                  "{:.2f}% of object pixels have s strictly between s_far and s_near (the band is "
                  "narrower than a pixel); s outside [s_far, s_near]: {}",
                  pct, outside));
}

/// The closed form of both Gouraud interpolations at every pixel whose
/// primary ray hits the scene's first mesh: vertex colours from the
/// unshadowed equation (evaluate_at, the seen side's vertex normals), the
/// pixel centre's screen-space weights λ' in the triangle's projected
/// vertices, and the perspective-correct λ_i = (λ'_i/z_i) / Σ_j λ'_j/z_j.
struct GouraudForms {
    renderer::Render screen, perspective;  ///< `like`'s planes, rgb replaced where covered
    std::vector<std::uint8_t> covered;
};

GouraudForms gouraud_forms(const scene::Scene& s, const renderer::Render& like) {
    const renderer::World world(s, scene::Shading::gouraud);
    const renderer::raytrace::Bvh bvh(world);
    const renderer::raster::VisibilityBuffer vis = renderer::raytrace::trace_primary(world, bvh);
    const renderer::CameraModel& cam = world.camera();
    GouraudForms out{like, like, std::vector<std::uint8_t>(like.object_id.size(), 0)};
    for (int j = 0; j < like.height; ++j)
        for (int i = 0; i < like.width; ++i) {
            const std::size_t p = vis.index(i, j);
            const renderer::SurfaceHit& hit = vis.hits[p];
            if (!std::isfinite(vis.depth[p]) || hit.primitive >= world.triangle_count()) continue;
            const renderer::PrimitiveRef ref = world.resolve(hit.primitive);
            const scene::TriangleMesh& mesh = ref.mesh->mesh;
            const auto& tri = mesh.triangles[ref.triangle];
            const ScreenWeights w = screen_weights(
                cam, {mesh.positions[tri[0]], mesh.positions[tri[1]], mesh.positions[tri[2]]},
                i + 0.5, j + 0.5);
            const std::array<double, 3> lp = w.perspective();
            const double side = renderer::seen_side(world, mesh, ref.triangle);
            Color cs = Color::Zero(), cp = Color::Zero();
            for (int k = 0; k < 3; ++k) {
                const Vec3 N = mesh.has_vertex_normals() ? mesh.normals[tri[k]]
                                                         : ref.mesh->face_normals[ref.triangle];
                const Color v =
                    renderer::evaluate_at(world, world.material(*ref.mesh, ref.triangle),
                                          mesh.positions[tri[k]], side * N);
                cs += w.screen[std::size_t(k)] * v;
                cp += lp[std::size_t(k)] * v;
            }
            for (int k = 0; k < 3; ++k) {
                out.screen.rgb[3 * p + std::size_t(k)] = float(cs[k]);
                out.perspective.rgb[3 * p + std::size_t(k)] = float(cp[k]);
            }
            out.covered[p] = 1;
        }
    return out;
}

/// |a − b| relative to max(|b|, 0.01), the worst channel.
double rel(double a, double b) {
    return std::abs(a - b) / std::max(std::abs(b), 0.01);
}

void gouraud_screen_space(Atlas& a) {
    renderer::RenderOptions o;
    o.method = scene::Method::raytrace;
    const renderer::Render P = renderer::render(a.s, o);
    o.gouraud_interpolation = renderer::GouraudInterpolation::screen;
    const renderer::Render S = renderer::render(a.s, o);
    o.method = scene::Method::raster;
    const renderer::Render S_raster = renderer::render(a.s, o);
    const GouraudForms f = gouraud_forms(a.s, P);
    // On interior pixels: native against each closed form, the measured
    // error of screen space (S − P) against the predicted one, and the
    // predicted error's size.
    double native_p = 0, native_s = 0, native_raster = 0, error_fit = 0, predicted = 0;
    std::size_t pixels = 0;
    const auto each_interior = [&](const auto& f_) {
        for (int j = 0; j < P.height; ++j)
            for (int i = 0; i < P.width; ++i) {
                const std::size_t p = std::size_t(j) * std::size_t(P.width) + std::size_t(i);
                if (f.covered[p] && interior(P, i, j, 1) && interior(S_raster, i, j, 1))
                    for (std::size_t k = 0; k < 3; ++k) f_(3 * p + k);
            }
    };
    each_interior([&](std::size_t q) {
        ++pixels;
        const double pp = f.perspective.rgb[q], ps = f.screen.rgb[q];
        native_p = std::max(native_p, rel(P.rgb[q], pp));
        native_s = std::max(native_s, rel(S.rgb[q], ps));
        native_raster = std::max(native_raster, rel(S_raster.rgb[q], ps));
        error_fit = std::max(error_fit, rel(double(S.rgb[q]) - P.rgb[q] + pp, ps));
        predicted = std::max(predicted, rel(ps, pp));
    });
    pixels /= 3;
    a.image("A: native, perspective-correct Gouraud (the default)", P, "perspective.png");
    a.image("B: native, screen-space Gouraud (--gouraud-interpolation screen)", S, "screen.png");
    a.error_map("predicted error of screen space (closed form)", f.perspective, f.screen,
                "predicted-error.png");
    a.error_map("measured error of screen space (native B against A)", P, S, "measured-error.png");
    constexpr double kExact = 1e-5;  // native against its closed forms, relative
    bool ok = pixels > 0 && native_p <= kExact && native_s <= kExact && native_raster <= kExact &&
              predicted > 0.05 && nonfinite(P) + nonfinite(S) + nonfinite(S_raster) == 0;
    std::string reason = fmt::format(
        "on {} interior pixels: predicted error of screen space up to {:.3g} relative; native "
        "against the closed forms: perspective {:.2g}, screen {:.2g} (raster {:.2g}); measured "
        "error against the predicted one {:.2g} (within {:g})",
        pixels, predicted, native_p, native_s, native_raster, error_fit, kExact);
    // GL (perspective-correct) beside them: with perspective-correct native
    // within the GL Gouraud bound, and off from screen space by the predicted
    // amount.
    ReferenceState* gl = a.c.find("gl");
    if (!gl || !gl->available) {
        reason += fmt::format("; GL not compared: {}",
                              gl ? gl->reason : "not among this run's renderers (--renderers)");
        // As a chart's missing point: an ERROR unless --allow-missing (run.cpp).
        if (gl)
            a.rec["reference_status"] = Json::array(
                {{{"renderer", gl->ref->name()}, {"status", "skipped"}, {"reason", gl->reason}}});
    } else if (ReferenceOutcome g = reference_render(a.c, *gl, a.s);
               !g.render || g.render->image.rgb.size() != P.rgb.size()) {
        ok = false;
        reason += "; GL: " + (g.render ? std::string("image of another size") : g.reason);
    } else {
        renderer::Render G = P;
        std::copy(g.render->image.rgb.begin(), g.render->image.rgb.end(), G.rgb.begin());
        double gl_p = 0, gl_fit = 0;
        each_interior([&](std::size_t q) {
            gl_p = std::max(gl_p, rel(G.rgb[q], P.rgb[q]));
            // S − GL against the predicted S − P.
            gl_fit = std::max(
                gl_fit, rel(double(S.rgb[q]) - G.rgb[q] + f.perspective.rgb[q], f.screen.rgb[q]));
        });
        const double bound = exporters::gl::kMeshResidual;
        a.image("C: OpenGL (Mesa llvmpipe), perspective-correct Gouraud", G, "gl.png");
        a.error_map("native screen space (B) against GL (C)", G, S, "gl-error.png");
        ok &= gl_p <= bound && gl_fit <= bound;
        reason += fmt::format(
            "; GL ({}) against native perspective-correct: {:.2g} relative (bound {:g}); native "
            "screen space against GL off by the predicted error within {:.2g}",
            g.render->version, gl_p, bound, gl_fit);
    }
    a.verdict(ok, reason);
}

struct Regime {
    const char* file;
    const char* title;
    const char* expected;
    const char* why;
    void (*run)(Atlas&);
};

const std::vector<Regime>& regimes() {
    static const std::vector<Regime> r = {
        {"gouraud-missed-highlight", "Gouraud's missed highlight",
         "Gouraud's peak is below 75% of Phong's: the highlight falls between vertices.",
         "Gouraud evaluates the equation at vertices and interpolates colours; a highlight "
         "narrower than a "
         "triangle (m = 200 on a 10×5 sphere) lies between vertices and is lost or smeared.",
         gouraud_missed_highlight},
        {"mach-bands", "Mach bands of flat and Gouraud shading",
         "Flat shading steps between facets (> 4× the analytic sphere's largest step); Gouraud is "
         "continuous "
         "but kinks (> 3× the analytic sphere's largest second difference).",
         "Flat shading is constant per facet, so intensity jumps at every edge; Gouraud is "
         "continuous but "
         "its slope changes at edges, which the eye amplifies into Mach bands.",
         mach_bands},
        {"shadow-acne", "Shadow-map acne against bias",
         "With bias 0, more than 5% of lit pixels are wrongly shadowed; with a 1-texel "
         "slope-scaled bias, "
         "under 1%.",
         "A shadow map stores depth at texel centres; a surface compared with its own quantised "
         "depth "
         "shadows itself in stripes unless the comparison is biased.",
         shadow_acne},
        {"inverse-square-near-light", "1/d² near the light",
         "1/d² exceeds 1000 under a light 0.01 above the plane; min(1/(1+d²), 1) stays ≤ kd·Ip; no "
         "NaN or Inf; "
         "only the log display shows the falloff.",
         "Inverse-square falloff is unbounded as d → 0; the seed's clamped quadratic model is "
         "bounded by 1, "
         "which is why it exists.",
         inverse_square},
        {"grazing-terminator", "A grazing light at the terminator",
         "On the tessellated sphere some pixels that the smooth normal says are lit are shadowed "
         "by the "
         "facets, all near the terminator (N·L < 0.6); on the analytic sphere none.",
         "Interpolated normals describe a smooth surface, but shadow rays hit the flat facets: "
         "near the "
         "terminator a facet shadows its neighbour (the shadow-terminator problem).",
         grazing_terminator},
        {"exponent-extremes", "m at 0.5 and at 1000",
         "m = 0.5: the specular term jumps by > 0.05 at the terminator; m = 1000: the highlight "
         "covers at most "
         "40 pixels above half its sampled peak.",
         "(R·V)^0.5 is still large where N·L reaches 0, and the equation's cut (spec = 0 where N·L "
         "≤ 0) "
         "makes a hard edge; (R·V)^1000 is a highlight narrower than a few pixels, sampled by one "
         "ray each.",
         exponent_extremes},
        {"degenerate-mesh", "Degenerate triangles and zero normals",
         "Every method and shading mode renders without NaN or Inf, the repair is reported, and "
         "raster and "
         "raytrace still agree on interior pixels.",
         "Zero-area triangles have no normal and zero vertex normals cannot be normalised; both "
         "must be "
         "repaired or left out, never turned into NaN.",
         degenerate_mesh},
        {"near-plane-cut", "The near plane cutting geometry",
         "With the eye inside a tessellated sphere, raster (clipping at the near plane) and "
         "raytrace agree "
         "on interior pixels; no NaN.",
         "Triangles that cross the eye plane project to infinity; they must be clipped at the near "
         "plane, "
         "never divided by w ≤ 0.",
         near_plane},
        {"depth-cue-near-far", "Depth cue with near close to far",
         "s jumps from s_near to s_far in under a pixel (< 2% of pixels in between) and never "
         "leaves "
         "[s_far, s_near]; no NaN.",
         "s is linear in depth between near and far; with far − near = 1e-4 the ramp is a step, "
         "and the "
         "division by (far − near) must not produce values outside the range.",
         depth_cue},
        {"gouraud-screen-space", "Screen-space Gouraud under perspective",
         "Screen-space (scan-line) Gouraud differs from perspective-correct Gouraud by the "
         "predicted error (> 5% here), native holds both closed forms within 1e-5, and GL, "
         "perspective-correct, agrees with native's perspective-correct Gouraud within its "
         "Gouraud bound (2e-4) and differs from screen space by the predicted amount.",
         "The lecture notes' incremental Gouraud interpolates colours linearly along edges and "
         "spans on screen; the point seen moves non-linearly across a triangle under "
         "perspective, so screen weights λ' differ from the surface's λ_i = (λ'_i/z_i) / Σ_j "
         "λ'_j/z_j. A coarse floor at a grazing angle, spanning depths 2 to 34 in three "
         "triangles, with the light near its close end, makes the gap large.",
         gouraud_screen_space},
    };
    return r;
}

}  // namespace

std::vector<Item> atlas_items(const fs::path& atlas_dir) {
    std::vector<Item> items;
    for (const Regime& r : regimes())
        items.push_back({"atlas", r.file, atlas_dir / (std::string(r.file) + ".json")});
    return items;
}

Json run_atlas(Context& c, const Item& item) {
    const Regime* regime = nullptr;
    for (const Regime& r : regimes())
        if (item.name == r.file) regime = &r;
    Json rec = {{"name", item.name}};
    if (!regime)
        return {{"name", item.name},
                {"verdict", to_string(Verdict::error)},
                {"reason", "unknown atlas regime"}};
    c.progress("atlas " + item.name);
    const scene::Scene s = scene::load_scene(item.file);
    Atlas a{c, s, "atlas/" + item.name, rec};
    a.rec["title"] = regime->title;
    a.rec["expected"] = regime->expected;
    a.rec["why"] = regime->why;
    a.rec["scene"] = "atlas/" + item.file.filename().string();
    a.rec["images"] = Json::array();
    regime->run(a);
    return a.rec;
}

}  // namespace shadecheck::validate
