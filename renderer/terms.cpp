#include "renderer/terms.h"

#include <fmt/format.h>

#include <optional>

namespace shadecheck::renderer {

namespace {

/// Which parts of the equation a variant keeps.
struct Keep {
    bool ambient = false, diffuse = false, specular = false, depth_cue = false, background = false;
    std::optional<std::size_t> light;  ///< the one light kept; none: no light
    bool shadows = true;               ///< that light casts shadows as in the scene
};

scene::Scene variant(const scene::Scene& pinned, const Keep& k) {
    scene::Scene s = pinned;
    s.lights.clear();
    if (k.light) {
        s.lights.push_back(pinned.lights[*k.light]);
        if (!k.shadows) s.lights.back().shadows = false;
    }
    for (scene::Material& m : s.materials) {
        if (!k.ambient) m.ka = 0;
        if (!k.diffuse) m.kd = 0;
        if (!k.specular) m.ks = 0;
    }
    if (s.depth_cue && !k.depth_cue) s.depth_cue->color = Color::Zero();
    if (!k.background) s.background = Color::Zero();
    return s;
}

Plane rgb_of(const scene::Scene& s, const RenderOptions& options) {
    return render(s, options).rgb;
}

}  // namespace

scene::Scene pin_shading(scene::Scene scene, const Render& full) {
    for (const ShadingChoice& c : full.choices)
        if (c.object >= 0 && std::size_t(c.object) < scene.objects.size())
            scene.objects[std::size_t(c.object)].shading = c.used;
    return scene;
}

std::vector<TermImage> render_terms(const scene::Scene& scene, const RenderOptions& options,
                                    const Render* full) {
    std::optional<Render> own;
    if (!full) full = &own.emplace(render(scene, options));
    const scene::Scene pinned = pin_shading(scene, *full);
    const bool shadows_on = full->shadows != scene::ShadowMode::none;
    std::vector<TermImage> out;
    out.push_back(
        {"ambient", rgb_of(variant(pinned, {.ambient = true, .light = std::nullopt}), options)});
    for (std::size_t l = 0; l < scene.lights.size(); ++l) {
        const std::string name = fmt::format("lights[{}]", l);
        out.push_back(
            {name + ".diffuse", rgb_of(variant(pinned, {.diffuse = true, .light = l}), options)});
        out.push_back(
            {name + ".specular", rgb_of(variant(pinned, {.specular = true, .light = l}), options)});
        if (shadows_on && scene.lights[l].shadows) {
            const Plane lit =
                rgb_of(variant(pinned, {.diffuse = true, .specular = true, .light = l}), options);
            Plane removed = rgb_of(
                variant(pinned, {.diffuse = true, .specular = true, .light = l, .shadows = false}),
                options);
            for (std::size_t i = 0; i < removed.size(); ++i) removed[i] -= lit[i];
            out.push_back({name + ".shadowed", std::move(removed), false});
        }
    }
    if (scene.depth_cue)
        out.push_back(
            {"depth_cue",
             rgb_of(variant(pinned, {.depth_cue = true, .light = std::nullopt}), options)});
    if (!(scene.background == 0).all())
        out.push_back(
            {"background",
             rgb_of(variant(pinned, {.background = true, .light = std::nullopt}), options)});
    return out;
}

}  // namespace shadecheck::renderer
