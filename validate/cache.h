#pragma once
/// The reference cache: a reference render stored under a key that hashes
/// everything its image depends on — the exported scene content (which holds
/// the scene, its meshes and the resolution), the exporter version, the
/// renderer and its version, the settings, and the runner (its code version,
/// its fixed flags and, for Blender, the driver script:
/// reference/runner_identity.h) — with that provenance beside it, and
/// verified (key and every file's SHA-256) before it is used.
///
/// Layout: ROOT/RENDERER/KEY/{provenance.json, image.exr, term-N.exr}.
/// An entry is written into a temporary folder and renamed into place, so a
/// crash leaves no half entry; a corrupted entry is reported, removed and
/// rendered again. Entries are read only as regular files (never through a
/// link, never a FIFO or device) of bounded size: provenance.json at most
/// 4 MiB, each image at most reference::max_image_file_bytes of the size the
/// provenance states.
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "reference/runner_identity.h"
#include "validate/renderers.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// The fields a key hashes (also stored as provenance).
struct CacheKeyInputs {
    std::string renderer, renderer_version, settings, scene;
    int exporter_version = 0;
    std::string content_sha256;  ///< SHA-256 of Prepared::content
};

/// The runner identity of a renderer name ("povray" → its text): which
/// runner made, or would make, an entry's image.
using RunnerIdentity = std::function<std::string(const std::string& renderer)>;

/// 64 hex digits: SHA-256 of the canonical JSON of the inputs and the
/// SHA-256 of `runner`, the runner's identity text.
std::string cache_key(const CacheKeyInputs& inputs, const std::string& runner);

/// The same with the runner this shadecheck uses for inputs.renderer with
/// validate's settings (reference::runner_identity).
std::string cache_key(const CacheKeyInputs& inputs);

struct CacheLookup {
    std::optional<ReferenceRender> render;  ///< set on a hit
    std::string state;                      ///< "hit", "miss", "corrupted: <why>", "off"
};

/// SHA-256 of entry folder `entry`'s provenance.json as it is (which lists
/// the SHA-256 of each of its images). Throws Error when it cannot be read.
std::string provenance_digest(const std::filesystem::path& entry);

/// The same, after checking every file the provenance lists against its
/// SHA-256 with find()'s limits (plain names, regular files, bounded size),
/// without decoding the images: what the item store asks of an entry a
/// stored record was made from. Throws Error with the reason it cannot be
/// trusted.
std::string verified_provenance_digest(const std::filesystem::path& entry);

class ReferenceCache {
  public:
    /// `enabled` false: every lookup is "off" and nothing is stored. `runner`
    /// gives the runner identity each key covers (tests give another driver).
    ReferenceCache(std::filesystem::path root, bool enabled,
                   RunnerIdentity runner = reference::runner_identity);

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
    std::string key_of(const CacheKeyInputs& inputs) const;
    std::filesystem::path m_root;
    bool m_enabled;
    RunnerIdentity m_runner;
};

}  // namespace shadecheck::validate
