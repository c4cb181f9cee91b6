// The validate run: the suite's items in a deterministic order, this shard's
// share of them on --jobs worker threads, and the results document.
#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <map>
#include <optional>
#include <regex>
#include <set>
#include <thread>

#include "reference/command.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

ReferenceState* Context::find(const std::string& name) {
    for (auto& r : references)
        if (r.ref->name() == name) return &r;
    return nullptr;
}

ItemTrace*& current_item_trace() {
    thread_local ItemTrace* trace = nullptr;
    return trace;
}

void Context::warn(const std::string& message) {
    if (ItemTrace* t = current_item_trace()) t->warnings.push_back(message);
    std::lock_guard<std::mutex> lock(log_mutex);
    warnings.push_back(message);
}

void Context::used_reference(const fs::path& dir) {
    ItemTrace* t = current_item_trace();
    if (!t) return;
    try {
        t->references.emplace_back(fs::relative(dir, cache.root()).string(),
                                   provenance_digest(dir));
    } catch (const std::exception&) {
        t->reusable = false;  // not stored after all: this record could not be verified later
    }
}

void Context::progress(const std::string& message) {
    if (!options.progress) return;
    std::lock_guard<std::mutex> lock(log_mutex);
    options.progress(message);
}

Shard parse_shard(const std::string& text) {
    const auto slash = text.find('/');
    try {
        if (slash == std::string::npos) throw std::invalid_argument("no slash");
        std::size_t used = 0;
        const int k = std::stoi(text.substr(0, slash), &used);
        if (used != slash) throw std::invalid_argument("K");
        const std::string n_text = text.substr(slash + 1);
        const int n = std::stoi(n_text, &used);
        if (used != n_text.size() || k < 1 || n < 1 || k > n) throw std::invalid_argument("range");
        return {k, n};
    } catch (const std::exception&) {
        throw Error(
            fmt::format("--shard: expected K/N with 1 <= K <= N (e.g. 2/3), got '{}'", text));
    }
}

fs::path default_cache_dir(const fs::path& out) {
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return fs::path(x) / "shadecheck";
    if (const char* h = std::getenv("HOME"); h && *h) return fs::path(h) / ".cache" / "shadecheck";
    return out / ".cache";
}

std::vector<std::string> chart_studies() {
    return {"tessellated-sphere", "teapot"};
}

namespace {

/// Every *.json in `dir` (not its subfolders), sorted. `what` says which
/// folder it is, for the errors (a missing folder, a folder with no scene),
/// and `hint` what else to do.
std::vector<fs::path> scenes_in(const fs::path& dir, const std::string& what,
                                const std::string& hint) {
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(fmt::format("{}: {} not found (expected a folder of scene files{})",
                                dir.string(), what, hint));
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir))
        if (e.is_regular_file() && e.path().extension() == ".json") out.push_back(e.path());
    std::sort(out.begin(), out.end());
    if (out.empty())
        throw Error(fmt::format(
            "{}: expected at least one scene file (*.json) in the {}, found none: nothing to "
            "validate{}",
            dir.string(), what, hint));
    return out;
}

/// Whether a run includes the built-in suite: asked for, or nothing else given.
bool runs_builtin(const ValidateOptions& o) {
    return o.builtin || (o.scenes.empty() && o.user_scenes_dir.empty());
}

/// The suite's items in their fixed order: the built-in suite's scenes, the
/// --scenes-dir scenes (each sorted by file name), the scenes given one by
/// one, then (built-in suite only) the chart studies and the atlas regimes.
std::vector<Item> suite_items(const ValidateOptions& o) {
    std::vector<Item> items;
    const bool builtin = runs_builtin(o);
    std::vector<fs::path> files;
    if (builtin)
        files = scenes_in(o.scenes_dir, "built-in scene folder",
                          "; --scenes-dir DIR runs your own scenes instead");
    if (!o.user_scenes_dir.empty())
        for (fs::path& f : scenes_in(o.user_scenes_dir, "--scenes-dir folder", ""))
            files.push_back(std::move(f));
    files.insert(files.end(), o.scenes.begin(), o.scenes.end());
    for (const fs::path& f : files) {
        std::error_code ec;
        if (!fs::is_regular_file(f, ec))
            throw Error(fmt::format("{}: no such scene file", f.string()));
        items.push_back({"scene", f.stem().string(), f});
    }
    if (builtin && o.chart)
        for (const std::string& s : chart_studies()) items.push_back({"chart", s, {}});
    if (builtin && o.atlas)
        for (Item& a : atlas_items(o.atlas_dir.empty() ? o.scenes_dir / "atlas" : o.atlas_dir))
            items.push_back(std::move(a));
    return items;
}

