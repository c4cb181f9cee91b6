#pragma once
/// The renderers validate drives, behind one small interface: the native
/// renderer (the subject), and the reference renderers POV-Ray and Blender,
/// each of which exports a scene (with its fidelity table) and renders it.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "reference/linear_image.h"
#include "scene/scene.h"

namespace shadecheck::validate {

/// One linear image of a reference render's term ("ambient", "lights[0]").
struct Term {
    std::string name;
    reference::LinearImage image;
};

/// What a reference renderer returns for a scene (or what its cache holds).
struct ReferenceRender {
    reference::LinearImage image;       ///< linear RGB, scene units
    std::vector<Term> terms;            ///< per-term images where the renderer gives them
    exporters::FidelityTable fidelity;  ///< the export's table plus the output-precision row
    std::string version;
    /// Per pixel, object index + 1 (0: background), when the renderer gave it
    /// (a user's renderer's optional objectId channel).
    std::optional<std::vector<float>> object_id;
    double seconds = 0;         ///< every process, wall (a batch's: this scene's share)
    double render_seconds = 0;  ///< the renderer's own render time
    int processes = 1;          ///< the processes render() started (a batch counts its own)
};

/// One scene of Reference::render_batch: its render, or the error it met.
struct BatchItem {
    std::optional<ReferenceRender> render;
    std::string error;  ///< when there is no render: what render() would have thrown
};

/// Called with a scene's index in a batch and its item once the item is final.
using BatchDone = std::function<void(std::size_t, const BatchItem&)>;

/// What a batch spent: its processes and their wall time, summed.
struct BatchStats {
    int processes = 0;
    double seconds = 0;
};

/// A scene exported for one reference renderer: the text the cache key hashes
/// (everything the renderer reads), the fidelity table known before
/// rendering, and the export itself (opaque to callers).
struct Prepared {
    std::string content;
    exporters::FidelityTable fidelity;
    std::shared_ptr<const void> handle;
};

class Reference {
  public:
    virtual ~Reference() = default;
    virtual std::string name() const = 0;  ///< "povray", "blender"
    /// True for a user's renderer (the subject of the run: never cached,
    /// diagnosed when it fails, not in the reference pairs).
    virtual bool subject() const { return false; }
    virtual std::string label() const = 0;  ///< "POV-Ray", "Blender"
    /// Finds the renderer and returns its version. Throws Error with the reason
    /// it cannot be used (missing, wrong version, support not built).
    virtual std::string probe() = 0;
    virtual int exporter_version() const = 0;
    /// Everything besides the scene that changes the image (precision, mode).
    virtual std::string settings() const = 0;
    virtual Prepared prepare(const scene::Scene& scene) const = 0;
    virtual ReferenceRender render(const Prepared& prepared) const = 0;
    /// Renders several prepared scenes in as few processes as the renderer
    /// can, each exactly as render() would: one item per scene, in order, and
    /// one scene's failure costs no other its render. The default calls
    /// render() for each. `done` is called once per scene with its index and
    /// item as soon as that item is final (POV-Ray: as its chunk ends), from
    /// any thread, possibly several at once.
    virtual std::vector<BatchItem> render_batch(const std::vector<const Prepared*>& prepared,
                                                BatchStats& stats, const BatchDone& done) const;
};

struct ReferenceConfig {
    std::filesystem::path executable;  ///< empty: PATH
    double timeout_seconds = 600;
    int threads = 0;  ///< per process; 0: every hardware thread
};

std::unique_ptr<Reference> make_povray(const ReferenceConfig& config);
/// Blender through reference/blender.h; when this build has no Blender
/// support, probe() throws "Blender support not built".
std::unique_ptr<Reference> make_blender(const ReferenceConfig& config);

/// OpenGL fixed-function lighting through Mesa's llvmpipe (exporters/gl,
/// reference/gl); `executable` is the GL worker (empty: beside shadecheck).
std::unique_ptr<Reference> make_gl(const ReferenceConfig& config);

/// A user's renderer through the renderer protocol (reference/command.h,
/// docs/your-renderer.md): `command` run for each scene; `fidelity` its
/// rows (read_subject_fidelity), empty for every feature exact.
struct CommandConfig {
    std::string name, command;
    exporters::FidelityTable fidelity;
    double timeout_seconds = 600;
};
std::unique_ptr<Reference> make_command_renderer(const CommandConfig& config);

/// Reads a user's fidelity file (`shadecheck-fidelity/1`) for renderer
/// `name`. Throws Error naming the file and the row when a row's feature is
/// neither a feature tag (docs/scene-format.md, or a tag fidelity rows use:
/// coverage.h fidelity_tags_of) nor shape.NAME of a shape.
exporters::FidelityTable read_subject_fidelity(const std::filesystem::path& file,
                                               const std::string& name);

/// The rows of `table` that apply to scene `s`: a `shape.NAME` row when an
/// object has that shape, any other when the scene exercises the feature
/// (`features`: scene_features(s), through fidelity_tags_of).
exporters::FidelityTable subject_fidelity_for(const exporters::FidelityTable& table,
                                              const scene::Scene& s,
                                              const std::vector<std::string>& features);

/// True when this build includes the Blender exporter and runner.
bool blender_support_built();

}  // namespace shadecheck::validate
