// shadecheck merge: shards' output folders joined into one report. Each
// shard's items carry their index in the suite's order, so the merged
// document lists them exactly as one run would.
#include <fmt/format.h>

#include <algorithm>
#include <fstream>
#include <set>
#include <sstream>

#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/read_file.h"
#include "validate/files.h"
#include "validate/records.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

/// results.json of a shard is at most this large (a suite of a few hundred
/// scenes is a few MB).
constexpr std::uintmax_t kMaxResultsBytes = 256u << 20;

/// A shard's results.json as records. Only a regular file is read (a link
/// or a FIFO in its place is refused).
Results read_results(const fs::path& dir) {
    const fs::path file = dir / "results.json";
    std::error_code ec;
    if (!fs::exists(fs::symlink_status(file, ec)))
        throw Error(
            fmt::format("{}: no results.json (is this a validate output folder?)", dir.string()));
    const std::string text = read_regular_file(file, "results file", kMaxResultsBytes);
    try {
        return results_from_json(Json::parse(text));
    } catch (const std::exception& e) {
        throw Error(fmt::format("{}: {}", file.string(), e.what()));
    }
}

/// A renderer's status over all shards: available wins (with its version);
/// two different versions are an error (the shards would not be comparable).
std::vector<RendererRecord> merge_renderers(const std::vector<Results>& docs) {
    std::vector<RendererRecord> out;
    for (const Results& d : docs)
        for (const RendererRecord& r : d.renderers) {
            auto it = std::find_if(out.begin(), out.end(),
                                   [&](const RendererRecord& o) { return o.name == r.name; });
            if (it == out.end()) {
                out.push_back(r);
                continue;
            }
            // The shards' times add up (they may have run side by side).
            if (r.seconds) it->seconds = it->seconds.value_or(0) + *r.seconds;
            if (r.processes) it->processes = it->processes.value_or(0) + *r.processes;
            const bool available = r.status == RendererStatus::available;
            if (available && it->status != RendererStatus::available)
                *it = r;
            else if (available && r.version != it->version)
                throw Error(fmt::format("shards used different {} versions: {} and {}", r.name,
                                        r.version.value_or(""), it->version.value_or("")));
        }
    return out;
}

/// The shards ("K/N") a results document holds: its run's shard, or a merged
/// document's run.merged_from.
std::vector<std::string> shards_of(const Results& doc) {
    if (doc.run.merged_from) return *doc.run.merged_from;
    if (doc.run.shard) return {*doc.run.shard};
    return {};
}

/// Which of shards 1..N the documents do not hold, as "K/N, …" (empty: none).
/// Throws Error when two folders are of different splits (N) or suites.
std::string missing_shards(const std::vector<Results>& docs, const std::vector<fs::path>& dirs) {
    int count = 0;
    std::size_t first = 0;
    std::string first_text;
    std::set<int> held;
    for (std::size_t k = 0; k < docs.size(); ++k) {
        if (docs[k].suite_size != docs[0].suite_size)
            throw Error(fmt::format(
                "{} and {}: expected shards of one suite, found suites of {} and {} items",
                dirs[0].string(), dirs[k].string(), docs[0].suite_size, docs[k].suite_size));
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
    std::vector<Results> docs;
    for (const fs::path& d : dirs) docs.push_back(read_results(d));
    // Every check before anything is copied or written.
    Results merged;
    std::vector<ItemRecord> items;
    std::set<std::size_t> seen;
    std::vector<std::string> shards;
    for (std::size_t k = 0; k < docs.size(); ++k) {
        for (const auto& [part, list] :
             {std::pair{"scenes", &docs[k].scenes}, std::pair{"charts", &docs[k].charts},
              std::pair{"atlas", &docs[k].atlas}})
            for (ItemRecord& item : *list) {
                if (!seen.insert(item.suite_index).second)
                    throw Error(fmt::format("{}: {} '{}' is also in another shard",
                                            dirs[k].string(), part, item.name));
                items.push_back(std::move(item));
            }
        merged.run.seconds = std::max(merged.run.seconds, docs[k].run.seconds);
        for (const std::string& s : shards_of(docs[k])) shards.push_back(s);
        for (const std::string& w : docs[k].run.warnings) merged.run.warnings.push_back(w);
    }
    merged.suite_size = docs[0].suite_size;
    const std::string missing = missing_shards(docs, dirs);
    std::string partial;
    if (!missing.empty() || seen.size() != merged.suite_size)
        partial = fmt::format(
            "expected every shard, found {} missing: merged {} of the suite's {} items",
            missing.empty() ? "some" : "shard " + missing, seen.size(), merged.suite_size);
    if (!partial.empty() && !allow_partial)
        throw Error(fmt::format(
            "merge: {} (give every shard's folder, or --allow-partial to merge these)", partial));
    merged.renderers = merge_renderers(docs);
    create_output_folder(out, "output");
    for (std::size_t k = 0; k < docs.size(); ++k)
        if (fs::weakly_canonical(dirs[k]) != fs::weakly_canonical(out))
            for (const char* sub : {"scenes", "atlas"})
                copy_tree(dirs[k] / sub, out / sub, merged.run.warnings, "merge");
    std::sort(items.begin(), items.end(), [](const ItemRecord& a, const ItemRecord& b) {
        return a.suite_index < b.suite_index;
    });
    merged.run.merged_from = shards;
    if (!partial.empty()) {
        merged.run.partial = true;
        merged.run.warnings.push_back("partial merge (--allow-partial): " + partial);
    }
    for (ItemRecord& item : items)
        (item.kind == "chart"   ? merged.charts
         : item.kind == "atlas" ? merged.atlas
                                : merged.scenes)
            .push_back(std::move(item));
    write_reports(merged, out, junit);
    return to_json(merged);
}

}  // namespace shadecheck::validate
