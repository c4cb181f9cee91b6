#pragma once
/// The Blender (Cycles) exporter: a scene as *data* (JSON) for the fixed
/// driver script shipped with shadecheck (exporters/blender/driver.py, built
/// into the binary), and the fidelity table that says how exactly Cycles in
/// Blender 3.4 reproduces each feature (docs/blender.md, "The mapping, fact by fact", holds the
/// facts).
///
/// Nothing from a scene file is ever pasted into Python: the driver is the
/// same text for every scene and reads the data with Python's json module;
/// scene strings (material names) appear only as JSON string values, which
/// the driver stores as custom properties, never as identifiers or code.
///
/// The data is in Blender's Z-up world: (x, y, z)_blender = (x, −z, y)_scene,
/// a rotation, so nothing is mirrored. Lights carry the Cycles factors
/// (point: energy 4π²·Ip, sun: strength π·Ip), attenuation as a light node
/// tree, materials as Diffuse BSDF (roughness 0) whose colour carries
/// Kd·Od + Ks·Os·spec/(N·L) computed in nodes per light pass, and ambient
/// Ia·Ka·Od as a camera-ray Emission closure in its own pass.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "scene/scene.h"

namespace shadecheck::exporters::blender {

/// Bumped whenever the data or the driver written for a scene changes
/// (reference caches key on it).
inline constexpr int kExporterVersion = 1;

/// Where Cycles' one sample per pixel lands, in pixels right of and above the
/// pixel centre: its filter table maps the fixed random 0.5 to 0.5 + 0.25/511
/// (docs/blender.md, "The mapping, fact by fact"; measured: 4.9e-4 px). The exporter shifts the
/// camera back by it (tests/blender/facts_test.cpp pins both).
inline constexpr double kCyclesSampleOffset = 0.25 / 511;

/// Overrides of the scene's render defaults, as for the native renderer.
struct ExportOptions {
    std::optional<scene::Shading> shading;     ///< for meshes without their own
    std::optional<scene::ShadowMode> shadows;  ///< none: no light casts shadows
};

struct Export {
    std::string name;  ///< the scene's name: the stem of the files written
    int width = 0, height = 0;
    std::string data_json;   ///< the scene as data for the fixed driver ("shadecheck-blender/1")
    FidelityTable fidelity;  ///< renderer = "blender"
    /// The terms the driver renders, in order, each its own image:
    /// "ambient" (also the background and the depth-cue colour), "lights[k]".
    std::vector<std::string> terms;
    std::size_t triangles = 0;  ///< exported to Blender, all objects
};

/// Builds the export in memory. Throws Error for a scene Blender cannot be
/// given at all (a non-finite number).
Export export_scene(const scene::Scene& scene, const ExportOptions& options = {});

struct ExportFiles {
    std::filesystem::path data, driver, fidelity;
    std::filesystem::path blend;  ///< empty unless a .blend was saved (reference::save_blend)
};

/// Writes DIR/NAME.json, DIR/driver.py and DIR/NAME.fidelity.json, each
/// atomically (a failure leaves no partial file); creates DIR. Render by hand:
/// `blender -b --factory-startup --python-exit-code 1 -P driver.py -- NAME.json OUTDIR`.
ExportFiles write_export(const Export& e, const std::filesystem::path& dir);

/// The fixed driver script (exporters/blender/driver.py as built in).
const std::string& driver_source();

}  // namespace shadecheck::exporters::blender
