// The item store (item_store.h): a suite item's record reused when nothing it
// depends on has changed by a byte.
#include "validate/item_store.h"

#include <fmt/format.h>
#include <sys/stat.h>
#include <tbb/parallel_for.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "compare/sha256.h"
#include "reference/gl.h"
#include "reference/process.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/read_file.h"
#include "validate/cache.h"
#include "validate/files.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "shadecheck-item/1";
constexpr std::uintmax_t kMaxEntryBytes = 64u << 20;  // entry.json: one item's record
constexpr std::uintmax_t kMaxStoredFile = std::uintmax_t(1) << 30;

/// Path, size and modification time of a file, "" when it cannot be read.
std::string file_identity(const std::string& path) {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) return "";
    return fmt::format("{} {} {}.{:09d}", path, st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec);
}

/// Every shared object mapped executable into this process, by path, size
/// and modification time (the executable itself is hashed by its bytes).
Json mapped_objects() {
    // TBB loads libtbbmalloc and libirml on its first parallel algorithm: run
    // one first, so that the list is the same whether or not this process has
    // already rendered (a library that runs validate twice, as the tests do).
    tbb::parallel_for(0, 2, [](int) {});
    std::ifstream maps("/proc/self/maps");
    std::vector<std::string> seen;
    for (std::string line; std::getline(maps, line);) {
        std::istringstream in(line);
        std::string range, perms, offset, dev, inode, path;
        in >> range >> perms >> offset >> dev >> inode;
        std::getline(in >> std::ws, path);
        if (perms.size() < 3 || perms[2] != 'x' || path.empty() || path[0] != '/') continue;
        if (std::find(seen.begin(), seen.end(), path) == seen.end()) seen.push_back(path);
    }
    // Sorted: the order in the map is the load addresses', which vary between runs.
    std::sort(seen.begin(), seen.end());
    std::error_code ec;
    const fs::path self = fs::read_symlink("/proc/self/exe", ec);
    Json out = Json::array();
    for (const std::string& p : seen)
        if (p != self.string()) out.push_back(file_identity(p));  // hashed by its bytes
    return out;
}

/// SHA-256 of every regular file under `dir`, by path relative to it (sorted).
Json tree_digest(const fs::path& dir) {
    std::map<std::string, std::string> files;
    std::error_code ec;
    for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::end(it);
         it.increment(ec))
        if (it->symlink_status(ec).type() == fs::file_type::regular)
            files[fs::relative(it->path(), dir).string()] = compare::sha256_file(it->path());
    if (ec) throw Error(ErrorKind::io, fmt::format("{}: {}", dir.string(), ec.message()));
    Json out = Json::object();
    for (const auto& [k, v] : files) out[k] = v;
    return out;
}

/// The files a scene file reads: itself, each object's "file" (an OBJ,
/// relative to the scene's folder) and every .mtl file beside an OBJ (its
/// mtllib may name any of them). A scene that does not parse has no inputs
/// here: it is an ERROR, never stored.
std::optional<Json> scene_inputs(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    const Json j = Json::parse(in, nullptr, false);
    if (j.is_discarded() || !j.is_object()) return std::nullopt;
    std::set<fs::path> files = {file};
    if (j.contains("objects") && j["objects"].is_array())
        for (const Json& o : j["objects"])
            if (o.is_object() && o.contains("file") && o["file"].is_string()) {
                const fs::path obj = (file.parent_path() / o["file"].get<std::string>());
                files.insert(obj.lexically_normal());
                std::error_code ec;
                for (const auto& e : fs::directory_iterator(obj.parent_path(), ec))
                    if (e.path().extension() == ".mtl") files.insert(e.path().lexically_normal());
            }
    Json out = Json::object();
    for (const fs::path& f : files) out[f.string()] = compare::sha256_file(f);
    return out;
}

/// A fresh folder name beside `target` for a temporary or a retired entry.
fs::path beside(const fs::path& target, const char* what) {
    static std::atomic<unsigned> counter{0};
    return target.parent_path() /
           fmt::format(".{}.{}-{}-{}", target.filename().string(), what, ::getpid(), counter++);
}

}  // namespace

