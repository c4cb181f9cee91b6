#include "validate/cache.h"

#include <fmt/format.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <limits>

#include "compare/sha256.h"
#include "reference/runner_identity.h"
#include "scene/error.h"
#include "util/atomic_write.h"
#include "util/escape.h"
#include "util/read_file.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

namespace {

constexpr const char* kFormat = "shadecheck-cache/1";

constexpr std::size_t kMaxProvenanceBytes = 4u << 20;

Json key_json(const CacheKeyInputs& k, const std::string& runner) {
    return Json{{"renderer", k.renderer},
                {"renderer_version", k.renderer_version},
                {"exporter_version", k.exporter_version},
                {"settings", k.settings},
                {"scene", k.scene},
                {"content_sha256", k.content_sha256},
                {"runner_sha256", compare::sha256_bytes(runner)}};
}

/// A file name the entry itself lists: a plain name inside the entry's folder.
void require_plain_name(const std::string& name) {
    if (name.empty() || name == "." || name == ".." ||
        name.find_first_of(std::string("/\\\0", 3)) != std::string::npos)
        throw Error(
            fmt::format("provenance.json names the file '{}'; expected a plain file name "
                        "in the entry's folder",
                        escape_control_bytes(name)));
}

/// The image stored as `name`: read once (a regular file, bounded), checked
/// against its SHA-256, decoded from those same bytes.
reference::LinearImage verified_image(const fs::path& dir, const std::string& name,
                                      const Json& files, const reference::ImageExpectation& size) {
    require_plain_name(name);
    if (!files.contains(name)) throw Error(name + " is not listed in provenance.json's files");
    const std::string bytes = read_regular_file(
        dir / name, "cached image", reference::max_image_file_bytes(size), {}, Links::refuse);
    if (compare::sha256_bytes(bytes) != files.at(name).get<std::string>())
        throw Error(name + " does not match its SHA-256 in provenance.json");
    reference::LinearImage img = reference::decode_linear_rgb(bytes, dir / name, size);
    reference::check_pixels(img, 0, std::numeric_limits<float>::max(), (dir / name).string());
    return img;
}

/// An entry's provenance.json as bytes (a regular file, bounded).
std::string provenance_text(const fs::path& dir) {
    return read_regular_file(dir / "provenance.json", "cache entry's provenance.json",
                             kMaxProvenanceBytes, {}, Links::refuse);
}

/// The provenance parsed. Throws Error when it is unreadable.
Json parsed_provenance(const fs::path& dir, std::string* text = nullptr) {
    try {
        std::string bytes = provenance_text(dir);
        Json prov = Json::parse(bytes);
        if (text) *text = std::move(bytes);
        return prov;
    } catch (const std::exception& e) {
        throw Error(fmt::format("provenance.json unreadable: {}", escape_control_bytes(e.what())));
    }
}

/// The image size the provenance states, checked against the limits.
reference::ImageExpectation stated_size(const Json& prov) {
    const int width = prov.at("width").get<int>(), height = prov.at("height").get<int>();
    const int side = reference::ImageExpectation::kMaxSide;
    if (width < 1 || height < 1 || width > side || height > side)
        throw Error(
            fmt::format("provenance.json states a {}x{} image; expected 1 to {} pixels a side",
                        width, height, side));
    return {width, height};
}

/// Throws Error with the reason the entry cannot be trusted.
ReferenceRender verified(const fs::path& dir, const CacheKeyInputs& inputs,
                         const std::string& runner) {
    const fs::path prov_file = dir / "provenance.json";
    const Json prov = parsed_provenance(dir);
    if (prov.value("format", "") != kFormat)
        throw Error(fmt::format("provenance format is not {}", kFormat));
    const std::string key = cache_key(inputs, runner);
    if (prov.value("key", "") != key) throw Error("provenance key differs from the entry's key");
    if (prov.value("inputs", Json()) != key_json(inputs, runner))
        throw Error("provenance inputs differ from the requested ones");
    const reference::ImageExpectation size = stated_size(prov);
    const Json& files = prov.at("files");
    for (const auto& [name, digest] : files.items()) {
        require_plain_name(name);
        std::error_code ec;
        if (!fs::exists(fs::symlink_status(dir / name, ec))) throw Error(name + " is missing");
    }
    ReferenceRender r;
    r.image = verified_image(dir, "image.exr", files, size);
    for (const auto& t : prov.at("terms"))
        r.terms.push_back({t.at("name").get<std::string>(),
                           verified_image(dir, t.at("file").get<std::string>(), files, size)});
    r.fidelity = exporters::fidelity_from_json(prov.at("fidelity").dump(), prov_file.string());
    r.version = prov.at("inputs").at("renderer_version").get<std::string>();
    r.seconds = prov.at("seconds").get<double>();
    r.render_seconds = prov.at("render_seconds").get<double>();
    return r;
}

}  // namespace

