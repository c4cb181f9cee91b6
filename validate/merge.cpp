// shadecheck merge: shards' output folders joined into one report. Each
// shard's items carry their index in the suite's order, so the merged
// document lists them exactly as one run would.
#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "util/atomic_write.h"
#include "scene/error.h"
#include "validate/context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

Json read_results(const fs::path& dir) {
    const fs::path file = dir / "results.json";
    std::ifstream in(file);
    if (!in)
        throw Error(
            fmt::format("{}: no results.json (is this a validate output folder?)", dir.string()));
    try {
        std::stringstream ss;
        ss << in.rdbuf();
        Json j = Json::parse(ss.str());
        if (j.value("format", "") != "shadecheck-validate/1")
            throw Error("format is not shadecheck-validate/1");
        return j;
    } catch (const std::exception& e) {
        throw Error(fmt::format("{}: {}", file.string(), e.what()));
    }
}

void copy_tree(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    if (!fs::is_directory(from, ec)) return;
    fs::create_directories(to);
    fs::copy(from, to, fs::copy_options::recursive | fs::copy_options::overwrite_existing, ec);
    if (ec)
        throw Error(
            fmt::format("{}: cannot copy into {}: {}", from.string(), to.string(), ec.message()));
}

/// A renderer's status over all shards: available wins (with its version);
/// two different versions are an error (the shards would not be comparable).
Json merge_renderers(const std::vector<Json>& docs) {
    Json out = Json::array();
    for (const Json& d : docs)
        for (const Json& r : d.value("renderers", Json::array())) {
            auto it = std::find_if(out.begin(), out.end(),
                                   [&](const Json& o) { return o["name"] == r["name"]; });
            if (it == out.end()) {
                out.push_back(r);
                continue;
            }
            if (r.value("status", "") == "available" && it->value("status", "") != "available")
                *it = r;
            else if (r.value("status", "") == "available" &&
                     r.value("version", "") != it->value("version", ""))
                throw Error(fmt::format("shards used different {} versions: {} and {}",
                                        r.value("name", ""), r.value("version", ""),
                                        it->value("version", "")));
        }
    return out;
}

/// The shards ("K/N") a results document holds: its run's shard, or a merged
/// document's run.merged_from.
std::vector<std::string> shards_of(const Json& doc) {
    const Json run = doc.value("run", Json::object());
    if (run.contains("merged_from")) return run["merged_from"].get<std::vector<std::string>>();
    if (run.contains("shard")) return {run["shard"].get<std::string>()};
    return {};
}

/// Which of shards 1..N the documents do not hold, as "K/N, …" (empty: none).
/// Throws Error when two folders are of different splits (N) or suites.
std::string missing_shards(const std::vector<Json>& docs, const std::vector<fs::path>& dirs) {
    int count = 0;
    std::size_t first = 0;
    std::string first_text;
    std::set<int> held;
    for (std::size_t k = 0; k < docs.size(); ++k) {
        if (docs[k].value("suite_size", std::size_t(0)) !=
            docs[0].value("suite_size", std::size_t(0)))
            throw Error(fmt::format(
                "{} and {}: expected shards of one suite, found suites of {} and {} items",
                dirs[0].string(), dirs[k].string(), docs[0].value("suite_size", 0),
                docs[k].value("suite_size", 0)));
        for (const std::string& text : shards_of(docs[k])) {
            const Shard s = parse_shard(text);
            if (count == 0) count = s.count, first = k, first_text = text;
            if (s.count != count)
                throw Error(fmt::format("{} and {}: expected shards of one split, found {} and {}",
                                        dirs[first].string(), dirs[k].string(), first_text, text));
            held.insert(s.index);
        }
    }
    std::string missing;
    for (int i = 1; i <= count; ++i)
        if (!held.count(i))
            missing += fmt::format("{}{}/{}", missing.empty() ? "" : ", ", i, count);
    return missing;
}

}  // namespace

Json merge_results(const std::vector<fs::path>& dirs, const fs::path& out, const fs::path& junit,
                   bool allow_partial) {
    if (dirs.empty()) throw Error("merge: expected at least one shard folder");
    std::vector<Json> docs;
    for (const fs::path& d : dirs) docs.push_back(read_results(d));
    // Every check before anything is copied or written.
    std::vector<Json> items;
    std::set<std::size_t> seen;
    double seconds = 0;
    Json shards = Json::array(), warnings = Json::array();
    for (std::size_t k = 0; k < docs.size(); ++k) {
        for (const char* part : {"scenes", "charts", "atlas"})
            for (Json& item : docs[k][part]) {
                const std::size_t index = item.value("suite_index", std::size_t(0));
                if (!seen.insert(index).second)
                    throw Error(fmt::format("{}: {} '{}' is also in another shard",
                                            dirs[k].string(), part, item.value("name", "")));
                items.push_back(std::move(item));
            }
        const Json run = docs[k].value("run", Json::object());
        seconds = std::max(seconds, run.value("seconds", 0.0));
        for (const std::string& s : shards_of(docs[k])) shards.push_back(s);
        for (const Json& w : run.value("warnings", Json::array())) warnings.push_back(w);
    }
    const std::size_t suite_size = docs[0].value("suite_size", std::size_t(0));
    const std::string missing = missing_shards(docs, dirs);
    std::string partial;
    if (!missing.empty() || seen.size() != suite_size)
        partial =
            fmt::format("expected every shard, found {} missing: merged {} of the suite's {} items",
                        missing.empty() ? "some" : "shard " + missing, seen.size(), suite_size);
    if (!partial.empty() && !allow_partial)
        throw Error(fmt::format(
            "merge: {} (give every shard's folder, or --allow-partial to merge these)", partial));
    create_output_folder(out, "output");
    for (std::size_t k = 0; k < docs.size(); ++k)
        if (fs::weakly_canonical(dirs[k]) != fs::weakly_canonical(out))
            for (const char* sub : {"scenes", "atlas"}) copy_tree(dirs[k] / sub, out / sub);
    std::sort(items.begin(), items.end(), [](const Json& a, const Json& b) {
        return a.value("suite_index", std::size_t(0)) < b.value("suite_index", std::size_t(0));
    });
    Json results = {{"format", "shadecheck-validate/1"}, {"renderers", merge_renderers(docs)}};
    results["run"] = {{"merged_from", shards}, {"seconds", seconds}, {"warnings", warnings}};
    results["suite_size"] = suite_size;
    if (!partial.empty()) {
        results["run"]["partial"] = true;
        results["run"]["warnings"].push_back("partial merge (--allow-partial): " + partial);
    }
    Json scenes = Json::array(), charts = Json::array(), atlas = Json::array();
    for (Json& item : items) {
        const std::string kind = item.value("kind", "scene");
        (kind == "chart" ? charts : kind == "atlas" ? atlas : scenes).push_back(std::move(item));
    }
    results["scenes"] = scenes;
    results["charts"] = charts;
    results["atlas"] = atlas;
    write_reports(results, out, junit);
    return results;
}

}  // namespace shadecheck::validate
