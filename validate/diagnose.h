#pragma once
/// What is wrong with a user's renderer when its comparison against native
/// fails (issue 16; docs/your-renderer.md, "When a comparison fails"). Two steps on D = B − A (A
/// native raytrace, B the user's image) over the interior pixels (object pixels off the edge band),
/// all three channels:
///
/// 1. The term fit: D ≈ Σ c_j T_j by least squares over native's term images
///    (renderer/terms.h). A term the user's renderer scales wrongly shows as
///    "lights[1].specular × 1.94 (expected 1)" (coefficient 1 + c_j; for
///    `lights[k].shadowed`, which A does not contain, c_j with 0 expected),
///    and the fit's share of the error 1 − |residual|²/|D|².
/// 2. The catalogue: for each known mistake (the example renderer's --plant
///    ids), native's image H with that mistake; a mistake whose H does not
///    change the image is not considered. Its share of the error is
///    1 − |D − (H − A)|²/|D|² (coefficient 1, nothing fitted); the cause named
///    is the best one when its share reaches kCauseShare.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "renderer/render.h"
#include "renderer/terms.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// The share of D a catalogue entry must explain to be named the cause
/// (docs/your-renderer.md, "When a comparison fails" gives the measurements behind it).
inline constexpr double kCauseShare = 0.9;

/// A term's share |c_j T_j|/|D| from which the fit reports it.
inline constexpr double kTermMatters = 0.05;

struct TermCoefficient {
    std::string term;
    double coefficient = 1;  ///< 1 + c_j (c_j for a term A does not hold)
    double expected = 1;     ///< 1, or 0 for lights[k].shadowed
    double part = 0;         ///< |c_j T_j| / |D|
};

struct CatalogueEntry {
    std::string id;     ///< the example renderer's --plant id ("inverse-distance")
    std::string title;  ///< "attenuation 1/d where 1/d² was meant"
    std::string shape;  ///< the residual's shape in words
};

/// The catalogue, in the order it is tried (docs/your-renderer.md, "When a comparison fails").
const std::vector<CatalogueEntry>& catalogue();

struct HypothesisShare {
    CatalogueEntry entry;
    double share = 0;  ///< 1 − |D − (H − A)|²/|D|²
};

struct Diagnosis {
    std::size_t pixels = 0;                   ///< interior pixels fitted
    double error_norm = 0;                    ///< |D| over them (all channels)
    std::vector<TermCoefficient> terms;       ///< those that matter, largest part first
    double explained = 0;                     ///< the fit's 1 − |residual|²/|D|²
    std::vector<HypothesisShare> hypotheses;  ///< those considered, best first
    std::optional<HypothesisShare> cause;     ///< the best, when share ≥ kCauseShare
    std::vector<std::string> not_considered;  ///< "id: why" for the rest
};

struct DiagnosisInput {
    const scene::Scene* scene = nullptr;    ///< what A was rendered from
    renderer::RenderOptions options;        ///< how (raytrace, its shadows)
    const renderer::Render* a = nullptr;    ///< native
    const std::vector<float>* b = nullptr;  ///< the user's linear RGB, A's size
    /// 1 for the pixels fitted; empty: A's object pixels.
    std::vector<std::uint8_t> interior;
};

/// The diagnosis of B against A. Throws Error when the images differ in size.
Diagnosis diagnose(const DiagnosisInput& in);

/// The hypothesis image of catalogue entry `id` for `in` (what native renders
/// with that mistake), or nothing when the entry does not apply to the scene
/// (`why` says why). Exposed for tests.
std::optional<renderer::Plane> hypothesis(const std::string& id, const DiagnosisInput& in,
                                          const std::vector<renderer::TermImage>& terms,
                                          std::string& why);

/// "lights[1].specular × 1.94 (expected 1); explains 99.6% of the error", and
/// the cause when there is one: one line for the summary.
std::string summary_line(const Diagnosis& d);

/// The record's `diagnosis` (docs/validate.md).
Json to_json(const Diagnosis& d);
/// The one line summary_line gives, from the record (merge reads records back).
std::string summary_line(const Json& diagnosis);

}  // namespace shadecheck::validate
