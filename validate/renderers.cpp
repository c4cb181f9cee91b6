// The reference renderers as validate sees them: POV-Ray (exporters/povray,
// reference/povray), Blender (exporters/blender, reference/blender, when
// this build has them) and OpenGL (exporters/gl, reference/gl).
#include "validate/renderers.h"

#include <fmt/format.h>

#include <algorithm>
#include <mutex>
#include <regex>
#include <set>

#include "exporters/gl/exporter.h"
#include "exporters/povray/exporter.h"
#include "reference/command.h"
#include "reference/gl.h"
#include "reference/povray.h"
#include "scene/error.h"
#include "util/read_file.h"
#include "util/suggest.h"
#include "validate/coverage.h"
#include "validate/validate.h"

#if SHADECHECK_HAVE_BLENDER
#include "exporters/blender/exporter.h"
#include "reference/blender.h"
#endif

namespace shadecheck::validate {

std::vector<BatchItem> Reference::render_batch(const std::vector<const Prepared*>& prepared,
                                               BatchStats& stats, const BatchDone& done) const {
    std::vector<BatchItem> items(prepared.size());
    for (std::size_t k = 0; k < prepared.size(); ++k) {
        try {
            items[k].render = render(*prepared[k]);
            stats.processes += items[k].render->processes;
            stats.seconds += items[k].render->seconds;
        } catch (const std::exception& e) {
            items[k].error = e.what();
        }
        done(k, items[k]);
    }
    return items;
}

namespace {

/// Scenes may ask for shadow maps; reference renderers trace shadow rays, which
/// is what a shadow map approximates.
std::optional<scene::ShadowMode> reference_shadows(const scene::Scene& s) {
    if (s.render.shadows == scene::ShadowMode::map) return scene::ShadowMode::ray;
    return std::nullopt;
}

/// A batch through a reference's render_*_each: the exports behind
/// `prepared` (their handles), the time and processes added to `stats`, each
/// scene's result converted or its error kept.
/// `each` is given a callback for the scenes it finishes early; those it
/// does not report are passed to `done` at the end.
template <class Export, class Stats, class Each, class Convert>
std::vector<BatchItem> batch_of(const std::vector<const Prepared*>& prepared, BatchStats& stats,
                                const BatchDone& done, const Each& each, const Convert& convert) {
    std::vector<Export> exports;
    for (const Prepared* p : prepared)
        exports.push_back(*static_cast<const Export*>(p->handle.get()));
    std::mutex m;
    std::vector<bool> reported(prepared.size());
    auto item_of = [&](const auto& got) {
        BatchItem item;
        if (got.result) item.render = convert(*got.result);
        item.error = got.error;
        return item;
    };
    auto early = [&](std::size_t k, const auto& got) {
        {
            std::lock_guard lock(m);
            if (k >= reported.size() || reported[k]) return;
            reported[k] = true;
        }
        done(k, item_of(got));
    };
    Stats spent;
    const auto got = each(exports, &spent, early);
    stats.processes += spent.processes, stats.seconds += spent.seconds;
    std::vector<BatchItem> items(got.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
        items[k] = item_of(got[k]);
        if (!reported[k]) done(k, items[k]);
    }
    return items;
}

class Povray final : public Reference {
  public:
    explicit Povray(ReferenceConfig c) : m_config(std::move(c)) {}
    std::string name() const override { return "povray"; }
    std::string label() const override { return "POV-Ray"; }
    std::string probe() override { return reference::find_povray(options()).version; }
    int exporter_version() const override { return exporters::povray::kExporterVersion; }
    std::string settings() const override {
        return "precision=png16;one ray per pixel through its center";
    }
    Prepared prepare(const scene::Scene& s) const override {
        exporters::povray::ExportOptions o;
        o.shadows = reference_shadows(s);
        auto e = std::make_shared<exporters::povray::Export>(exporters::povray::export_scene(s, o));
        Prepared p;
        p.content = e->pov + "\n--ini--\n" + e->ini;
        for (const auto& line : exporters::povray::render_settings(*e, "N"))
            p.content += "\n" + line;
        p.fidelity = e->fidelity;
        p.handle = e;
        return p;
    }
    ReferenceRender render(const Prepared& p) const override {
        const auto& e = *static_cast<const exporters::povray::Export*>(p.handle.get());
        return converted(reference::render_povray(e, options()));
    }
    std::vector<BatchItem> render_batch(const std::vector<const Prepared*>& prepared,
                                        BatchStats& stats, const BatchDone& done) const override {
        return batch_of<exporters::povray::Export, reference::PovrayBatchStats>(
            prepared, stats, done,
            [&](const auto& exports, auto* spent, const auto& early) {
                return reference::render_povray_each(
                    exports, options(), spent,
                    [&](std::size_t k, const reference::PovrayBatchItem& item) { early(k, item); });
            },
            converted);
    }

