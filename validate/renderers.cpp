// The reference renderers as validate sees them: POV-Ray (exporters/povray,
// reference/povray), Blender (exporters/blender, reference/blender, when
// this build has them) and OpenGL (exporters/gl, reference/gl).
#include "validate/renderers.h"

#include <fmt/format.h>

#include "exporters/gl/exporter.h"
#include "exporters/povray/exporter.h"
#include "reference/gl.h"
#include "reference/povray.h"
#include "scene/error.h"

#if SHADECHECK_HAVE_BLENDER
#include "exporters/blender/exporter.h"
#include "reference/blender.h"
#endif

namespace shadecheck::validate {

std::vector<BatchItem> Reference::render_batch(const std::vector<const Prepared*>& prepared,
                                               BatchStats& stats) const {
    std::vector<BatchItem> items(prepared.size());
    for (std::size_t k = 0; k < prepared.size(); ++k) {
        try {
            items[k].render = render(*prepared[k]);
            stats.processes += items[k].render->processes;
            stats.seconds += items[k].render->seconds;
        } catch (const std::exception& e) {
            items[k].error = e.what();
        }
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
template <class Export, class Stats, class Each, class Convert>
std::vector<BatchItem> batch_of(const std::vector<const Prepared*>& prepared, BatchStats& stats,
                                const Each& each, const Convert& convert) {
    std::vector<Export> exports;
    for (const Prepared* p : prepared)
        exports.push_back(*static_cast<const Export*>(p->handle.get()));
    Stats spent;
    const auto got = each(exports, &spent);
    stats.processes += spent.processes, stats.seconds += spent.seconds;
    std::vector<BatchItem> items(got.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
        if (got[k].result) items[k].render = convert(*got[k].result);
        items[k].error = got[k].error;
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
                                        BatchStats& stats) const override {
        return batch_of<exporters::povray::Export, reference::PovrayBatchStats>(
            prepared, stats,
            [&](const auto& exports, auto* spent) {
                return reference::render_povray_each(exports, options(), spent);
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
                                        BatchStats& stats) const override {
        return batch_of<exporters::blender::Export, reference::BlenderBatchStats>(
            prepared, stats,
            [&](const auto& exports, auto* spent) {
                return reference::render_blender_each(exports, options(), spent);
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
        const reference::GlResult r = reference::render_gl(e, options());
        ReferenceRender out;
        out.image = r.image;
        out.fidelity = r.fidelity;
        out.version = r.version + " " + r.renderer;
        out.seconds = r.seconds;
        out.render_seconds = r.render_seconds;
        return out;
    }

  private:
    reference::GlOptions options() const {
        reference::GlOptions o;
        o.worker = m_config.executable;
        o.timeout_seconds = m_config.timeout_seconds;
        o.threads = m_config.threads;
        return o;
    }
    ReferenceConfig m_config;
};

}  // namespace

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
