#pragma once
/// `compare --fidelity FILE`: validate's fidelity gates (validate/gate_plan.h)
/// applied to one pair of images, so that a standalone comparison of native
/// against a reference reaches validate's verdict. The plan and its
/// evaluation are validate's own code; this file builds only the subject maps
/// the plan needs: from the scene (`--scene`) exactly as validate does, or
/// from the images' AOVs when no scene is given.
#include <string>
#include <vector>

#include "compare/compare.h"
#include "validate/gate_plan.h"

namespace shadecheck::cli {

struct FidelityInputs {
    std::string table;   ///< the shadecheck-fidelity/1 JSON file
    std::string scene;   ///< optional: the scene file, for validate's exact subject maps
    std::string a_file;  ///< A's file: its objectId and N.X N.Y N.Z channels without --scene
    const std::vector<float>* object_id = nullptr;  ///< --object-id, overrides A's ids
    std::uint64_t max_pixels = 0;
};

struct FidelityGate {
    validate::GatePlan plan;
    std::vector<float> ids;  ///< edge-marked object ids for compare's masks (empty: none)
    std::string ids_source;
};

/// Reads the table and builds the plan for images of `a`'s size. Throws
/// Error (input) on a bad table or scene, (mismatch) when the scene's size
/// differs from the images', (io) when the table's scoped rows need object
/// ids and none are given.
FidelityGate fidelity_gate(const FidelityInputs& in, const compare::Image& a);

/// Evaluates the plan on B against A and adds one check per region that has
/// pixels and one for the edge band to `result` (its verdict becomes the
/// worst of all checks).
void add_fidelity_checks(const FidelityGate& gate, const compare::Image& a, const compare::Image& b,
                         compare::CompareResult& result);

}  // namespace shadecheck::cli
