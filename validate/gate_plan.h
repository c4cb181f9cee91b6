#pragma once
/// Gates per region (docs/validate.md, "Gates per region"). A fidelity row that
/// states a bound applies only to the pixels its subject covers: an
/// `objects[i]` row to the pixels of object i (native raytrace object id
/// i + 1), a `lights[k]` row to the pixels light k reaches, a `materials[m]`
/// row to the pixels of the objects using material m, a row with any other
/// subject to every pixel. Every pixel is gated by the exact
/// thresholds plus the bounds of the rows that apply to it, so bounds are
/// never summed across objects, and a plane rendered exactly beside an
/// approximate sphere keeps the exact gate.
///
/// Pixels in the edge band (a 3x3 neighbourhood that holds another object,
/// a crease or a shadow boundary) may exceed their thresholds on at most
/// `band_percent` % of the band: they are counted and reported apart.
#include <cstdint>
#include <string>
#include <vector>

#include "compare/gates.h"
#include "compare/image.h"
#include "exporters/fidelity.h"
#include "renderer/render.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// Where a row's subject lies in the image.
struct SubjectMaps {
    int width = 0, height = 0;
    std::vector<float> object_id;  ///< native raytrace object ids (object index + 1; 0 background)
    /// Bit k: light k adds light at the pixel (lights from the 32nd on share bit 31).
    /// Empty when no row names a light.
    std::vector<std::uint32_t> reach;
    /// 1 = edge band (compare's silhouette mask of the marked ids).
    std::vector<std::uint8_t> band;
    /// Per object index, the materials it uses (its own and any per-face ones):
    /// a `materials[m]` row applies on the pixels of every object using m.
    std::vector<std::vector<int>> materials_of_object;
};

/// Which materials each object of `s` uses (SubjectMaps::materials_of_object).
std::vector<std::vector<int>> materials_of_objects(const scene::Scene& s);

/// A fidelity row with a bound, as the gates use it.
struct GateRow {
    std::string renderer;  ///< whose table
    exporters::FidelityEntry entry;
    /// Which pixels: an object's, a light's reach, a material's objects, or
    /// every pixel ("scene": any other subject).
    enum class Scope { scene, object, light, material } scope = Scope::scene;
    int index = -1;
};

/// One class of pixels: those where the same rows apply.
struct GateRegion {
    std::string name;               ///< "exact", "objects[2]", "objects[2] + lights[0]"
    std::vector<std::size_t> rows;  ///< indices into GatePlan::rows (scoped rows only)
    double abs = 0, rel = 0;  ///< a value exceeds when |B-A| > abs and |B-A|/max(|A|, 0.01) > rel
};

struct GatePlan {
    std::vector<GateRow> rows;             ///< every row with a bound (scene-wide ones included)
    std::vector<GateRegion> regions;       ///< regions[0]: no scoped row applies
    std::vector<std::uint16_t> region_of;  ///< per pixel, index into regions
    std::vector<std::uint8_t> band;        ///< per pixel, 1 = edge band
    double interior_percent = 0;           ///< of each region's non-band pixels, allowed over
    double band_percent = 0;               ///< of the band's pixels, allowed over (the cap)
    std::string source;                    ///< where the thresholds came from
};

/// Thresholds from fidelity tables (one for a native-against-reference
/// comparison, two for reference against reference: then a pixel's rows come
/// from both). Exact: 2e-5 absolute and relative; scene-wide residuals added
/// everywhere; scoped bounds added where their subject is.
GatePlan plan_from_fidelity(const std::vector<const exporters::FidelityTable*>& tables,
                            const SubjectMaps& subjects, const std::string& source);

/// One set of thresholds for every pixel (native methods against each other).
GatePlan plan_uniform(double abs, double rel, double interior_percent, double band_percent,
                      const SubjectMaps& subjects, const std::string& source);

/// The band cap of a comparison judged by fidelity tables, % of the band's
/// pixels. Band pixels are judged by their region's thresholds, which are
/// derived for interior pixels only: on a tessellated sphere's silhouette
/// the facets are seen at grazing angles. Measured on the built-in suite at
/// full size with the derived bounds: at most 15.0% (coloured-lights against
/// Blender, 142 of 944 band pixels), so 30%.
inline constexpr double kBandPercentFidelity = 30.0;

/// One region's measurement.
struct RegionOutcome {
    std::string name;
    std::vector<std::size_t> rows;
    double abs = 0, rel = 0;
    std::size_t pixels = 0, over = 0;            ///< non-band pixels
    std::size_t band_pixels = 0, band_over = 0;  ///< band pixels of this region
    double max_abs = 0, max_rel = 0;             ///< over non-band pixels (finite values)
    int max_x = -1, max_y = -1;                  ///< where max_abs is
    compare::Verdict verdict = compare::Verdict::pass;
    std::string message;
};

struct PlanOutcome {
    std::vector<RegionOutcome> regions;
    std::size_t band_pixels = 0, band_over = 0;
    compare::Verdict verdict = compare::Verdict::pass;
    std::string reason;  ///< the worst check, or a one-line pass summary
};

/// Applies the plan to B against A (same size, RGB); with `only`, pixels
/// outside it are not counted.
PlanOutcome evaluate_plan(const GatePlan& plan, const compare::Image& a, const compare::Image& b,
                          const std::vector<std::uint8_t>* only = nullptr);

/// Compare's own gate beside a plan: mask "all" at the plan's exact
/// thresholds, counted and reported but never failing (the plan's regions
/// decide); NaN and Inf still fail.
compare::GateSet reporting_gates(const GatePlan& plan);

/// The plan and its outcome as results.json records them.
Json plan_json(const GatePlan& plan, const PlanOutcome& outcome);

/// Pixels light k reaches (bit k), from a native raytrace of each light alone
/// (no ambient, black background, no depth-cue colour), for the lights in
/// `lights` (others stay 0).
std::vector<std::uint32_t> light_reach(const scene::Scene& s, const std::vector<int>& lights);

/// The lights that some row of `tables` names as its subject.
std::vector<int> lights_named(const std::vector<const exporters::FidelityTable*>& tables);

}  // namespace shadecheck::validate
