#pragma once
/// The POV-Ray exporter: a scene as a `.pov` file a POV-Ray user can read and
/// render by hand, the `.ini` with the options it needs, and the fidelity
/// table that says how exactly POV-Ray 3.7 reproduces each feature
/// (docs/povray.md, "The mapping, fact by fact", holds the facts the mapping
/// rests on).
///
/// The .pov keeps the scene's right-handed coordinates and writes
/// `right -x*W/H` so that POV-Ray's left-handed camera shows them unmirrored.
/// Every number is written to round-trip; no scene string reaches the SDL
/// except, sanitised, inside comments; every identifier is generated (SC_*).
///
/// Two identifiers may be set from outside (`Declare=NAME=VALUE`):
/// - SC_Exposure (default 1) divides every light, the ambient light, the
///   background and the depth-cue colour, so that a render fits [0, 1] in a
///   16-bit PNG; multiply the image by it to get scene units back (every term
///   is linear in them).
/// - SC_Pass (default 0) picks the pass when the scene mixes shadowed and
///   unshadowed lights: 0 is the ambient term with the shadowed lights, 1 the
///   unshadowed lights with every object `no_shadow`. The linear images of
///   all passes add up to the scene (POV-Ray's `no_shadow` is per object, not
///   per light; docs/povray.md, "Per-light shadow flags: passes").
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::povray {

/// Bumped whenever the SDL written for a scene changes (reference caches key on it).
inline constexpr int kExporterVersion = 1;

/// Overrides of the scene's render defaults, as for the native renderer.
struct ExportOptions {
    std::optional<scene::Shading> shading;     ///< for meshes without their own
    std::optional<scene::ShadowMode> shadows;  ///< none: no object casts shadows
};

/// One POV-Ray render of the file, selected with SC_Pass = index.
struct Pass {
    int index = 0;
    std::string what;  ///< "ambient and shadowed lights", ...
};

struct Export {
    std::string name;  ///< the scene's name: the stem of the files written
    int width = 0, height = 0;
    std::string pov;           ///< the SDL text
    std::string ini;           ///< options for `povray NAME.ini` (all passes as sections)
    std::vector<Pass> passes;  ///< at least one; their images add up
    FidelityTable fidelity;
};

/// Builds the export in memory. Throws Error for a scene POV-Ray cannot be
/// given at all (a non-finite number).
Export export_scene(const scene::Scene& scene, const ExportOptions& options = {});

struct ExportFiles {
    std::filesystem::path pov, ini, fidelity;
};

/// Writes DIR/NAME.pov, DIR/NAME.ini and DIR/NAME.fidelity.json, each
/// atomically (a failure leaves no partial file); creates DIR.
ExportFiles write_export(const Export& e, const std::filesystem::path& dir);

/// The POV-Ray options every render of an export needs, as `Key=Value`
/// strings (also the command-line form): size, one ray per pixel through its
/// center (no antialiasing, no jitter), linear output, no display or pause.
/// `output_type` is POV-Ray's Output_File_Type letter (N16 → "N" with
/// Bits_Per_Color=16, "E" for OpenEXR).
std::vector<std::string> render_settings(const Export& e, const std::string& output_type);

}  // namespace shadecheck::exporters::povray