  private:
    static ReferenceRender converted(const reference::PovrayResult& r) {
        ReferenceRender out;
        out.image = r.image;
        out.fidelity = r.fidelity;
        out.version = r.version;
        out.seconds = r.seconds();
        out.render_seconds = r.trace_seconds();
        out.processes = int(r.runs.size());
        return out;
    }
    reference::PovrayOptions options() const {
        reference::PovrayOptions o;
        o.povray = m_config.executable;
        o.timeout_seconds = m_config.timeout_seconds;
        o.threads = m_config.threads;
        return o;
    }
    ReferenceConfig m_config;
};

#if SHADECHECK_HAVE_BLENDER
class Blender final : public Reference {
  public:
    explicit Blender(ReferenceConfig c) : m_config(std::move(c)) {}
    std::string name() const override { return "blender"; }
    std::string label() const override { return "Blender"; }
    std::string probe() override { return reference::find_blender(options()).version; }
    int exporter_version() const override { return exporters::blender::kExporterVersion; }
    std::string settings() const override {
        return "cycles: one sample through the pixel center, one render per term, summed";
    }
    Prepared prepare(const scene::Scene& s) const override {
        exporters::blender::ExportOptions o;
        o.shadows = reference_shadows(s);
        auto e =
            std::make_shared<exporters::blender::Export>(exporters::blender::export_scene(s, o));
        Prepared p;
        p.content = e->data_json;
        p.fidelity = e->fidelity;
        p.handle = e;
        return p;
    }
    ReferenceRender render(const Prepared& p) const override {
        const auto& e = *static_cast<const exporters::blender::Export*>(p.handle.get());
        return converted(reference::render_blender(e, options()));
    }
    std::vector<BatchItem> render_batch(const std::vector<const Prepared*>& prepared,
                                        BatchStats& stats, const BatchDone& done) const override {
        return batch_of<exporters::blender::Export, reference::BlenderBatchStats>(
            prepared, stats, done,
            [&](const auto& exports, auto* spent, const auto& early) {
                return reference::render_blender_each(
                    exports, options(), spent,
                    [&](std::size_t k, const reference::BlenderBatchItem& item) {
                        early(k, item);
                    });
            },
            converted);
    }

