#include "validate/cache.h"

#include <fmt/format.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <sstream>

#include "compare/sha256.h"
#include "scene/error.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "shadecheck-cache/1";

Json key_json(const CacheKeyInputs& k) {
    return Json{{"renderer", k.renderer},
                {"renderer_version", k.renderer_version},
                {"exporter_version", k.exporter_version},
                {"settings", k.settings},
                {"scene", k.scene},
                {"content_sha256", k.content_sha256}};
}

std::string read_text(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    if (!in) throw Error(file.string() + ": cannot read");
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Throws Error with the reason the entry cannot be trusted.
ReferenceRender verified(const fs::path& dir, const CacheKeyInputs& inputs) {
    const fs::path prov_file = dir / "provenance.json";
    Json prov;
    try {
        prov = Json::parse(read_text(prov_file));
    } catch (const std::exception& e) {
        throw Error(fmt::format("provenance.json unreadable: {}", e.what()));
    }
    if (prov.value("format", "") != kFormat)
        throw Error(fmt::format("provenance format is not {}", kFormat));
    const std::string key = cache_key(inputs);
    if (prov.value("key", "") != key) throw Error("provenance key differs from the entry's key");
    if (prov.value("inputs", Json()) != key_json(inputs))
        throw Error("provenance inputs differ from the requested ones");
    ReferenceRender r;
    for (const auto& [name, digest] : prov.at("files").items()) {
        const fs::path f = dir / name;
        std::error_code ec;
        if (!fs::exists(f, ec)) throw Error(name + " is missing");
        if (compare::sha256_file(f) != digest.get<std::string>())
            throw Error(name + " does not match its SHA-256 in provenance.json");
    }
    r.image = reference::read_linear_rgb(dir / "image.exr");
    for (const auto& t : prov.at("terms"))
        r.terms.push_back({t.at("name").get<std::string>(),
                           reference::read_linear_rgb(dir / t.at("file").get<std::string>())});
    r.fidelity = exporters::fidelity_from_json(prov.at("fidelity").dump(), prov_file.string());
    r.version = prov.at("inputs").at("renderer_version").get<std::string>();
    r.seconds = prov.at("seconds").get<double>();
    r.render_seconds = prov.at("render_seconds").get<double>();
    return r;
}

std::string unique_suffix() {
    static std::atomic<int> counter{0};
    return fmt::format(".tmp-{}-{}", ::getpid(), counter++);
}

}  // namespace

std::string cache_key(const CacheKeyInputs& inputs) {
    return compare::sha256_bytes(key_json(inputs).dump());
}

ReferenceCache::ReferenceCache(fs::path root, bool enabled)
    : m_root(std::move(root)), m_enabled(enabled) {}

fs::path ReferenceCache::entry(const CacheKeyInputs& inputs) const {
    return m_root / inputs.renderer / cache_key(inputs);
}

CacheLookup ReferenceCache::find(const CacheKeyInputs& inputs) const {
    if (!m_enabled) return {std::nullopt, "off"};
    const fs::path dir = entry(inputs);
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) return {std::nullopt, "miss"};
    try {
        return {verified(dir, inputs), "hit"};
    } catch (const std::exception& e) {
        fs::remove_all(dir, ec);
        return {std::nullopt, std::string("corrupted: ") + e.what() + " (entry removed, rendered again)"};
    }
}

void ReferenceCache::store(const CacheKeyInputs& inputs, const ReferenceRender& r) const {
    if (!m_enabled) return;
    const fs::path dir = entry(inputs);
    const fs::path tmp = fs::path(dir.string() + unique_suffix());
    std::error_code ec;
    fs::create_directories(tmp, ec);
    if (ec) throw Error(fmt::format("{}: cannot create cache folder: {}", tmp.string(), ec.message()));
    try {
        Json files = Json::object(), terms = Json::array();
        const reference::Metadata meta = {{"shadecheck:renderer", inputs.renderer},
                                          {"shadecheck:renderer_version", r.version},
                                          {"shadecheck:scene", inputs.scene}};
        reference::write_linear_exr(r.image, tmp / "image.exr", meta);
        files["image.exr"] = compare::sha256_file(tmp / "image.exr");
        for (std::size_t i = 0; i < r.terms.size(); ++i) {
            const std::string name = fmt::format("term-{}.exr", i);
            reference::write_linear_exr(r.terms[i].image, tmp / name, meta);
            files[name] = compare::sha256_file(tmp / name);
            terms.push_back({{"name", r.terms[i].name}, {"file", name}});
        }
        const auto now = std::chrono::system_clock::now().time_since_epoch();
        const Json prov = {
            {"format", kFormat},
            {"key", cache_key(inputs)},
            {"inputs", key_json(inputs)},
            {"created_unix", std::chrono::duration_cast<std::chrono::seconds>(now).count()},
            {"seconds", r.seconds},
            {"render_seconds", r.render_seconds},
            {"width", r.image.width},
            {"height", r.image.height},
            {"terms", terms},
            {"files", files},
            {"fidelity", Json::parse(exporters::to_json(r.fidelity, inputs.scene))}};
        std::ofstream(tmp / "provenance.json") << prov.dump(2) << "\n";
        fs::remove_all(dir, ec);
        fs::rename(tmp, dir, ec);
        if (ec) throw Error(fmt::format("{}: cannot rename into place: {}", dir.string(), ec.message()));
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace shadecheck::validate