/// The `name` a scene file gives itself (its output folder is OUT/scenes/NAME),
/// or nothing when the file does not parse: run_scene reports that as the
/// scene's ERROR.
std::optional<std::string> declared_name(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    const Json j = Json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object() || !j.contains("name") || !j["name"].is_string())
        return std::nullopt;
    return j["name"].get<std::string>();
}

/// What would make a run pass without checking what it was asked to: no
/// scene at all, a shard count that leaves shards with nothing to run, two
/// scenes writing one output folder. Each is bad input, refused before
/// anything runs (the whole suite is checked, so every shard refuses alike).
void check_suite(const std::vector<Item>& items, const ValidateOptions& o) {
    const std::size_t scenes = std::size_t(
        std::count_if(items.begin(), items.end(), [](const Item& i) { return i.kind == "scene"; }));
    if (scenes == 0)  // scenes_in refuses an empty folder: a guard
        throw Error("expected at least one scene to validate, found none");
    if (std::size_t(o.shard.count) > items.size())
        throw Error(fmt::format(
            "--shard {}/{}: expected N <= {} (the suite's items), got N = {}: shards {} "
            "to {} would run nothing",
            o.shard.index, o.shard.count, items.size(), o.shard.count, items.size() + 1,
            o.shard.count));
    std::map<std::string, fs::path> owner;
    for (const Item& i : items) {
        if (i.kind != "scene") continue;
        const std::optional<std::string> name = declared_name(i.file);
        if (!name) continue;
        const auto [it, fresh] = owner.emplace(*name, i.file);
        if (!fresh)
            throw Error(
                fmt::format("{} and {}: expected every scene to have its own name, found \"{}\" in "
                            "both (they would write the same folder, scenes/{}/)",
                            it->second.string(), i.file.string(), *name, *name));
    }
}

/// The names an item answers to: a scene's `name` and its file's stem.
std::vector<std::string> names_of(const Item& i) {
    std::vector<std::string> names = {i.name};
    if (i.kind == "scene")
        if (const std::optional<std::string> n = declared_name(i.file); n && *n != i.name)
            names.push_back(*n);
    return names;
}

/// The items -k and --last-failed select, in order; refused when none is left,
/// or when a shard count would leave shards without an item.
std::vector<Item> selected_items(std::vector<Item> items, const ValidateOptions& o) {
    if (o.select.empty() && !o.only_names) return items;
    std::vector<std::regex> patterns;
    for (const std::string& k : o.select) try {
            patterns.emplace_back(k, std::regex::ECMAScript);
        } catch (const std::regex_error& e) {
            throw Error(fmt::format("-k '{}': expected a regular expression: {}", k, e.what()));
        }
    std::set<std::string> only;
    if (o.only_names) only.insert(o.only_names->begin(), o.only_names->end());
    std::vector<Item> out;
    const std::size_t total = items.size();
    for (Item& i : items) {
        const std::vector<std::string> names = names_of(i);
        const bool matched =
            patterns.empty() || std::any_of(names.begin(), names.end(), [&](const std::string& n) {
                return std::any_of(patterns.begin(), patterns.end(),
                                   [&](const std::regex& p) { return std::regex_search(n, p); });
            });
        const bool listed =
            !o.only_names ||
            std::any_of(names.begin(), names.end(), [&](const auto& n) { return only.count(n); });
        if (matched && listed) out.push_back(std::move(i));
    }
    if (out.empty())
        throw Error(fmt::format("{}: expected at least one of the suite's {} items, selected none",
                                o.select.empty() ? std::string("--last-failed")
                                                 : "-k " + fmt::format("'{}'", o.select.front()),
                                total));
    if (std::size_t(o.shard.count) > out.size())
        throw Error(fmt::format("--shard {}/{}: expected N <= {} (the items selected), got N = {}",
                                o.shard.index, o.shard.count, out.size(), o.shard.count));
    return out;
}

