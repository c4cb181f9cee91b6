#pragma once
/// OpenGL fixed-function lighting through Mesa's llvmpipe as a reference
/// renderer (docs/gl.md): the export's draw data goes to the worker
/// executable `shadecheck-gl-worker` (reference/gl_worker.cpp), which renders
/// headless on EGL's surfaceless platform into a 32-bit float framebuffer
/// object and writes every pass as floats; this side checks and combines
/// them (light passes summed in double, the depth cue from GL's linear fog
/// formula at the view depth GL interpolated, the background where the id
/// pass found nothing).
///
/// The worker is a separate process, run like POV-Ray and Blender
/// (reference/process.h: its own process group under the watchdog, a
/// timeout, RLIMIT_AS, output captured, a scratch folder), so a crash or hang
/// inside Mesa ends the worker and becomes an Error here, never a crash of
/// shadecheck, and a multi-threaded shadecheck never forks into Mesa.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "exporters/gl/exporter.h"
#include "reference/linear_image.h"
#include "util/error.h"

namespace shadecheck::reference {

struct GlOptions {
    /// The worker; empty: `shadecheck-gl-worker` beside the running
    /// executable, else the one this build made.
    std::filesystem::path worker;
    double timeout_seconds = 600;
    int threads = 0;  ///< llvmpipe threads (LP_NUM_THREADS); 0: Mesa's default
    unsigned long long memory_limit_bytes = 8ull << 30;  ///< RLIMIT_AS of the worker
    std::filesystem::path scratch_parent;
    bool keep_scratch = false;
    /// Tests only: leave GL's colour clamps at their defaults (no glClampColor).
    bool default_clamping = false;
};

struct GlInstall {
    std::filesystem::path worker;
    std::string version;   ///< "Mesa 22.3.6"
    std::string renderer;  ///< "llvmpipe (LLVM 15.0.6, 256 bits)"
};

/// Finds the worker. Throws Error when it is missing.
std::filesystem::path locate_gl_worker(const GlOptions& options);

/// Finds the worker and asks it for Mesa's version and renderer (a context
/// is made, nothing drawn). Throws Error naming the Debian packages when EGL
/// or Mesa is missing, or when the renderer is not llvmpipe.
GlInstall find_gl(const GlOptions& options);

struct GlResult {
    LinearImage image;                ///< scene units: passes summed, depth cue, background
    std::vector<float> object_id;     ///< per pixel: object index + 1, 0 for the background
    std::vector<LinearImage> passes;  ///< each light pass as GL drew it
    std::vector<float> fog;           ///< GL's fog factor per pixel (with a depth cue)
    std::string version, renderer;
    exporters::FidelityTable fidelity;
    double seconds = 0;         ///< the worker process, wall
    double render_seconds = 0;  ///< the worker's drawing and read-back (its own timing)
};

/// One scene of render_gl_each: its render, or the error it met.
struct GlBatchItem {
    std::optional<GlResult> result;
    std::string error;                           ///< when there is no result
    ErrorKind error_kind = ErrorKind::renderer;  ///< the kind render_gl throws it as
};

/// What render_gl_each spent: worker processes and their wall time.
struct GlBatchStats {
    int processes = 0;
    double seconds = 0;
};

/// Renders every export in one worker process (one Mesa start-up for all),
/// each exactly as render_gl would: the same pixels (tests/gl pin it), and
/// results, timeouts (each scene has the whole timeout) and errors per
/// scene. `done` is called for each scene as soon as its output is read, in
/// order, from this thread. When the worker fails at a scene, the scenes
/// before it keep their results, that scene gets the error render_gl would
/// throw, and the rest are drawn by a new process.
std::vector<GlBatchItem> render_gl_each(
    const std::vector<const exporters::gl::Export*>& exports, const GlOptions& options,
    GlBatchStats* stats = nullptr,
    const std::function<void(std::size_t, const GlBatchItem&)>& done = {});

/// Renders the export in one worker process. Throws Error on a missing or
/// failing worker (with its last lines), a timeout, or output that is not
/// what the export asked for.
GlResult render_gl(const exporters::gl::Export& e, const GlOptions& options);

/// Writes the image as 32-bit float OpenEXR with R, G, B and objectId
/// (metadata: renderer, version, times) and, beside it, OUT.fidelity.json;
/// both atomically.
void write_gl_result(const GlResult& r, const std::string& scene_name,
                     const std::filesystem::path& exr);

}  // namespace shadecheck::reference