  private:
    static ReferenceRender converted(const reference::BlenderResult& r) {
        ReferenceRender out;
        out.image = r.image;
        for (const auto& t : r.terms) out.terms.push_back({t.name, t.image});
        out.fidelity = r.fidelity;
        out.version = r.version;
        out.seconds = r.seconds;
        out.render_seconds = r.render_seconds;
        return out;
    }
    reference::BlenderOptions options() const {
        reference::BlenderOptions o;
        o.blender = m_config.executable;
        o.timeout_seconds = m_config.timeout_seconds;
        o.threads = m_config.threads;
        return o;
    }
    ReferenceConfig m_config;
};
#else
/// This build has no Blender exporter: every scene gets a loud skip, never a pass.
class Blender final : public Reference {
  public:
    explicit Blender(ReferenceConfig) {}
    std::string name() const override { return "blender"; }
    std::string label() const override { return "Blender"; }
    std::string probe() override {
        throw Error(
            "Blender support not built: this shadecheck has no exporters/blender and "
            "reference/blender (issue #5); rebuild with them to compare against Cycles");
    }
    int exporter_version() const override { return 0; }
    std::string settings() const override { return ""; }
    Prepared prepare(const scene::Scene&) const override { return {}; }
    ReferenceRender render(const Prepared&) const override {
        throw Error("Blender support not built");
    }
};
#endif

/// GL: one worker process per scene (a context and a draw cost well under a
/// second); the draw data is what the cache hashes.
class Gl final : public Reference {
  public:
    explicit Gl(ReferenceConfig c) : m_config(std::move(c)) {}
    std::string name() const override { return "gl"; }
    std::string label() const override { return "OpenGL"; }
    std::string probe() override {
        const reference::GlInstall i = reference::find_gl(options());
        return i.version + " " + i.renderer;
    }
    int exporter_version() const override { return exporters::gl::kExporterVersion; }
    std::string settings() const override {
        return "fixed-function lighting, GL_RGBA32F, no clamping, 8 lights a pass, fog-factor "
               "pass, one sample at each pixel centre";
    }
    Prepared prepare(const scene::Scene& s) const override {
        auto e = std::make_shared<exporters::gl::Export>(exporters::gl::export_scene(s));
        Prepared p;
        p.content = e->serialize();
        p.fidelity = e->fidelity;
        p.handle = e;
        return p;
    }
    ReferenceRender render(const Prepared& p) const override {
        const auto& e = *static_cast<const exporters::gl::Export*>(p.handle.get());
        return converted(reference::render_gl(e, options()));
    }
    /// Every scene in one worker process: one Mesa start-up and one shader
    /// compile per state for the batch, not for each scene.
    std::vector<BatchItem> render_batch(const std::vector<const Prepared*>& prepared,
                                        BatchStats& stats, const BatchDone& done) const override {
        return batch_of<exporters::gl::Export, reference::GlBatchStats>(
            prepared, stats, done,
            [&](const auto& exports, auto* spent, const auto& early) {
                std::vector<const exporters::gl::Export*> list;
                for (const auto& e : exports) list.push_back(&e);
                return reference::render_gl_each(
                    list, options(), spent,
                    [&](std::size_t k, const reference::GlBatchItem& item) { early(k, item); });
            },
            converted);
    }

  private:
    static ReferenceRender converted(const reference::GlResult& r) {
        ReferenceRender out;
        out.image = r.image;
        out.fidelity = r.fidelity;
        out.version = r.version + " " + r.renderer;
        out.seconds = r.seconds;
        out.render_seconds = r.render_seconds;
        return out;
    }
    reference::GlOptions options() const {
        reference::GlOptions o;
        o.worker = m_config.executable;
        o.timeout_seconds = m_config.timeout_seconds;
        o.threads = m_config.threads;
        return o;
    }
    ReferenceConfig m_config;
};

/// A user's renderer (the subject): the scene itself is what it reads, so
/// prepare() keeps the scene (with validate's changes) and the rows of its
/// fidelity file that apply to it; render() runs the command.
class Command final : public Reference {
  public:
    explicit Command(CommandConfig c)
        : m_config(std::move(c)), m_command(reference::parse_render_command(m_config.command)) {}
    std::string name() const override { return m_config.name; }
    std::string label() const override { return m_config.name; }
    bool subject() const override { return true; }
    std::string probe() override {
        return "command " + reference::resolve_program(m_command).string();
    }
    int exporter_version() const override { return 0; }
    std::string settings() const override { return m_config.command; }
    Prepared prepare(const scene::Scene& s) const override {
        auto scene = std::make_shared<scene::Scene>(s);
        Prepared p;
        p.fidelity = subject_fidelity_for(m_config.fidelity, s, scene_features(s));
        p.handle = scene;
        return p;
    }
    ReferenceRender render(const Prepared& p) const override {
        const auto& s = *static_cast<const scene::Scene*>(p.handle.get());
        reference::CommandOptions o;
        o.name = m_config.name;
        o.timeout_seconds = m_config.timeout_seconds;
        reference::CommandResult r = reference::render_command(m_command, s, o);
        ReferenceRender out;
        out.image = std::move(r.image);
        out.object_id = std::move(r.object_id);
        out.fidelity = p.fidelity;
        out.version = "command " + r.program.string();
        out.seconds = r.seconds;
        out.render_seconds = r.seconds;
        return out;
    }

