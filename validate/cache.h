#pragma once
/// The reference cache: a reference render stored under a key that hashes
/// everything its image depends on — the exported scene content (which holds
/// the scene, its meshes and the resolution), the exporter version, the
/// renderer and its version, and the settings — with that provenance beside
/// it, and verified (key and every file's SHA-256) before it is used.
///
/// Layout: ROOT/RENDERER/KEY/{provenance.json, image.exr, term-N.exr}.
/// An entry is written into a temporary folder and renamed into place, so a
/// crash leaves no half entry; a corrupted entry is reported, removed and
/// rendered again.
#include <filesystem>
#include <optional>
#include <string>

#include "validate/renderers.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// The fields a key hashes (also stored as provenance).
struct CacheKeyInputs {
    std::string renderer, renderer_version, settings, scene;
    int exporter_version = 0;
    std::string content_sha256;  ///< SHA-256 of Prepared::content
};

/// 64 hex digits: SHA-256 of the canonical JSON of the inputs.
std::string cache_key(const CacheKeyInputs& inputs);

struct CacheLookup {
    std::optional<ReferenceRender> render;  ///< set on a hit
    std::string state;                      ///< "hit", "miss", "corrupted: <why>", "off"
};

class ReferenceCache {
public:
    /// `enabled` false: every lookup is "off" and nothing is stored.
    ReferenceCache(std::filesystem::path root, bool enabled);

    const std::filesystem::path& root() const { return m_root; }
    bool enabled() const { return m_enabled; }

    /// The entry's folder for a key.
    std::filesystem::path entry(const CacheKeyInputs& inputs) const;

    /// Reads and verifies the entry; a corrupted one is removed.
    CacheLookup find(const CacheKeyInputs& inputs) const;

    /// Stores a render (replacing any entry). Errors are reported as warnings
    /// by the caller, never fatal: a cache that cannot be written only costs time.
    void store(const CacheKeyInputs& inputs, const ReferenceRender& render) const;

private:
    std::filesystem::path m_root;
    bool m_enabled;
};

}  // namespace shadecheck::validate