void probe_renderers(Context& c, const ValidateOptions& o,
                     const std::vector<exporters::FidelityTable>& subject_tables) {
    const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
    const int jobs = o.jobs > 0 ? o.jobs : int(hw);
    ReferenceConfig pov{o.povray, o.timeout_seconds, std::max(1, int(hw) / jobs)};
    // Blender renders every scene of the run in one process that the scene
    // jobs wait on: it gets every core (Cycles gives the same pixels with one
    // thread and two: "blender fact: one and two Cycles threads ...").
    ReferenceConfig bl{o.blender, o.timeout_seconds, int(hw)};
    std::vector<std::unique_ptr<Reference>> refs;
    refs.push_back(make_povray(pov));
    refs.push_back(make_blender(bl));
    refs.push_back(make_gl({{}, o.timeout_seconds, std::max(1, int(hw) / jobs)}));
    // Users' renderers, after the references (their fidelity files read before the run).
    for (std::size_t k = 0; k < o.subjects.size(); ++k)
        refs.push_back(make_command_renderer(
            {o.subjects[k].name, o.subjects[k].command, subject_tables[k], o.timeout_seconds}));
    c.native = std::find(o.renderers.begin(), o.renderers.end(), "native") != o.renderers.end();
    // Each probe starts a process (Blender's alone takes about 0.4 s): side by side.
    std::vector<std::future<ReferenceState>> probes;
    for (auto& r : refs) {
        if (!r->subject() &&
            std::find(o.renderers.begin(), o.renderers.end(), r->name()) == o.renderers.end())
            continue;
        probes.push_back(std::async(std::launch::async, [ref = std::move(r)]() mutable {
            ReferenceState st;
            try {
                st.version = ref->probe();
                st.available = true;
            } catch (const std::exception& e) {
                st.reason = e.what();
            }
            st.ref = std::move(ref);
            return st;
        }));
    }
    for (auto& p : probes) c.references.push_back(p.get());
}

/// The users' renderers checked before anything runs: each name, unique, a
/// command that splits (reference/command.h), and each fidelity file read.
std::vector<exporters::FidelityTable> check_subjects(const ValidateOptions& o) {
    std::vector<exporters::FidelityTable> tables;
    std::set<std::string> names;
    for (const SubjectRenderer& r : o.subjects) {
        if (const std::string why = subject_name_problem(r.name); !why.empty())
            throw Error(fmt::format("--renderer {}={}: {}", r.name, r.command, why));
        if (!names.insert(r.name).second)
            throw Error(
                fmt::format("--renderer {}=...: the name '{}' is given twice; expected "
                            "each renderer's name once",
                            r.name, r.name));
        try {
            reference::parse_render_command(r.command);
        } catch (const Error& e) {
            throw Error(fmt::format("--renderer {}={}: {}", r.name, r.command, e.what()));
        }
        tables.push_back(r.fidelity.empty() ? exporters::FidelityTable{r.name, {}}
                                            : read_subject_fidelity(r.fidelity, r.name));
    }
    return tables;
}

const char* const kRequired =
    " (required: every comparison with it is an ERROR; --allow-missing skips it)";

/// A scene record's "P passed, F failed, E errors, S skipped" with `moved`
/// skips counted as errors; another wording keeps its text and says so.
std::string moved_to_errors(const std::string& reason, int moved) {
    int p = 0, f = 0, e = 0, k = 0;
    if (std::sscanf(reason.c_str(), "%d passed, %d failed, %d errors, %d skipped", &p, &f, &e,
                    &k) == 4 &&
        reason == fmt::format("{} passed, {} failed, {} errors, {} skipped", p, f, e, k) &&
        k >= moved)
        return fmt::format("{} passed, {} failed, {} errors, {} skipped", p, f, e + moved,
                           k - moved);
    return fmt::format("{}; {} skipped comparisons are errors: a required renderer is missing",
                       reason, moved);
}

