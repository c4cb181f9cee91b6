#include "validate/diagnose.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "renderer/camera.h"
#include "renderer/illumination.h"
#include "scene/error.h"

namespace shadecheck::validate {

namespace {

/// The factor that keeps a quadratic clamp min(1/(F·q), 1) from acting: with
/// the coefficients multiplied by F and Ip by F, F·Ip/(F·q) = Ip/q wherever
/// F·q ≥ 1, i.e. everywhere but within 1e-9 of the light.
constexpr double kNoClamp = 1e9;

const std::vector<CatalogueEntry> kCatalogue = {
    {"inverse-distance", "attenuation 1/d where 1/d² was meant",
     "too bright away from inverse-square point lights, by the distance d: each such light's "
     "term is d times native's"},
    {"no-attenuation-clamp", "quadratic attenuation without its min(·, 1) clamp",
     "too bright only near quadratic-attenuated lights, where 1/(c1 + c2·d + c3·d²) exceeds 1; "
     "exact farther away"},
    {"unnormalised-half-vector", "Blinn's half vector H = L + V not normalised",
     "Blinn highlights too bright and too wide, by |L + V|^m (up to 2^m where L and V meet)"},
    {"swapped-highlights", "Phong highlights with N·H and Blinn highlights with R·V",
     "highlights of the wrong width: Phong ones too wide, Blinn ones too narrow; diffuse exact"},
    {"ambient-with-kd", "the ambient term with kd where ka was meant",
     "a flat offset Ia·(kd − ka)·Od over each object, in shadow and light alike"},
    {"specular-object-colour", "the specular colour Od where Os was meant",
     "highlights tinted with the object's diffuse colour; diffuse exact"},
    {"flipped-light-direction", "a directional light's direction negated",
     "directional lights light the sides turned away from them: lit and dark sides swapped"},
    {"shadow-past-light", "shadow rays not stopped at the point light",
     "extra shadows cast by objects beyond a point light"},
    {"gouraud-screen-space",
     "Gouraud colours interpolated with screen-space weights, not perspective-correct ones",
     "smooth errors inside each Gouraud triangle that recedes in depth, none at its vertices; "
     "none with an orthographic camera"},
    {"specular-double", "the specular term doubled",
     "every highlight twice native's: D is the specular terms"},
    {"second-light-ignored", "lights[1] contributes nothing",
     "darker wherever lights[1] reaches: D is minus lights[1]'s terms"},
};

const renderer::TermImage* find_term(const std::vector<renderer::TermImage>& terms,
                                     const std::string& name) {
    for (const auto& t : terms)
        if (t.name == name) return &t;
    return nullptr;
}

renderer::Plane render_variant(const scene::Scene& s, const DiagnosisInput& in,
                               bool past_lights = false, bool screen_gouraud = false) {
    renderer::RenderOptions o = in.options;
    o.shadow_rays_past_lights = past_lights;
    if (screen_gouraud) o.gouraud_interpolation = renderer::GouraudInterpolation::screen;
    return renderer::render(renderer::pin_shading(s, *in.a), o).rgb;
}

/// A's image plus (sign ×) the named terms.
renderer::Plane a_plus(const DiagnosisInput& in, const std::vector<renderer::TermImage>& terms,
                       const std::vector<std::string>& names, double sign) {
    renderer::Plane h = in.a->rgb;
    for (const std::string& n : names)
        if (const auto* t = find_term(terms, n))
            for (std::size_t i = 0; i < h.size(); ++i) h[i] += float(sign * t->rgb[i]);
    return h;
}

/// Blinn's specular terms times |L + V|^m, from native's G-buffer (depth,
/// normal, object id and the camera) and the term images.
std::optional<renderer::Plane> unnormalised_half(const DiagnosisInput& in,
                                                 const std::vector<renderer::TermImage>& terms,
                                                 std::string& why) {
    const scene::Scene& s = *in.scene;
    bool any = false;
    for (const auto& o : s.objects) {
        const auto& m = s.materials[std::size_t(o.material)];
        any |= m.highlight == scene::Highlight::blinn && m.ks != 0;
    }
    if (!any) {
        why = "no object has a Blinn highlight";
        return std::nullopt;
    }
    const renderer::Render& a = *in.a;
    const renderer::CameraModel camera(s.camera, a.width, a.height);
    renderer::Plane h = a.rgb;
    for (int j = 0; j < a.height; ++j)
        for (int i = 0; i < a.width; ++i) {
            const std::size_t p = std::size_t(j) * std::size_t(a.width) + std::size_t(i);
            const int id = int(a.object_id[p]);
            if (id <= 0 || std::size_t(id) > s.objects.size()) continue;
            const scene::Material& m =
                s.materials[std::size_t(s.objects[std::size_t(id - 1)].material)];
            if (m.highlight != scene::Highlight::blinn || m.ks == 0) continue;
            const renderer::Ray ray = camera.ray(i + 0.5, j + 0.5);
            const double t =
                (double(a.depth[p]) - camera.view_depth(ray.o)) / ray.d.dot(camera.forward());
            const Vec3 P = ray.o + t * ray.d;
            const Vec3 V = camera.to_viewer(P);
            for (std::size_t l = 0; l < s.lights.size(); ++l) {
                const auto* spec = find_term(terms, fmt::format("lights[{}].specular", l));
                if (!spec) continue;
                const Vec3 L = renderer::light_vector(s.lights[l], P).L;
                const double f = std::pow((L + V).norm(), m.m) - 1;
                for (std::size_t c = 0; c < 3; ++c) h[3 * p + c] += float(f * spec->rgb[3 * p + c]);
            }
        }
    return h;
}

double sum_squares(const std::vector<std::size_t>& pixels, const auto& value) {
    double s = 0;
    for (const std::size_t p : pixels)
        for (std::size_t c = 0; c < 3; ++c) {
            const double v = value(3 * p + c);
            s += v * v;
        }
    return s;
}

std::string percent(double share) {
    return fmt::format("{:.1f}%", 100 * std::max(share, 0.0));
}

}  // namespace

const std::vector<CatalogueEntry>& catalogue() {
    return kCatalogue;
}

std::optional<renderer::Plane> hypothesis(const std::string& id, const DiagnosisInput& in,
                                          const std::vector<renderer::TermImage>& terms,
                                          std::string& why) {
    const scene::Scene& s0 = *in.scene;
    scene::Scene s = s0;
    const auto point_lights_with = [&](scene::AttenuationModel model) {
        bool any = false;
        for (scene::Light& l : s.lights)
            if (l.type == scene::LightType::point && l.attenuation.model == model) {
                any = true;
                if (model == scene::AttenuationModel::inverse_square)
                    l.attenuation = {scene::AttenuationModel::quadratic, 0, kNoClamp, 0};
                else
                    l.attenuation.c1 *= kNoClamp, l.attenuation.c2 *= kNoClamp,
                        l.attenuation.c3 *= kNoClamp;
                l.intensity *= kNoClamp;
            }
        return any;
    };
    if (id == "inverse-distance") {
        if (!point_lights_with(scene::AttenuationModel::inverse_square)) {
            why = "no point light has inverse-square attenuation";
            return std::nullopt;
        }
        return render_variant(s, in);
    }
    if (id == "no-attenuation-clamp") {
        if (!point_lights_with(scene::AttenuationModel::quadratic)) {
            why = "no point light has quadratic attenuation";
            return std::nullopt;
        }
        return render_variant(s, in);
    }
    if (id == "unnormalised-half-vector") return unnormalised_half(in, terms, why);
    if (id == "swapped-highlights") {
        for (scene::Material& m : s.materials)
            m.highlight = m.highlight == scene::Highlight::phong ? scene::Highlight::blinn
                                                                 : scene::Highlight::phong;
        return render_variant(s, in);
    }
    if (id == "ambient-with-kd") {
        for (scene::Material& m : s.materials) m.ka = m.kd;
        return render_variant(s, in);
    }
    if (id == "specular-object-colour") {
        for (scene::Material& m : s.materials) m.Os = m.Od;
        return render_variant(s, in);
    }
    if (id == "flipped-light-direction") {
        bool any = false;
        for (scene::Light& l : s.lights)
            if (l.type == scene::LightType::directional) l.direction = -l.direction, any = true;
        if (!any) {
            why = "no directional light";
            return std::nullopt;
        }
        return render_variant(s, in);
    }
    if (id == "shadow-past-light") {
        const bool any = std::any_of(s.lights.begin(), s.lights.end(), [](const auto& l) {
            return l.type == scene::LightType::point && l.shadows;
        });
        if (!any || in.a->shadows != scene::ShadowMode::ray) {
            why = "no point light casts shadow rays";
            return std::nullopt;
        }
        return render_variant(s, in, true);
    }
    if (id == "gouraud-screen-space") {
        const bool any = std::any_of(in.a->choices.begin(), in.a->choices.end(), [](const auto& c) {
            return c.used == scene::Shading::gouraud;
        });
        if (!any) {
            why = "no mesh is Gouraud-shaded";
            return std::nullopt;
        }
        return render_variant(s, in, false, true);
    }
    if (id == "specular-double") {
        std::vector<std::string> names;
        for (std::size_t l = 0; l < s.lights.size(); ++l)
            names.push_back(fmt::format("lights[{}].specular", l));
        return a_plus(in, terms, names, 1.0);
    }
    if (id == "second-light-ignored") {
        if (s.lights.size() < 2) {
            why = "the scene has fewer than 2 lights";
            return std::nullopt;
        }
        return a_plus(in, terms, {"lights[1].diffuse", "lights[1].specular"}, -1.0);
    }
    throw Error(fmt::format("diagnosis: no catalogue entry '{}'", id));
}

Diagnosis diagnose(const DiagnosisInput& in) {
    const renderer::Render& a = *in.a;
    const std::vector<float>& b = *in.b;
    if (b.size() != a.rgb.size())
        throw Error(
            fmt::format("diagnosis: the image has {} values, native's {}", b.size(), a.rgb.size()));
    const std::size_t n = std::size_t(a.width) * std::size_t(a.height);
    std::vector<std::size_t> pixels;
    for (std::size_t p = 0; p < n; ++p) {
        const bool inside = in.interior.empty() ? a.object_id[p] > 0 : in.interior[p] != 0;
        bool finite = true;
        for (std::size_t c = 0; c < 3; ++c) finite &= std::isfinite(b[3 * p + c]);
        if (inside && finite) pixels.push_back(p);
    }
    Diagnosis d;
    d.pixels = pixels.size();
    const auto D = [&](std::size_t i) { return double(b[i]) - double(a.rgb[i]); };
    const double dd = sum_squares(pixels, D);
    d.error_norm = std::sqrt(dd);
    if (!(dd > 0)) return d;

    const std::vector<renderer::TermImage> terms =
        renderer::render_terms(*in.scene, in.options, &a);
    // The fit: one row per pixel and channel, one column per term with a
    // non-zero image there.
    std::vector<const renderer::TermImage*> cols;
    for (const auto& t : terms)
        if (sum_squares(pixels, [&](std::size_t i) { return double(t.rgb[i]); }) > 0)
            cols.push_back(&t);
    const Eigen::Index rows = Eigen::Index(3 * pixels.size());
    Eigen::MatrixXd M(rows, Eigen::Index(cols.size()));
    Eigen::VectorXd y(rows);
    for (std::size_t k = 0; k < pixels.size(); ++k)
        for (std::size_t c = 0; c < 3; ++c) {
            const std::size_t i = 3 * pixels[k] + c;
            const Eigen::Index r = Eigen::Index(3 * k + c);
            y[r] = D(i);
            for (std::size_t j = 0; j < cols.size(); ++j) M(r, Eigen::Index(j)) = cols[j]->rgb[i];
        }
    if (!cols.empty()) {
        const Eigen::VectorXd coef = M.colPivHouseholderQr().solve(y);
        d.explained = 1 - (y - M * coef).squaredNorm() / dd;
        for (std::size_t j = 0; j < cols.size(); ++j) {
            const double cj = coef[Eigen::Index(j)];
            const double part = std::abs(cj) * M.col(Eigen::Index(j)).norm() / d.error_norm;
            if (part < kTermMatters || std::abs(cj) < 1e-3) continue;
            const double expected = cols[j]->summed ? 1 : 0;
            d.terms.push_back({cols[j]->name, expected + cj, expected, part});
        }
        std::sort(d.terms.begin(), d.terms.end(),
                  [](const auto& t, const auto& u) { return t.part > u.part; });
    }
    // The catalogue.
    for (const CatalogueEntry& e : kCatalogue) {
        std::string why;
        const std::optional<renderer::Plane> h = hypothesis(e.id, in, terms, why);
        if (!h) {
            d.not_considered.push_back(e.id + ": " + why);
            continue;
        }
        const double change =
            sum_squares(pixels, [&](std::size_t i) { return double((*h)[i]) - a.rgb[i]; });
        const double scale = sum_squares(pixels, [&](std::size_t i) { return double(a.rgb[i]); });
        if (!(change > 1e-12 * scale)) {
            d.not_considered.push_back(e.id + ": it does not change this scene's image");
            continue;
        }
        const double rest = sum_squares(
            pixels, [&](std::size_t i) { return D(i) - (double((*h)[i]) - double(a.rgb[i])); });
        d.hypotheses.push_back({e, 1 - rest / dd});
    }
    std::stable_sort(d.hypotheses.begin(), d.hypotheses.end(),
                     [](const auto& t, const auto& u) { return t.share > u.share; });
    if (!d.hypotheses.empty() && d.hypotheses.front().share >= kCauseShare)
        d.cause = d.hypotheses.front();
    return d;
}

std::string summary_line(const Diagnosis& d) {
    if (!(d.error_norm > 0)) return "diagnosis: no difference on the interior pixels";
    std::string out = "diagnosis: ";
    if (d.terms.empty()) out += "no term of the equation scaled";
    for (std::size_t k = 0; k < d.terms.size(); ++k)
        out += fmt::format("{}{} × {:.3g} (expected {:g})", k ? ", " : "", d.terms[k].term,
                           std::abs(d.terms[k].coefficient) < 5e-4 ? 0.0 : d.terms[k].coefficient,
                           d.terms[k].expected);
    out += fmt::format("; explains {} of the error", percent(d.explained));
    if (d.cause)
        out += fmt::format("; cause: {} ({}), explains {}: {}", d.cause->entry.id,
                           d.cause->entry.title, percent(d.cause->share), d.cause->entry.shape);
    else if (!d.hypotheses.empty())
        out += fmt::format("; no catalogued mistake explains it (best: {}, {})",
                           d.hypotheses.front().entry.id, percent(d.hypotheses.front().share));
    else
        out += "; no catalogued mistake applies to this scene";
    return out;
}

Json to_json(const Diagnosis& d) {
    Json j;
    j["pixels"] = d.pixels;
    j["error_norm"] = d.error_norm;
    Json terms = Json::array();
    for (const auto& t : d.terms)
        terms.push_back({{"term", t.term},
                         {"coefficient", t.coefficient},
                         {"expected", t.expected},
                         {"part", t.part}});
    j["fit"] = {{"terms", terms}, {"explained", d.explained}};
    const auto entry = [](const HypothesisShare& h) {
        return Json{{"id", h.entry.id},
                    {"title", h.entry.title},
                    {"shape", h.entry.shape},
                    {"share", h.share}};
    };
    Json hyp = Json::array();
    for (const auto& h : d.hypotheses) hyp.push_back(entry(h));
    j["hypotheses"] = hyp;
    j["not_considered"] = d.not_considered;
    j["cause"] = d.cause ? entry(*d.cause) : Json();
    j["threshold"] = kCauseShare;
    j["summary"] = summary_line(d);
    return j;
}

std::string summary_line(const Json& diagnosis) {
    if (!diagnosis.is_object() || !diagnosis.contains("summary") ||
        !diagnosis["summary"].is_string())
        return "";
    return diagnosis["summary"].get<std::string>();
}

}  // namespace shadecheck::validate