std::string provenance_digest(const fs::path& entry) {
    return compare::sha256_bytes(provenance_text(entry));
}

std::string verified_provenance_digest(const fs::path& entry) {
    std::string text;
    const Json prov = parsed_provenance(entry, &text);
    const std::size_t limit = reference::max_image_file_bytes(stated_size(prov));
    for (const auto& [name, digest] : prov.at("files").items()) {
        require_plain_name(name);
        const std::string bytes =
            read_regular_file(entry / name, "cached image", limit, {}, Links::refuse);
        if (compare::sha256_bytes(bytes) != digest.get<std::string>())
            throw Error(name + " does not match its SHA-256 in provenance.json");
    }
    return compare::sha256_bytes(text);
}

std::string cache_key(const CacheKeyInputs& inputs, const std::string& runner) {
    return compare::sha256_bytes(key_json(inputs, runner).dump());
}

std::string cache_key(const CacheKeyInputs& inputs) {
    return cache_key(inputs, reference::runner_identity(inputs.renderer));
}

ReferenceCache::ReferenceCache(fs::path root, bool enabled, RunnerIdentity runner)
    : m_root(std::move(root)), m_enabled(enabled), m_runner(std::move(runner)) {}

std::string ReferenceCache::key_of(const CacheKeyInputs& inputs) const {
    return cache_key(inputs, m_runner(inputs.renderer));
}

fs::path ReferenceCache::entry(const CacheKeyInputs& inputs) const {
    return m_root / inputs.renderer / key_of(inputs);
}

CacheLookup ReferenceCache::find(const CacheKeyInputs& inputs) const {
    if (!m_enabled) return {std::nullopt, "off"};
    const fs::path dir = entry(inputs);
    std::error_code ec;
    const fs::file_status st = fs::symlink_status(dir, ec);
    if (!fs::exists(st)) return {std::nullopt, "miss"};
    if (!fs::is_directory(st)) {
        fs::remove(dir, ec);  // a link or file where an entry belongs: never followed
        return {std::nullopt, "corrupted: the entry is not a folder (removed, rendered again)"};
    }
    try {
        return {verified(dir, inputs, m_runner(inputs.renderer)), "hit"};
    } catch (const std::exception& e) {
        fs::remove_all(dir, ec);
        return {std::nullopt,
                std::string("corrupted: ") + e.what() + " (entry removed, rendered again)"};
    }
}

void ReferenceCache::store(const CacheKeyInputs& inputs, const ReferenceRender& r) const {
    if (!m_enabled) return;
    const fs::path dir = entry(inputs);
    // Built under the project's one temporary-name scheme, then renamed into place.
    const fs::path tmp = temporary_beside(dir);
    std::error_code ec;
    fs::create_directories(tmp, ec);
    if (ec)
        throw Error(fmt::format("{}: cannot create cache folder: {}", tmp.string(), ec.message()));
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
            {"key", key_of(inputs)},
            {"inputs", key_json(inputs, m_runner(inputs.renderer))},
            {"created_unix", std::chrono::duration_cast<std::chrono::seconds>(now).count()},
            {"seconds", r.seconds},
            {"render_seconds", r.render_seconds},
            {"width", r.image.width},
            {"height", r.image.height},
            {"terms", terms},
            {"files", files},
            {"fidelity", Json::parse(exporters::to_json(r.fidelity, inputs.scene))}};
        {
            std::ofstream out(tmp / "provenance.json");
            out << prov.dump(2) << "\n";
            out.close();
            if (!out)
                throw Error(fmt::format("{}: cannot write: {}", (tmp / "provenance.json").string(),
                                        std::strerror(errno)));
        }
        fs::remove_all(dir, ec);
        fs::rename(tmp, dir, ec);
        if (ec)
            throw Error(
                fmt::format("{}: cannot rename into place: {}", dir.string(), ec.message()));
    } catch (...) {
        fs::remove_all(tmp, ec);
        throw;
    }
}

}  // namespace shadecheck::validate
