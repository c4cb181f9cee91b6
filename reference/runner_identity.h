#pragma once
/// What a reference runner contributes to an image besides the exported
/// scene and the renderer's version: its code version, the settings that
/// change pixels, the fixed command-line flags and (Blender) the driver
/// script. validate's reference cache hashes this text (validate/cache.h), so
/// a changed runner or driver is never served an image made by the old one.
///
/// Left out on purpose: timeouts and thread counts (a run that times out is
/// an error, never another image; POV-Ray and Cycles at one ray or sample per
/// pixel centre give the same pixels with any number of threads), and the
/// scratch paths.
#include <string>
#include <vector>

#include "reference/povray.h"

namespace shadecheck::reference {

/// Bump when runner code changes what a reference image holds (how passes
/// are summed, the exposure, the precision, how images are read).
inline constexpr int kRunnerVersion = 2;

/// "povray-runner/N" with the precision, the exposure (given or probed) and
/// the fixed flags, as canonical text.
std::string povray_runner_identity(const PovrayOptions& options = {});

/// The flags every Blender run gets between the executable and `-P driver.py`.
const std::vector<std::string>& blender_fixed_flags();

/// "blender-runner/N" with the fixed Blender flags, then the whole
/// `driver_text` (the driver script Blender runs; the cache hashes it).
std::string blender_runner_identity(const std::string& driver_text);

/// Bump when the GL worker or the combination of its passes changes.
inline constexpr int kGlRunnerVersion = 1;

/// "gl-runner/N" with what the worker draws and how its passes combine.
std::string gl_runner_identity();

/// The identity of the runner validate uses for `renderer` ("povray",
/// "blender") with its default settings and the driver built into this
/// shadecheck; empty for any other name.
std::string runner_identity(const std::string& renderer);

}  // namespace shadecheck::reference
