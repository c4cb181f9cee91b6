#pragma once
// Shared by the tests of users' renderers in validate: a small run of the
// subjects against native alone, and the example renderer as a subject.
#include <fmt/format.h>

#include <filesystem>
#include <string>
#include <vector>

#include "validate/validate.h"

namespace shadecheck::test {

/// `subjects` against native alone on the built-in suite (or only `scenes`,
/// built-in scene names) at 48 rows: no cache, no chart, no atlas.
inline validate::ValidateOptions subject_options(const std::filesystem::path& out,
                                                 std::vector<validate::SubjectRenderer> subjects,
                                                 const std::vector<std::string>& scenes = {}) {
    validate::ValidateOptions o;
    o.scenes_dir = SHADECHECK_SCENES;
    for (const std::string& s : scenes)
        o.scenes.push_back(std::filesystem::path(SHADECHECK_SCENES) / (s + ".json"));
    o.renderers = {"native"};
    o.out = out;
    o.use_cache = false;
    o.max_height = 48;
    o.jobs = 2;
    o.chart = o.atlas = false;
    o.subjects = std::move(subjects);
    return o;
}

#ifdef MINIMAL_RENDERER
/// examples/minimal-renderer as the subject "mini", with its fidelity file,
/// the mistake `plant` planted (empty: none).
inline validate::SubjectRenderer example_subject(const std::string& plant) {
    return {"mini",
            fmt::format("'{}' {}{{scene}} {{out}}", MINIMAL_RENDERER,
                        plant.empty() ? "" : "--plant " + plant + " "),
            MINIMAL_RENDERER_FIDELITY};
}
#endif

}  // namespace shadecheck::test
