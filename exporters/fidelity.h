#pragma once
/// The fidelity table an exporter returns (docs/design.md, "Exporters and
/// references"): for every feature a scene uses, how exactly the target
/// renderer reproduces it. A comparison holds exact features to tight
/// thresholds, approximate ones to their bound, and skips unsupported ones.
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "scene/scene.h"

namespace shadecheck::exporters {

enum class Fidelity { exact, approximate, unsupported };

const char* to_string(Fidelity f);

/// How a bound is meant: an absolute difference in linear image units, or a
/// difference relative to the native value.
enum class BoundKind { absolute, relative };

const char* to_string(BoundKind k);

struct Bound {
    double value = 0;
    BoundKind kind = BoundKind::absolute;
};

/// One row: `feature` is a docs/scene-format.md feature tag where one exists
/// ("specular.phong") or a finer name ("output.precision"); `subject` names
/// the scene element it is about ("lights[1]", "materials[0]"), empty for the
/// whole scene. `why` says how the feature is mapped and, when not exact, why.
struct FidelityEntry {
    std::string feature;
    std::string subject;
    Fidelity status = Fidelity::exact;
    std::string why;
    std::optional<Bound> bound;  ///< approximate entries; exact ones may state their residual
};

struct FidelityTable {
    std::string renderer;  ///< "povray"
    std::vector<FidelityEntry> entries;

    void add(FidelityEntry e) { entries.push_back(std::move(e)); }
    /// The worst status of any entry (exact for an empty table).
    Fidelity overall() const;
    /// The entries with a given status.
    std::vector<const FidelityEntry*> with(Fidelity status) const;
};

/// `{"format": "shadecheck-fidelity/1", "renderer", "scene", "overall",
/// "entries": [{"feature", "subject", "status", "why", "bound": {"value",
/// "kind"}}]}`, pretty-printed.
std::string to_json(const FidelityTable& table, const std::string& scene_name);

/// The reflection terms a scene's materials contribute (so rows for them are
/// written): ambient where ka > 0 under a non-black ambient light; diffuse and
/// the highlights only with a light.
struct TermsUsed {
    bool ambient = false, diffuse = false, phong = false, blinn = false;
};
TermsUsed terms_used(const scene::Scene& s);

/// The shapes a scene's objects use, with their counts ("sphere" → 2, by
/// name), and whether any object has a transform other than the identity:
/// what each exporter's shape and transform rows describe.
struct ShapesUsed {
    std::map<std::string, int> count;
    bool transformed = false;
};
ShapesUsed shapes_used(const scene::Scene& s);

/// Reads what to_json wrote (a row's `subject` may be left out: the whole scene).
/// Throws Error naming `label` on malformed input.
FidelityTable fidelity_from_json(const std::string& text, const std::string& label);

}  // namespace shadecheck::exporters