std::string item_folder(const ItemRecord& record) {
    if (record.kind == "scene") return "scenes/" + record.name;
    if (record.kind == "atlas") return "atlas/" + record.name;
    return "";
}

Json run_fingerprint(const ValidateOptions& o, const std::vector<ReferenceState>& refs) {
    Json j;
    j["format"] = kFormat;
    j["executable"] = compare::sha256_file("/proc/self/exe");
    j["mapped"] = mapped_objects();
    // The watchdog starts every renderer and decides its timeout, limits and
    // exit status.
    try {
        j["watchdog"] = compare::sha256_file(reference::locate_watchdog());
    } catch (const std::exception&) {
        j["watchdog"] = "none";  // every renderer run reports it
    }
    if (std::find(o.renderers.begin(), o.renderers.end(), "gl") != o.renderers.end()) try {
            j["gl_worker"] = compare::sha256_file(reference::locate_gl_worker({}));
        } catch (const std::exception&) {
            j["gl_worker"] = "none";  // GL's probe reports it; its state is below
        }
    j["renderers"] = o.renderers;
    j["allow_missing"] = o.allow_missing;
    j["timeout_seconds"] = o.timeout_seconds;
    j["time_limit"] = o.time_limit ? Json(*o.time_limit) : Json();
    j["max_height"] = o.max_height;
    j["keep_exr"] = o.keep_exr;
    j["chart_height"] = o.chart_height;
    j["povray"] = o.povray.string();
    j["blender"] = o.blender.string();
    j["limits"] = {o.limits.max_image_side,  o.limits.max_file_bytes,   o.limits.max_triangles,
                   o.limits.max_json_values, o.limits.max_memory_bytes, o.limits.max_light_pixels};
    Json states = Json::array();
    for (const ReferenceState& r : refs)
        states.push_back({r.ref->name(), r.available, r.version, r.reason,
                          r.available && !r.ref->subject() ? r.ref->exporter_version() : 0});
    j["references"] = states;
    return j;
}

std::optional<ItemKey> item_key(const Json& fingerprint, const Item& item,
                                const ValidateOptions& o) {
    Json j = fingerprint;
    j["item"] = {item.kind, item.name, item.file.string()};
    try {
        if (item.kind == "scene") {
            std::optional<Json> inputs = scene_inputs(item.file);
            if (!inputs) return std::nullopt;
            j["inputs"] = std::move(*inputs);
        } else {
            j["inputs"] = {tree_digest(o.scenes_dir),
                           tree_digest(o.atlas_dir.empty() ? o.scenes_dir / "atlas" : o.atlas_dir)};
        }
    } catch (const std::exception&) {
        return std::nullopt;  // an unreadable input: the item reports it when it runs
    }
    Json slot = fingerprint;
    for (const char* k : {"executable", "mapped", "watchdog", "gl_worker", "references"})
        slot.erase(k);
    slot["item"] = j["item"];
    return ItemKey{compare::sha256_bytes(j.dump()),
                   compare::sha256_bytes(slot.dump()).substr(0, 32)};
}

ItemStore::ItemStore(fs::path root, bool enabled) : m_root(std::move(root)), m_enabled(enabled) {}