  private:
    CommandConfig m_config;
    reference::RenderCommand m_command;
};

}  // namespace

std::unique_ptr<Reference> make_command_renderer(const CommandConfig& config) {
    return std::make_unique<Command>(config);
}

namespace {

/// Every tag a row of a user's fidelity file may name.
std::set<std::string> subject_tags() {
    std::set<std::string> tags = {"ambient",
                                  "diffuse",
                                  "specular.phong",
                                  "specular.blinn",
                                  "attenuation.none",
                                  "attenuation.inverse_square",
                                  "attenuation.quadratic",
                                  "light.directional",
                                  "lights.multiple",
                                  "shadows",
                                  "depth_cue",
                                  "shading.flat",
                                  "shading.gouraud",
                                  "shading.phong",
                                  "camera.orthographic",
                                  "mesh",
                                  "transform",
                                  "image"};
    for (const FeatureInfo& f : feature_vocabulary())
        for (const std::string& t : fidelity_tags_of(f.name)) tags.insert(t);
    for (const char* shape : {"sphere", "plane", "box", "tessellated_sphere", "teapot", "mesh"})
        tags.insert(std::string("shape.") + shape);
    return tags;
}

}  // namespace

exporters::FidelityTable read_subject_fidelity(const std::filesystem::path& file,
                                               const std::string& name) {
    const std::string label = fmt::format("--renderer-fidelity {}={}", name, file.string());
    const std::string text = read_regular_file(file, "fidelity file", 64u << 20);
    exporters::FidelityTable t = exporters::fidelity_from_json(text, label);
    t.renderer = name;
    const std::set<std::string> tags = subject_tags();
    const std::vector<std::string> known(tags.begin(), tags.end());
    for (std::size_t k = 0; k < t.entries.size(); ++k) {
        const std::string& f = t.entries[k].feature;
        if (tags.count(f)) continue;
        const std::string near = nearest(f, known);
        const std::string hint =
            !near.empty() && edit_distance(f, near) <= std::max<std::size_t>(2, f.size() / 3) ? near
                                                                                              : "";
        throw Error(fmt::format(
            "{}: entries[{}]: feature '{}' is not a feature tag of docs/scene-format.md nor "
            "shape.NAME{}",
            label, k, f, hint.empty() ? "" : fmt::format(" (did you mean '{}'?)", hint)));
    }
    return t;
}

exporters::FidelityTable subject_fidelity_for(const exporters::FidelityTable& table,
                                              const scene::Scene& s,
                                              const std::vector<std::string>& features) {
    std::set<std::string> exercised = {"image"};
    for (const std::string& f : features) {
        // A shape.NAME row applies by the objects' shapes alone (below): the
        // tags of vsd.raytrace and shape.mesh name shapes the scene may not have.
        for (const std::string& t : fidelity_tags_of(f))
            if (t.rfind("shape.", 0) != 0) exercised.insert(t);
        if (f == "shape.mesh") exercised.insert("mesh");
        if (f == "depth_cue.before_near" || f == "depth_cue.inside" || f == "depth_cue.beyond_far")
            exercised.insert("depth_cue");
    }
    for (const scene::Object& o : s.objects)
        exercised.insert(std::string("shape.") + scene::shape_name(o.shape));
    exporters::FidelityTable out;
    out.renderer = table.renderer;
    for (const exporters::FidelityEntry& e : table.entries)
        if (exercised.count(e.feature)) out.add(e);
    return out;
}

std::string subject_name_problem(const std::string& name) {
    static const std::regex pattern("[a-z0-9][a-z0-9_-]*");
    if (name.empty()) return "expected a name before '=', got none";
    if (name.size() > 32)
        return fmt::format("expected a name of at most 32 characters, got {}", name.size());
    if (!std::regex_match(name, pattern))
        return fmt::format(
            "expected a name of [a-z0-9][a-z0-9_-]* (lower-case letters, digits, '_' and '-', "
            "not first), got '{}'",
            name);
    for (const char* taken : {"native", "povray", "blender", "gl", "closed-form"})
        if (name == taken)
            return fmt::format("'{}' is a built-in renderer's name; choose another", name);
    return "";
}

std::unique_ptr<Reference> make_gl(const ReferenceConfig& config) {
    return std::make_unique<Gl>(config);
}

std::unique_ptr<Reference> make_povray(const ReferenceConfig& config) {
    return std::make_unique<Povray>(config);
}

std::unique_ptr<Reference> make_blender(const ReferenceConfig& config) {
    return std::make_unique<Blender>(config);
}

bool blender_support_built() {
    return SHADECHECK_HAVE_BLENDER != 0;
}

}  // namespace shadecheck::validate