/// scene_job records a comparison with a renderer that cannot be used as
/// SKIPPED. The run asked for every renderer in --renderers, so unless
/// --allow-missing such a comparison is an ERROR with the same reason, and so
/// is its scene (ERROR is the worst verdict: the scene's own rule still
/// holds). A chart that lacks the renderer's point is an ERROR too.
void require_renderers(const Context& c, std::vector<ItemRecord>& records) {
    for (const ReferenceState& r : c.references) {
        if (r.available) continue;
        const std::string name = r.ref->name();
        for (ItemRecord& rec : records) {
            int gating = 0, changed = 0;
            for (ComparisonRecord& cmp : rec.comparisons) {
                if (cmp.verdict != Verdict::skipped) continue;
                if (cmp.a != name && cmp.b != name) continue;
                cmp.verdict = Verdict::error;
                cmp.reason += kRequired;
                gating += cmp.gating, ++changed;
            }
            for (RenderRecord& x : rec.renders)
                if (x.renderer == name && x.status == RenderStatus::skipped) {
                    x.status = RenderStatus::error;
                    x.reason = x.reason.value_or("") + kRequired;
                    ++changed;
                }
            // A chart's reference points that could not be made (chart.cpp).
            if (rec.document.contains("reference_status"))
                for (Json& x : rec.document["reference_status"])
                    if (x.value("renderer", "") == name && x.value("status", "") == "skipped") {
                        x["status"] = "error";
                        x["reason"] = x.value("reason", "") + kRequired;
                        ++changed;
                    }
            if (!changed) continue;
            rec.verdict = Verdict::error;
            rec.reason = gating ? moved_to_errors(rec.reason, gating)
                                : fmt::format("{} not available: {}{}; {}", r.ref->label(),
                                              r.reason, kRequired, rec.reason);
        }
    }
}

/// A chart's or an atlas regime's record (its own document) as an item.
ItemRecord study_item(const Json& document, const Item& item) {
    ItemRecord rec;
    rec.kind = item.kind;
    rec.name = document.value("name", item.name);
    rec.verdict = verdict_from_string(document.value("verdict", "ERROR"));
    rec.reason = document.value("reason", "");
    rec.document = document;
    return rec;
}

/// An ERROR anywhere in a record (the item, a render, a comparison, a
/// chart's reference point): it may be transient, so the record is not stored.
bool has_error(const ItemRecord& r) {
    if (r.verdict == Verdict::error) return true;
    for (const RenderRecord& x : r.renders)
        if (x.status == RenderStatus::error) return true;
    for (const ComparisonRecord& x : r.comparisons)
        if (x.verdict == Verdict::error) return true;
    if (r.document.is_object() && r.document.contains("reference_status"))
        for (const Json& x : r.document["reference_status"])
            if (x.value("status", "") == "error") return true;
    return false;
}

/// The item store's part of a run: each item's key, and which items were reused.
struct ItemReuse {
    ItemStore store;
    std::vector<std::optional<ItemKey>> keys;
    std::vector<bool> reused;
};

/// Looks every item up in the item store (on `jobs` threads: a lookup hashes
/// the item's inputs, verifies its stored files and the reference entries it
/// was made from, and copies its files into OUT); a hit fills its record.
ItemReuse reuse_items(Context& c, const fs::path& cache_root,
                      const std::vector<std::pair<std::size_t, const Item*>>& mine,
                      std::vector<ItemRecord>& records, int jobs, std::atomic<std::size_t>& done) {
    const ValidateOptions& o = c.options;
    ItemReuse r{ItemStore(cache_root / "items",
                          o.use_cache && o.reuse && o.subjects.empty() && !o.native_render),
                std::vector<std::optional<ItemKey>>(mine.size()), std::vector<bool>(mine.size())};
    if (!r.store.enabled()) return r;
    Json fingerprint;
    try {
        fingerprint = run_fingerprint(o, c.references);
    } catch (const std::exception& e) {
        c.warn(fmt::format("item store: off for this run: {}", e.what()));
        r.store = ItemStore(cache_root / "items", false);
        return r;
    }
    std::atomic<std::size_t> next{0};
    auto lookup = [&] {
        for (std::size_t k; (k = next++) < mine.size();) {
            const Item& item = *mine[k].second;
            r.keys[k] = item_key(fingerprint, item, o);
            if (!r.keys[k]) continue;
            ItemLookup found = r.store.find(*r.keys[k], o.out, c.cache.root());
            if (found.state.rfind("corrupted", 0) == 0)
                c.warn(fmt::format("item store: {} {}: {}", item.kind, item.name, found.state));
            if (!found.record) continue;
            for (const std::string& w : found.warnings) c.warn(w);
            ItemRecord& rec = records[k];
            rec = std::move(*found.record);
            rec.kind = item.kind;
            rec.suite_index = mine[k].first;
            r.reused[k] = true;
            const std::string line =
                fmt::format("[{}/{}] {} {}: {} (reused)", ++done, mine.size(), item.kind,
                            rec.name.empty() ? item.name : rec.name, to_string(rec.verdict));
            c.progress(line);
            if (o.finished) {
                std::lock_guard<std::mutex> lock(c.log_mutex);
                o.finished(line);
            }
        }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(jobs, int(mine.size())); ++t) threads.emplace_back(lookup);
    for (auto& t : threads) t.join();
    return r;
}

