#pragma once
/// POV-Ray 3.7 as a reference renderer: find it, check its version, render an
/// export in a sandbox (reference/scratch_folder.h) with every option on the command
/// line and a timeout, and read the result back as linear float RGB.
///
/// Precision. POV-Ray keeps a float image but writes either 16-bit PNG
/// (clipped to [0, 1], error ≤ 0.5/65535) or half-float OpenEXR (relative
/// error ≤ 2^-11). The default, `png16`, renders each pass twice: a
/// half-float probe gives the pass's maximum M, then the 16-bit render runs
/// with every light and the ambient light divided by k = M·(1 + 2^-9) ≥ the
/// true maximum (SC_Exposure), and the image is multiplied back by k. Every
/// term of the equation is linear in Ia and Ip, so this is exact up to
/// quantisation: |error| ≤ Σ_passes k/131070 ≈ 7.6e-6 × the image maximum.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "exporters/povray/exporter.h"
#include "reference/linear_image.h"
#include "scene/scene.h"

namespace shadecheck::reference {

enum class Precision {
    png16,  ///< exposure-scaled 16-bit PNG: absolute error ≤ k/131070 per pass
    half,   ///< POV-Ray's half-float OpenEXR: relative error ≤ 2^-11
};

struct PovrayOptions {
    std::filesystem::path povray;  ///< the executable; empty: `povray` on PATH
    double timeout_seconds = 600;  ///< per POV-Ray process
    int threads = 0;               ///< +WT; 0: every hardware thread
    Precision precision = Precision::png16;
    /// png16 only: a known upper bound of every pass's image, skipping the probe.
    std::optional<double> exposure;
    std::filesystem::path scratch_parent;  ///< empty: the system temporary folder
    bool keep_scratch = false;
    /// render_povray_each: POV-Ray processes side by side (their per-frame
    /// waits are idle time, so more than the cores is fine).
    int batch_processes = 4;
};

struct PovrayInstall {
    std::filesystem::path executable;
    std::string version;  ///< "3.7.0.10.unofficial"
};

/// Finds the executable and checks that it is POV-Ray 3.7. Throws Error
/// naming the Debian package when it is missing.
PovrayInstall find_povray(const PovrayOptions& options);

/// One POV-Ray process.
struct PovrayRun {
    int pass = 0;
    bool probe = false;                           ///< the half-float exposure probe
    double exposure = 1;                          ///< SC_Exposure
    double seconds = 0;                           ///< the whole process, wall
    double parse_seconds = 0, trace_seconds = 0;  ///< from POV-Ray's statistics
    double trace_cpu_seconds = 0;                 ///< "using N thread(s) with X CPU-seconds total"
};

struct PovrayResult {
    LinearImage image;  ///< scene units, the passes summed
    std::string version;
    std::vector<PovrayRun> runs;
    /// The export's table plus the `output.precision` row.
    exporters::FidelityTable fidelity;
    double precision_bound = 0;  ///< the value in that row
    bool precision_relative = false;
    double seconds() const;            ///< all processes
    double trace_seconds() const;      ///< POV-Ray's own render time, all processes
    double trace_cpu_seconds() const;  ///< its CPU-seconds of tracing, all processes
};

/// Renders every pass of `e` and sums them. Throws Error on a missing or
/// wrong POV-Ray, a failed or timed-out run (with POV-Ray's last lines), or
/// an unreadable image.
PovrayResult render_povray(const exporters::povray::Export& e, const PovrayOptions& options);

/// One scene of render_povray_each: its render, or the error it met.
struct PovrayBatchItem {
    std::optional<PovrayResult> result;
    std::string error;  ///< when there is no result
};

/// What render_povray_each spent: POV-Ray processes, their wall time, and
/// the scenes that were rendered on their own after the batch.
struct PovrayBatchStats {
    int processes = 0;
    double seconds = 0;
    int fallbacks = 0;
};

/// Renders several exports with as few POV-Ray processes as it can, each
/// result identical to render_povray's: scenes of one size are frames of one
/// animation (+KFI1 +KFF<n>; frame n declares its scene's SC_Pass and
/// SC_Exposure and includes that scene's SDL), one process for the probes and
/// one for the 16-bit images, in up to `batch_processes` chunks side by side
/// (a scene alone at its size is a chunk of its own, rendered by render_povray).
/// POV-Ray 3.7 still waits about 0.2 s per frame, but its ~0.5 s of process
/// start and end is paid once per chunk. A scene that is alone at its size,
/// whose batch process failed or timed out (each frame has the whole
/// timeout), whose probe overflowed a half float or whose 16-bit image
/// clipped is rendered on its own by render_povray, which also gives each
/// scene's error. Never throws for a scene's failure.
/// `done`, when given, is called with each scene's index and item as soon as
/// that item is final (from the thread that finished it; calls may come from
/// several threads at once), so that a caller can use each result while the
/// other chunks still render; every item is also in the returned vector.
std::vector<PovrayBatchItem> render_povray_each(
    const std::vector<exporters::povray::Export>& exports, const PovrayOptions& options,
    PovrayBatchStats* stats = nullptr,
    const std::function<void(std::size_t, const PovrayBatchItem&)>& done = {});

/// Writes the image as 32-bit float OpenEXR (metadata: renderer version,
/// precision, times) and, beside it, NAME.fidelity.json for OUT.exr →
/// OUT.fidelity.json; both atomically.
void write_povray_result(const PovrayResult& result, const std::string& scene_name,
                         const std::filesystem::path& exr);

/// The exposure for `reference povray --exposure bound`: the scene's
/// closed-form radiance bound (exporters/povray/bounds.h, radiance_bound)
/// times the probe's margin, 1 + 2^-9, so that a render needs no probe
/// process; none when the bound is not finite (render with the probe). A
/// bound that POV-Ray's image exceeds after all is caught as any given
/// exposure is: the image clips and is rendered again at twice the exposure.
std::optional<double> exposure_from_bound(const scene::Scene& scene);

}  // namespace shadecheck::reference
