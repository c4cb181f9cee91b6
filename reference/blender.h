#pragma once
/// Blender 3.4+ (Cycles) as a reference renderer: find it, check its version,
/// run the fixed driver on an export's data in a scratch folder
/// (reference/scratch_folder.h) with a timeout, and read the per-term 32-bit EXRs
/// back as linear float RGB.
///
/// One Blender process renders the ambient term and each light on its own
/// (Cycles picks one light at random per sample, so a multi-light render at
/// one sample is not deterministic; docs/blender.md, "The mapping, fact by fact"); the images are
/// added here. Every render is one sample through each pixel centre with no
/// bounces, denoising, adaptive sampling, clamping or light-sampling
/// threshold: two runs give identical images.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "exporters/blender/exporter.h"
#include "exporters/fidelity.h"
#include "reference/linear_image.h"

namespace shadecheck::reference {

struct BlenderOptions {
    std::filesystem::path blender;         ///< the executable; empty: `blender` on PATH
    double timeout_seconds = 600;          ///< for the whole Blender process
    int threads = 0;                       ///< Cycles threads; 0: every hardware thread
    std::filesystem::path scratch_parent;  ///< empty: the system temporary folder
    bool keep_scratch = false;
    std::filesystem::path save_blend;  ///< non-empty: also save a .blend there
};

struct BlenderInstall {
    std::filesystem::path executable;
    std::string version;  ///< "3.4.1"
};

/// Finds the executable without starting it (options.blender, else `blender`
/// on PATH); `version` is left empty. Throws Error naming the Debian package
/// `blender` when it is missing.
BlenderInstall locate_blender(const BlenderOptions& options);

/// Finds the executable and checks that it is Blender 3.4 or later. Throws
/// Error naming the Debian package `blender` when it is missing. The version
/// is asked once per executable and process (Blender starts in seconds).
BlenderInstall find_blender(const BlenderOptions& options);

/// One term's image: "ambient", "lights[0]", ... in scene units.
struct BlenderTerm {
    std::string name;
    LinearImage image;
};

struct BlenderResult {
    LinearImage image;  ///< the terms summed, scene units
    std::vector<BlenderTerm> terms;
    std::string version;
    exporters::FidelityTable fidelity;  ///< the export's table
    double seconds = 0;                 ///< whole Blender process, wall
    double render_seconds = 0;          ///< render only (from the driver's own timing)
};

/// Renders every term of `e` in one Blender process and sums them. The
/// version is checked by the driver in that same process (3.4 or later) and
/// reported back, so no extra `blender --version` start is paid. Throws
/// Error on a missing or old Blender, a failed or timed-out run (with
/// Blender's last lines), or a missing or unreadable image.
BlenderResult render_blender(const exporters::blender::Export& e, const BlenderOptions& options);

/// Renders several exports in one Blender process (start-up is paid once),
/// each exactly as render_blender would; `seconds` is then the whole
/// process's share per scene (the process time divided by the count).
std::vector<BlenderResult> render_blender_batch(
    const std::vector<exporters::blender::Export>& exports, const BlenderOptions& options);

/// One scene of render_blender_each: its render, or the error it met.
struct BlenderBatchItem {
    std::optional<BlenderResult> result;
    std::string error;  ///< when there is no result
};

/// What render_blender_each spent: Blender processes and their wall time.
struct BlenderBatchStats {
    int processes = 0;
    double seconds = 0;
};

/// Renders every export in one Blender process when none of them fails, each
/// exactly as render_blender would, with results, timeouts and errors per
/// scene: each scene has the whole timeout (it starts again as each scene
/// finishes); a scene that makes Blender fail, crash or hang gets that error
/// (Blender's last lines), the scenes before it keep their results and the
/// scenes after it are rendered by a new process. `seconds` of a result is
/// its share of its process. Never throws for a scene's failure.
/// `done`, when given, is called with each scene's index and item as soon as
/// it is final: a scene that rendered, as its result.json appears (the process
/// still running; its `seconds` is then the wall time since the scene before
/// it ended), the others when their process has ended.
std::vector<BlenderBatchItem> render_blender_each(
    const std::vector<exporters::blender::Export>& exports, const BlenderOptions& options,
    BlenderBatchStats* stats = nullptr,
    const std::function<void(std::size_t, const BlenderBatchItem&)>& done = {});

/// Builds the scene in Blender without rendering and saves it as a .blend at
/// `blend` (atomically), for a person to open. Throws Error as render_blender.
void save_blend(const exporters::blender::Export& e, const BlenderOptions& options,
                const std::filesystem::path& blend);

/// Writes the image as 32-bit float OpenEXR (metadata: renderer version,
/// times) and, beside it, OUT.fidelity.json for OUT.exr; both atomically.
void write_blender_result(const BlenderResult& r, const std::string& scene_name,
                          const std::filesystem::path& exr);

}  // namespace shadecheck::reference
