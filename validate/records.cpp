// The typed records of a validate run and their "shadecheck-validate/1" JSON
// (docs/validate.md): keys in the order the document has always had them.
#include "validate/records.h"

#include <fmt/format.h>

#include <array>
#include <utility>

#include "util/error.h"

namespace shadecheck::validate {

namespace {

constexpr std::array<std::pair<Verdict, const char*>, 6> kVerdicts = {
    {{Verdict::pass, "PASS"},
     {Verdict::warning, "WARNING"},
     {Verdict::failure, "FAILURE"},
     {Verdict::error, "ERROR"},
     {Verdict::skipped, "SKIPPED"},
     {Verdict::info, "INFO"}}};
constexpr std::array<std::pair<RenderStatus, const char*>, 3> kRenderStatuses = {
    {{RenderStatus::ok, "ok"}, {RenderStatus::skipped, "skipped"}, {RenderStatus::error, "error"}}};
constexpr std::array<std::pair<RendererStatus, const char*>, 3> kRendererStatuses = {
    {{RendererStatus::available, "available"},
     {RendererStatus::skipped, "skipped"},
     {RendererStatus::missing, "missing"}}};

template <class E, std::size_t N>
std::string name_of(const std::array<std::pair<E, const char*>, N>& names, E e) {
    for (const auto& [value, text] : names)
        if (value == e) return text;
    return "?";
}

template <class E, std::size_t N>
E parse_name(const std::array<std::pair<E, const char*>, N>& names, const std::string& text,
             const char* what) {
    std::string expected;
    for (const auto& [value, name] : names) {
        if (text == name) return value;
        expected += fmt::format("{}{}", expected.empty() ? "" : ", ", name);
    }
    throw Error(fmt::format("results: expected a {} ({}), found '{}'", what, expected, text));
}

// Optional keys: absent in the document is nullopt in the record, and back.
template <class T>
void put(Json& j, const char* key, const std::optional<T>& v) {
    if (v) j[key] = *v;
}
void put(Json& j, const char* key, const Json& v) {
    if (!v.is_null()) j[key] = v;
}

/// The value of a required key, with an error naming the key and what was found.
template <class T>
T need(const Json& j, const char* key, const char* where) {
    if (!j.is_object() || !j.contains(key))
        throw Error(fmt::format("results: {}: expected key \"{}\", found none", where, key));
    try {
        return j.at(key).get<T>();
    } catch (const std::exception& e) {
        throw Error(fmt::format("results: {}.{}: {}", where, key, e.what()));
    }
}
template <class T>
void get(const Json& j, const char* key, std::optional<T>& out, const char* where) {
    if (j.contains(key)) out = need<T>(j, key, where);
}
void get(const Json& j, const char* key, Json& out) {
    if (j.contains(key)) out = j.at(key);
}

}  // namespace

std::string to_string(Verdict v) {
    return name_of(kVerdicts, v);
}
Verdict verdict_from_string(const std::string& text) {
    return parse_name(kVerdicts, text, "verdict");
}
Verdict verdict_from_compare(compare::Verdict v) {
    switch (v) {
        case compare::Verdict::pass:
            return Verdict::pass;
        case compare::Verdict::warn:
            return Verdict::warning;
        case compare::Verdict::fail:
            return Verdict::failure;
    }
    return Verdict::error;
}
bool is_problem(Verdict v) {
    return v == Verdict::failure || v == Verdict::error;
}

std::string to_string(RenderStatus s) {
    return name_of(kRenderStatuses, s);
}
RenderStatus render_status_from_string(const std::string& text) {
    return parse_name(kRenderStatuses, text, "render status");
}
std::string to_string(RendererStatus s) {
    return name_of(kRendererStatuses, s);
}
RendererStatus renderer_status_from_string(const std::string& text) {
    return parse_name(kRendererStatuses, text, "renderer status");
}

Json to_json(const ComparisonRecord& c) {
    Json j = {{"id", c.id}, {"a", c.a}, {"b", c.b}, {"gating", c.gating}};
    if (c.tolerance)
        j["tolerance"] = {{"abs", c.tolerance->abs},
                          {"rel", c.tolerance->rel},
                          {"band_percent", c.tolerance->band_percent},
                          {"interior_percent", c.tolerance->interior_percent},
                          {"source", c.tolerance->source}};
    if (c.maps) {
        j["maps"] = {{"abs", c.maps->abs}, {"signed", c.maps->signed_map}};
        put(j["maps"], "flip", c.maps->flip);
        put(j["maps"], "gate", c.maps->gate);
        put(j["maps"], "viewer", c.maps->viewer);
        put(j["maps"], "a_exr", c.maps->a_exr);
        put(j["maps"], "b_exr", c.maps->b_exr);
    }
    put(j, "map_scale", c.map_scale);
    j["verdict"] = to_string(c.verdict);
    if (c.measured_verdict) j["measured_verdict"] = to_string(*c.measured_verdict);
    j["reason"] = c.reason;
    put(j, "gates", c.gates);
    put(j, "metrics", c.metrics);
    if (!c.not_checked.empty()) j["not_checked"] = c.not_checked;
    put(j, "features_checked", c.features_checked);
    put(j, "diagnosis", c.diagnosis);
    return j;
}

ComparisonRecord comparison_from_json(const Json& j) {
    constexpr const char* where = "comparison";
    ComparisonRecord c;
    c.id = need<std::string>(j, "id", where);
    c.a = need<std::string>(j, "a", where);
    c.b = need<std::string>(j, "b", where);
    c.gating = j.value("gating", true);
    if (j.contains("tolerance")) {
        const Json& t = j["tolerance"];
        c.tolerance =
            Tolerance{need<double>(t, "abs", "tolerance"), need<double>(t, "rel", "tolerance"),
                      need<double>(t, "band_percent", "tolerance"),
                      need<double>(t, "interior_percent", "tolerance"),
                      need<std::string>(t, "source", "tolerance")};
    }
    if (j.contains("maps")) {
        const Json& m = j["maps"];
        c.maps.emplace();
        c.maps->abs = need<std::string>(m, "abs", "maps");
        c.maps->signed_map = need<std::string>(m, "signed", "maps");
        get(m, "flip", c.maps->flip, "maps");
        get(m, "gate", c.maps->gate, "maps");
        get(m, "viewer", c.maps->viewer, "maps");
        get(m, "a_exr", c.maps->a_exr, "maps");
        get(m, "b_exr", c.maps->b_exr, "maps");
    }
    get(j, "map_scale", c.map_scale, where);
    c.verdict = verdict_from_string(need<std::string>(j, "verdict", where));
    if (j.contains("measured_verdict"))
        c.measured_verdict = verdict_from_string(need<std::string>(j, "measured_verdict", where));
    c.reason = j.value("reason", "");
    get(j, "gates", c.gates);
    get(j, "metrics", c.metrics);
    if (j.contains("not_checked"))
        c.not_checked = need<std::vector<std::string>>(j, "not_checked", where);
    get(j, "features_checked", c.features_checked);
    get(j, "diagnosis", c.diagnosis);
    return c;
}

Json to_json(const RenderRecord& r) {
    Json j = {{"id", r.id}, {"renderer", r.renderer}};
    put(j, "method", r.method);
    put(j, "shading", r.shading);
    put(j, "shadows", r.shadows);
    j["status"] = to_string(r.status);
    put(j, "reason", r.reason);
    put(j, "cache", r.cache);
    put(j, "fidelity", r.fidelity);
    put(j, "version", r.version);
    put(j, "seconds", r.seconds);
    put(j, "render_seconds", r.render_seconds);
    put(j, "pixels", r.pixels);
    put(j, "image", r.image);
    if (r.terms) {
        j["terms"] = Json::array();
        for (const RenderTerm& t : *r.terms)
            j["terms"].push_back({{"name", t.name}, {"image", t.image}});
    }
    put(j, "shading_used", r.shading_used);
    put(j, "warnings", r.warnings);
    return j;
}

RenderRecord render_from_json(const Json& j) {
    constexpr const char* where = "render";
    RenderRecord r;
    r.id = need<std::string>(j, "id", where);
    r.renderer = need<std::string>(j, "renderer", where);
    get(j, "method", r.method, where);
    get(j, "shading", r.shading, where);
    get(j, "shadows", r.shadows, where);
    r.status = render_status_from_string(need<std::string>(j, "status", where));
    get(j, "reason", r.reason, where);
    get(j, "cache", r.cache, where);
    get(j, "fidelity", r.fidelity);
    get(j, "version", r.version, where);
    get(j, "seconds", r.seconds, where);
    get(j, "render_seconds", r.render_seconds, where);
    get(j, "pixels", r.pixels, where);
    get(j, "image", r.image, where);
    if (j.contains("terms")) {
        r.terms.emplace();
        for (const Json& t : j["terms"])
            r.terms->push_back(
                {need<std::string>(t, "name", "term"), need<std::string>(t, "image", "term")});
    }
    get(j, "shading_used", r.shading_used, where);
    get(j, "warnings", r.warnings, where);
    return r;
}

Json to_json(const ItemRecord& item) {
    Json j;
    if (item.kind != "scene") {
        // A chart's or an atlas regime's own document, its verdict from the record.
        j = item.document.is_object() ? item.document : Json::object();
        j["name"] = item.name;
        j["verdict"] = to_string(item.verdict);
        if (j.contains("reason") || !item.reason.empty()) j["reason"] = item.reason;
    } else {
        j = {{"name", item.name}};
        put(j, "file", item.file);
        put(j, "validates", item.validates);
        put(j, "width", item.width);
        put(j, "height", item.height);
        put(j, "scene_sha256", item.scene_sha256);
        put(j, "features", item.features);
        j["renders"] = Json::array();
        for (const RenderRecord& r : item.renders) j["renders"].push_back(to_json(r));
        j["comparisons"] = Json::array();
        for (const ComparisonRecord& c : item.comparisons) j["comparisons"].push_back(to_json(c));
        j["verdict"] = to_string(item.verdict);
        j["reason"] = item.reason;
    }
    if (item.reused_from) j["reused_from"] = *item.reused_from;
    j["kind"] = item.kind;
    j["suite_index"] = item.suite_index;
    return j;
}

ItemRecord item_from_json(const Json& j) {
    constexpr const char* where = "item";
    ItemRecord item;
    item.kind = j.value("kind", "scene");
    item.suite_index = need<std::size_t>(j, "suite_index", where);
    item.name = need<std::string>(j, "name", where);
    item.verdict = verdict_from_string(need<std::string>(j, "verdict", where));
    item.reason = j.value("reason", "");
    get(j, "reused_from", item.reused_from, where);
    if (item.kind != "scene") {
        item.document = j;
        item.document.erase("kind");
        item.document.erase("suite_index");
        item.document.erase("reused_from");
        return item;
    }
    get(j, "file", item.file, where);
    get(j, "validates", item.validates, where);
    get(j, "width", item.width, where);
    get(j, "height", item.height, where);
    get(j, "scene_sha256", item.scene_sha256, where);
    get(j, "features", item.features, where);
    for (const Json& r : j.value("renders", Json::array()))
        item.renders.push_back(render_from_json(r));
    for (const Json& c : j.value("comparisons", Json::array()))
        item.comparisons.push_back(comparison_from_json(c));
    return item;
}

Json to_json(const Results& results) {
    Json j = {{"format", "shadecheck-validate/1"}};
    j["renderers"] = Json::array();
    for (const RendererRecord& r : results.renderers) {
        Json rj = {{"name", r.name}};
        put(rj, "label", r.label);
        rj["status"] = to_string(r.status);
        put(rj, "required", r.required);
        put(rj, "version", r.version);
        put(rj, "exporter_version", r.exporter_version);
        put(rj, "reason", r.reason);
        put(rj, "seconds", r.seconds);
        put(rj, "processes", r.processes);
        j["renderers"].push_back(rj);
    }
    const RunRecord& run = results.run;
    Json rj = Json::object();
    put(rj, "merged_from", run.merged_from);
    put(rj, "shard", run.shard);
    put(rj, "jobs", run.jobs);
    put(rj, "cache", run.cache);
    rj["seconds"] = run.seconds;
    rj["warnings"] = run.warnings;
    put(rj, "partial", run.partial);
    put(rj, "reused", run.reused);
    j["run"] = rj;
    j["suite_size"] = results.suite_size;
    for (const auto& [key, items] :
         {std::pair{"scenes", &results.scenes}, std::pair{"charts", &results.charts},
          std::pair{"atlas", &results.atlas}}) {
        j[key] = Json::array();
        for (const ItemRecord& item : *items) j[key].push_back(to_json(item));
    }
    return j;
}

Results results_from_json(const Json& j) {
    constexpr const char* where = "results";
    if (j.value("format", "") != "shadecheck-validate/1")
        throw Error(fmt::format("results: expected format \"shadecheck-validate/1\", found {}",
                                j.contains("format") ? j["format"].dump() : "none"));
    Results out;
    for (const Json& r : j.value("renderers", Json::array())) {
        RendererRecord rr;
        rr.name = need<std::string>(r, "name", "renderer");
        get(r, "label", rr.label, "renderer");
        rr.status = renderer_status_from_string(need<std::string>(r, "status", "renderer"));
        get(r, "required", rr.required, "renderer");
        get(r, "version", rr.version, "renderer");
        get(r, "exporter_version", rr.exporter_version, "renderer");
        get(r, "reason", rr.reason, "renderer");
        get(r, "seconds", rr.seconds, "renderer");
        get(r, "processes", rr.processes, "renderer");
        out.renderers.push_back(std::move(rr));
    }
    const Json run = j.value("run", Json::object());
    get(run, "merged_from", out.run.merged_from, "run");
    get(run, "shard", out.run.shard, "run");
    get(run, "jobs", out.run.jobs, "run");
    get(run, "cache", out.run.cache, "run");
    out.run.seconds = run.value("seconds", 0.0);
    out.run.warnings = run.value("warnings", std::vector<std::string>{});
    get(run, "partial", out.run.partial, "run");
    get(run, "reused", out.run.reused, "run");
    out.suite_size = need<std::size_t>(j, "suite_size", where);
    for (const auto& [key, items] :
         {std::pair{"scenes", &out.scenes}, std::pair{"charts", &out.charts},
          std::pair{"atlas", &out.atlas}})
        for (const Json& item : j.value(key, Json::array())) items->push_back(item_from_json(item));
    return out;
}

int exit_code(const Results& results) {
    for (const auto* items : {&results.scenes, &results.charts, &results.atlas})
        for (const ItemRecord& item : *items)
            if (is_problem(item.verdict)) return 2;
    return 0;
}

}  // namespace shadecheck::validate
