#pragma once
/// Coverage of the model (issue 13): which features of the illumination
/// equation, the shading modes and the visible-surface methods a scene
/// exercises, which of them each comparison actually checked (exactly,
/// within a declared bound, or not at all, and why not), and the table
/// feature × renderer over a whole validate run.
///
/// Feature names are stable strings; feature_vocabulary() lists them with
/// what each means (docs/validate.md, "Coverage of the model").
#include <filesystem>
#include <string>
#include <vector>

#include "exporters/fidelity.h"
#include "scene/scene.h"
#include "validate/records.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// One feature of the model a renderer could get wrong.
struct FeatureInfo {
    const char* name;     ///< stable: "attenuation.quadratic_clamp_acting"
    const char* meaning;  ///< when a scene exercises it, in one sentence
};

/// Every feature, in the order of the coverage table.
const std::vector<FeatureInfo>& feature_vocabulary();

/// A feature that depends on what is on screen (a clamp acting, a depth-cue
/// regime, a shadow) counts only when at least this many pixels show it.
inline constexpr int kMinFeaturePixels = 16;

/// The features `s` exercises, in feature_vocabulary() order. Detected from
/// the scene itself and, for what depends on what is on screen, by casting
/// one ray through every pixel centre with the native ray tracer's BVH and
/// camera (no shading): a lit surface point closer to a quadratic light than
/// where c1 + c2·d + c3·d² reaches 1 (the clamp acts), view depths before
/// `near`, within [near, far] and beyond `far`, points in shadow of each
/// shadow-casting light, and lit points whose ray towards a point light
/// hits something beyond the light.
std::vector<std::string> scene_features(const scene::Scene& s);

/// Which of `features` one comparison checked, as an object feature →
/// status, in the order of `features`:
/// - "exact": the comparison holds it to exact thresholds;
/// - "bound": an approximate row (or the shadow-map tolerance) concerns it,
///   so it is checked only within that bound;
/// - "not checked: <reason>".
///
/// `b` is the comparison's B side: "native.raster" and "native.raster-map"
/// (native.raytrace against another native method: both shade the same
/// visibility data with the same shading code, so they check visibility, and
/// the shadow map against shadow rays; `table` is ignored), or a reference
/// ("povray", "blender") whose export's fidelity `table` says what it
/// reproduces. Rows are matched by their `feature` tag (see
/// fidelity_tags_of). `compared_as_phong`: the reference had no Gouraud and
/// its Gouraud meshes were compared as Phong, so shading.gouraud reads "not
/// checked: Gouraud not checked by this renderer". A quadratic light whose
/// clamp acts has an approximate POV-Ray row (POV-Ray has no min(·,1)): the
/// bound covers the clamp's whole effect, so the clamp is "not checked"
/// there, not "bound".
Json comparison_coverage(const std::vector<std::string>& features, const std::string& b,
                         const exporters::FidelityTable* table, bool compared_as_phong);

/// The fidelity-row `feature` tags that concern a feature (empty for the
/// features no reference is compared on: vsd.raster, shadows.map).
std::vector<std::string> fidelity_tags_of(const std::string& feature);

/// True for a status that says the renderer can render the feature (exact,
/// bound, or not checked only because no fidelity row concerns it); false
/// for unsupported, compared-as-Phong, not compared and skipped.
bool status_means_supported(const std::string& status);

/// The table feature × renderer over a run's records: each scene record's
/// `features` and each gating comparison's `features_checked` (as scene_features and
/// comparison_coverage give them). Columns are the comparisons' B sides
/// (native.raster, native.raster-map, povray, blender, then any other in the
/// order met); a cell is the best status over the suite ("exact" > "bound" >
/// "not checked"), with the scenes that reach it. A comparison SKIPPED or in
/// ERROR checked nothing. Non-gating comparisons (povray--blender) are not
/// columns. `{"format": "shadecheck-coverage/1", "columns": [..],
/// "features": [{feature, meaning, scenes, cells: {column: {status, scenes,
/// reason}}}], "supported_unchecked": [..], "unexercised": [..]}`:
/// `supported_unchecked` are the features some renderer supports (a status
/// for which status_means_supported holds) that no column checks;
/// `unexercised` the vocabulary's features no scene of the run exercises.
Json coverage_table(const Results& results);

/// The table as Markdown: one row per feature, one column per renderer,
/// numbered notes for the reasons, then the two lists.
std::string coverage_markdown(const Json& table);

/// Writes OUT/coverage.md (coverage_markdown of coverage_table(results)),
/// atomically.
void write_coverage(const Results& results, const std::filesystem::path& out);

}  // namespace shadecheck::validate