ItemRecord run_item(Context& c, const Item& item) {
    if (item.kind == "chart") return study_item(run_chart(c, item.name), item);
    if (item.kind == "atlas") return study_item(run_atlas(c, item), item);
    return run_scene(c, item.file);
}

}  // namespace

Json run_validate(const ValidateOptions& o) {
    for (const std::string& r : o.renderers) {
        if (r == "native" || r == "povray" || r == "blender" || r == "gl") continue;
        // A user's renderer runs because --renderer names it; naming it here too is harmless.
        if (std::any_of(o.subjects.begin(), o.subjects.end(),
                        [&](const SubjectRenderer& x) { return x.name == r; }))
            continue;
        throw Error(fmt::format(
            "--renderers: expected native, povray, blender, gl or the NAME of a --renderer, got "
            "'{}'",
            r));
    }
    const std::vector<exporters::FidelityTable> subject_tables = check_subjects(o);
    std::vector<Item> all = suite_items(o);
    check_suite(all, o);
    all = selected_items(std::move(all), o);
    create_output_folder(o.out, "output");
    const fs::path cache_root = o.cache_dir.empty() ? default_cache_dir(o.out) : o.cache_dir;
    Context c(o, ReferenceCache(cache_root, o.use_cache));
    probe_renderers(c, o, subject_tables);

    std::vector<std::pair<std::size_t, const Item*>> mine;
    for (std::size_t i = 0; i < all.size(); ++i)
        if (int(i % std::size_t(o.shard.count)) + 1 == o.shard.index) mine.emplace_back(i, &all[i]);

    const auto t0 = std::chrono::steady_clock::now();
    const int jobs = std::max(1, o.jobs > 0 ? o.jobs : int(std::thread::hardware_concurrency()));
    std::vector<ItemRecord> records(mine.size());
    std::atomic<std::size_t> done{0};
    const ItemReuse reuse = reuse_items(c, cache_root, mine, records, jobs, done);
    std::vector<fs::path> scene_files;
    std::vector<RendererScene> chart_scenes;  // after the scenes': the charts run last
    for (std::size_t k = 0; k < mine.size(); ++k) {
        if (reuse.reused[k]) continue;
        if (mine[k].second->kind == "scene") scene_files.push_back(mine[k].second->file);
        if (mine[k].second->kind == "chart")
            for (RendererScene& x : chart_reference_scenes(c, mine[k].second->name))
                chart_scenes.push_back(std::move(x));
    }
    start_reference_batches(c, scene_files, chart_scenes);
    std::atomic<std::size_t> next{0};
    auto worker = [&] {
        for (std::size_t k; (k = next++) < mine.size();) {
            if (reuse.reused[k]) continue;
            const Item& item = *mine[k].second;
            const auto started = std::chrono::steady_clock::now();
            ItemTrace trace;
            current_item_trace() = &trace;
            try {
                records[k] = run_item(c, item);
            } catch (const std::exception& e) {
                ItemRecord failed;
                failed.name = item.name;
                failed.verdict = Verdict::error;
                failed.reason = e.what();
                if (item.kind != "scene")
                    failed.document = {{"name", item.name},
                                       {"verdict", to_string(Verdict::error)},
                                       {"reason", e.what()},
                                       {"renders", Json::array()},
                                       {"comparisons", Json::array()}};
                records[k] = std::move(failed);
            }
            current_item_trace() = nullptr;
            records[k].kind = item.kind;
            records[k].suite_index = mine[k].first;
            if (reuse.keys[k] && trace.reusable && !has_error(records[k])) try {
                    reuse.store.store(*reuse.keys[k], records[k], trace, o.out,
                                      item_folder(records[k]));
                } catch (const std::exception& e) {
                    c.warn(
                        fmt::format("item store: could not store {} {}: {} (the next run "
                                    "runs it again)",
                                    item.kind, item.name, e.what()));
                }
            // Named as the report names it: the scene's own name, not its file's.
            const std::string& name = records[k].name.empty() ? item.name : records[k].name;
            const double seconds =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
            c.progress(fmt::format("[{}/{}] {} {}: {}", ++done, mine.size(), item.kind, name,
                                   to_string(records[k].verdict)));
            if (o.finished) {
                std::lock_guard<std::mutex> lock(c.log_mutex);
                o.finished(fmt::format("[{}/{}] {} {}: {} ({:.1f} s)", done.load(), mine.size(),
                                       item.kind, name, to_string(records[k].verdict), seconds));
            }
        }
    };
    std::vector<std::thread> threads;
    for (int t = 0; t < std::min<int>(jobs, int(mine.size())); ++t) threads.emplace_back(worker);
    for (auto& t : threads) t.join();
    join_reference_batches(c);
    if (!o.allow_missing) require_renderers(c, records);

    Results results;
    if (c.native) {
        RendererRecord native{"native", {}, RendererStatus::available, {}, {}, {}, {}, 0.0, {}};
        for (const ItemRecord& rec : records)
            for (const RenderRecord& x :
                 rec.reused_from ? std::vector<RenderRecord>{} : rec.renders)
                if (x.renderer == "native") *native.seconds += x.seconds.value_or(0);
        results.renderers.push_back(std::move(native));
    }
    for (const auto& r : c.references) {
        RendererRecord j;
        j.name = r.ref->name();
        j.label = r.ref->label();
        j.status = r.available       ? RendererStatus::available
                   : o.allow_missing ? RendererStatus::skipped
                                     : RendererStatus::missing;
        j.required = !o.allow_missing;
        if (r.available) {
            j.version = r.version;
            if (!r.ref->subject()) j.exporter_version = r.ref->exporter_version();
            const RendererTime spent = c.renderer_time[j.name];
            j.seconds = spent.seconds, j.processes = spent.processes;
        } else
            j.reason = r.reason + (o.allow_missing ? " (--allow-missing: skipped)" : kRequired);
        results.renderers.push_back(std::move(j));
    }
    results.run.shard = fmt::format("{}/{}", o.shard.index, o.shard.count);
    results.run.jobs = jobs;
    results.run.cache = o.use_cache ? cache_root.string() : "off";
    results.run.seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    results.run.warnings = c.warnings;
    if (reuse.store.enabled())
        results.run.reused =
            std::size_t(std::count(reuse.reused.begin(), reuse.reused.end(), true));
    results.suite_size = all.size();
    for (ItemRecord& r : records)
        (r.kind == "chart"   ? results.charts
         : r.kind == "atlas" ? results.atlas
                             : results.scenes)
            .push_back(std::move(r));
    write_reports(results, o.out, o.junit);
    return to_json(results);
}