ItemLookup ItemStore::find(const ItemKey& key, const fs::path& out,
                           const fs::path& reference_root) const {
    if (!m_enabled) return {std::nullopt, {}, "off"};
    const fs::path dir = m_root / key.slot;
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(dir, ec);
    if (!fs::exists(st)) return {std::nullopt, {}, "miss"};
    ItemLookup found;
    try {
        if (!fs::is_directory(st)) throw Error("the entry is not a folder");
        const Json e = Json::parse(read_regular_file(dir / "entry.json", "item store entry",
                                                     kMaxEntryBytes, {}, Links::refuse));
        if (e.value("format", "") != kFormat) throw Error(fmt::format("format is not {}", kFormat));
        // Another key in the slot: an older build or changed inputs. Not an error.
        if (e.value("key", "") != key.key) return {std::nullopt, {}, "miss"};
        for (const Json& r : e.at("references")) {
            const fs::path entry = reference_root / r.at(0).get<std::string>();
            std::string digest;
            try {
                digest = verified_provenance_digest(entry);
            } catch (const std::exception&) {
                digest.clear();
            }
            // The reference it was made from is gone or another render now.
            if (digest != r.at(1).get<std::string>()) return {std::nullopt, {}, "miss"};
        }
        const std::string rel = e.at("folder").get<std::string>();
        std::map<std::string, std::string> bytes;  // verified before anything is copied
        for (const auto& [name, digest] : e.at("files").items()) {
            const fs::path p = fs::path(name).lexically_normal();
            if (p.is_absolute() || p.empty() || *p.begin() == "..")
                throw Error(fmt::format("entry.json lists the file '{}'", name));
            std::string b = read_regular_file(dir / "files" / p, "stored item file", kMaxStoredFile,
                                              {}, Links::refuse);
            if (compare::sha256_bytes(b) != digest.get<std::string>())
                throw Error(fmt::format("files/{} does not match its SHA-256", name));
            bytes[p.string()] = std::move(b);
        }
        ItemRecord record = item_from_json(e.at("record"));
        if (!rel.empty()) {
            create_output_folder(out / rel, "item");
            for (const auto& [name, b] : bytes) {
                fs::create_directories((out / rel / name).parent_path());
                write_text_atomically(out / rel / name, b);
            }
        }
        record.reused_from = e.at("created_unix").get<std::int64_t>();
        found.record = std::move(record);
        found.warnings = e.at("warnings").get<std::vector<std::string>>();
        found.state = "hit";
        return found;
    } catch (const std::exception& ex) {
        fs::remove_all(dir, ec);
        return {std::nullopt,
                {},
                fmt::format("corrupted: {} (entry removed, item run again)",
                            escape_control_bytes(ex.what()))};
    }
}

void ItemStore::store(const ItemKey& key, const ItemRecord& record, const ItemTrace& trace,
                      const fs::path& out, const std::string& rel_dir) const {
    if (!m_enabled) return;
    fs::create_directories(m_root);
    const fs::path target = m_root / key.slot, tmp = beside(target, "tmp");
    try {
        fs::create_directories(tmp / "files");
        Json files = Json::object();
        if (!rel_dir.empty() && fs::is_directory(out / rel_dir)) {
            std::vector<std::string> skipped;
            copy_tree(out / rel_dir, tmp / "files", skipped, "item store");
            if (!skipped.empty()) throw Error(skipped.front());
            for (auto it = fs::recursive_directory_iterator(tmp / "files"); it != fs::end(it); ++it)
                if (it->is_regular_file())
                    files[fs::relative(it->path(), tmp / "files").string()] =
                        compare::sha256_file(it->path());
        }
        Json refs = Json::array();
        for (const auto& [entry, digest] : trace.references) refs.push_back({entry, digest});
        ItemRecord plain = record;
        plain.reused_from.reset();
        const Json e = {{"format", kFormat},
                        {"key", key.key},
                        {"created_unix", std::chrono::duration_cast<std::chrono::seconds>(
                                             std::chrono::system_clock::now().time_since_epoch())
                                             .count()},
                        {"folder", rel_dir},
                        {"files", files},
                        {"references", refs},
                        {"warnings", trace.warnings},
                        {"record", to_json(plain)}};
        write_text_atomically(tmp / "entry.json", e.dump());
        // Swap it in: the old entry is renamed away first (a folder cannot be
        // renamed over a non-empty one), then removed.
        std::error_code ec;
        const fs::path old = beside(target, "old");
        if (fs::exists(fs::symlink_status(target, ec))) fs::rename(target, old);
        fs::rename(tmp, target);
        fs::remove_all(old, ec);
    } catch (...) {
        std::error_code ec;
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace shadecheck::validate
