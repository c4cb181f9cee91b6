#include "exporters/fidelity.h"

#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "scene/error.h"

namespace shadecheck::exporters {

const char* to_string(Fidelity f) {
    switch (f) {
        case Fidelity::exact:
            return "exact";
        case Fidelity::approximate:
            return "approximate";
        case Fidelity::unsupported:
            return "unsupported";
    }
    return "?";
}

const char* to_string(BoundKind k) {
    return k == BoundKind::absolute ? "absolute" : "relative";
}

Fidelity FidelityTable::overall() const {
    Fidelity worst = Fidelity::exact;
    for (const FidelityEntry& e : entries)
        if (static_cast<int>(e.status) > static_cast<int>(worst)) worst = e.status;
    return worst;
}

std::vector<const FidelityEntry*> FidelityTable::with(Fidelity status) const {
    std::vector<const FidelityEntry*> out;
    for (const FidelityEntry& e : entries)
        if (e.status == status) out.push_back(&e);
    return out;
}

std::string to_json(const FidelityTable& table, const std::string& scene_name) {
    nlohmann::ordered_json rows = nlohmann::ordered_json::array();
    for (const FidelityEntry& e : table.entries) {
        nlohmann::ordered_json row;
        row["feature"] = e.feature;
        row["subject"] = e.subject;
        row["status"] = to_string(e.status);
        row["why"] = e.why;
        if (e.bound) row["bound"] = {{"value", e.bound->value}, {"kind", to_string(e.bound->kind)}};
        rows.push_back(std::move(row));
    }
    nlohmann::ordered_json doc;
    doc["format"] = "shadecheck-fidelity/1";
    doc["renderer"] = table.renderer;
    doc["scene"] = scene_name;
    doc["overall"] = to_string(table.overall());
    doc["entries"] = std::move(rows);
    return doc.dump(2) + "\n";
}

namespace {

Fidelity fidelity_from_string(const std::string& s, const std::string& label) {
    for (Fidelity f : {Fidelity::exact, Fidelity::approximate, Fidelity::unsupported})
        if (s == to_string(f)) return f;
    throw Error(
        fmt::format("{}: expected a status exact|approximate|unsupported, got '{}'", label, s));
}

}  // namespace

FidelityTable fidelity_from_json(const std::string& text, const std::string& label) {
    try {
        const auto doc = nlohmann::json::parse(text);
        if (doc.at("format") != "shadecheck-fidelity/1")
            throw Error(fmt::format("{}: expected format shadecheck-fidelity/1", label));
        FidelityTable t;
        t.renderer = doc.at("renderer").get<std::string>();
        for (const auto& row : doc.at("entries")) {
            FidelityEntry e;
            e.feature = row.at("feature").get<std::string>();
            // Optional: a user's fidelity file may leave it out (the whole scene).
            e.subject = row.contains("subject") ? row.at("subject").get<std::string>() : "";
            e.status = fidelity_from_string(row.at("status").get<std::string>(), label);
            e.why = row.at("why").get<std::string>();
            if (row.contains("bound"))
                e.bound = Bound{row["bound"].at("value").get<double>(),
                                row["bound"].at("kind") == "relative" ? BoundKind::relative
                                                                      : BoundKind::absolute};
            t.entries.push_back(std::move(e));
        }
        return t;
    } catch (const nlohmann::json::exception& e) {
        throw Error(fmt::format("{}: expected a shadecheck-fidelity/1 JSON file, got: {}", label,
                                e.what()));
    }
}

ShapesUsed shapes_used(const scene::Scene& s) {
    ShapesUsed u;
    for (const scene::Object& o : s.objects) {
        ++u.count[scene::shape_name(o.shape)];
        u.transformed |= !o.world_from_object.matrix().isIdentity(0);
    }
    return u;
}

TermsUsed terms_used(const scene::Scene& s) {
    TermsUsed t;
    for (const scene::Material& m : s.materials) {
        t.ambient |= m.ka > 0 && (s.ambient > 0).any();
        t.diffuse |= m.kd > 0 && !s.lights.empty();
        t.phong |= m.ks > 0 && m.highlight == scene::Highlight::phong && !s.lights.empty();
        t.blinn |= m.ks > 0 && m.highlight == scene::Highlight::blinn && !s.lights.empty();
    }
    return t;
}

}  // namespace shadecheck::exporters