std::vector<std::string> list_items(const ValidateOptions& o) {
    std::vector<Item> all = suite_items(o);
    check_suite(all, o);
    all = selected_items(std::move(all), o);
    std::vector<std::string> out;
    for (std::size_t i = 0; i < all.size(); ++i) {
        if (int(i % std::size_t(o.shard.count)) + 1 != o.shard.index) continue;
        const std::vector<std::string> names = names_of(all[i]);
        out.push_back(all[i].kind == "scene"
                          ? fmt::format("scene {} ({})", names.back(), all[i].file.string())
                          : fmt::format("{} {}", all[i].kind, all[i].name));
    }
    return out;
}

std::vector<std::string> failed_items(const Json& results) {
    const Results r = results_from_json(results);
    std::vector<std::string> out;
    for (const auto* items : {&r.scenes, &r.charts, &r.atlas})
        for (const ItemRecord& item : *items)
            if (is_problem(item.verdict)) out.push_back(item.name);
    return out;
}

int exit_code(const Json& results) {
    return exit_code(results_from_json(results));
}

Json without_run_details(Json j) {
    static const std::vector<std::string> drop = {
        "seconds",       "render_seconds", "cache",    "run",       "created_unix",
        "trace_seconds", "pareto",         "warnings", "processes", "reused_from"};
    if (j.is_object()) {
        for (const std::string& k : drop) j.erase(k);
        // compare's own timing and the chart's measured times
        for (auto& [k, v] : j.items()) v = without_run_details(v);
        if (j.contains("time")) j.erase("time");
    } else if (j.is_array()) {
        for (auto& v : j) v = without_run_details(v);
    }
    return j;
}

}  // namespace shadecheck::validate
