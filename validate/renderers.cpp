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

namespace {

/// Scenes may ask for shadow maps; reference renderers trace shadow rays, which
/// is what a shadow map approximates.
std::optional<scene::ShadowMode> reference_shadows(const scene::Scene& s) {
    if (s.render.shadows == scene::ShadowMode::map) return scene::ShadowMode::ray;
    return std::nullopt;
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
        const reference::PovrayResult r = reference::render_povray(e, options());
        ReferenceRender out;
        out.image = r.image;
        out.fidelity = r.fidelity;
        out.version = r.version;
        out.seconds = r.seconds();
        out.render_seconds = r.trace_seconds();
        return out;
    }

  private:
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
        const reference::BlenderResult r = reference::render_blender(e, options());
        ReferenceRender out;
        out.image = r.image;
        for (const auto& t : r.terms) out.terms.push_back({t.name, t.image});
        out.fidelity = r.fidelity;
        out.version = r.version;
        out.seconds = r.seconds;
        out.render_seconds = r.render_seconds;
        return out;
    }

  private:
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
