#pragma once
/// The item store: a suite item's whole record and the files it wrote under
/// OUT, kept beside the reference cache (CACHE/items/SLOT/) under a key that
/// hashes everything the record depends on, so that a run whose inputs are
/// byte for byte those of an earlier run reuses the record instead of running
/// the item again (docs/validate.md, "Reusing unchanged items").
///
/// The key hashes:
/// - the running executable's bytes and every shared object it has mapped
///   (path, size, modification time), and the GL worker's bytes when GL runs;
/// - the item: its kind, name and file path, and the bytes of its inputs (a
///   scene: the scene file, its OBJ files and every .mtl file beside them; a
///   chart or an atlas regime: every file under the built-in suite's folder and
///   the atlas folder);
/// - the run's options that can change a record (renderers, sizes, limits,
///   timeouts, executables) and each renderer's availability and version.
///
/// A stored record is used only when every file it lists verifies (SHA-256)
/// and every reference cache entry it was made from is still there with the
/// same provenance and images (verified as the reference cache verifies
/// them). Anything else is a miss; a corrupted entry is removed and reported.
/// Only records without an ERROR are stored: an error may be transient (a
/// timeout, a crashed renderer) and must be tried again.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "validate/records.h"

namespace shadecheck::validate {

struct Item;
struct ReferenceState;

/// What an item used and reported while it ran, kept with its record.
struct ItemTrace {
    std::vector<std::string> warnings;  ///< the run warnings it raised
    /// Reference cache entries its record was made from: each folder, relative
    /// to the cache root, and the SHA-256 of its provenance.json.
    std::vector<std::pair<std::string, std::string>> references;
    /// False when a reference it used could not be found in the cache
    /// afterwards (storing it failed): the record could not be verified later.
    bool reusable = true;
};

/// The part of every key that is the same for all items of a run: the
/// executables and libraries, the options and the renderers. Throws Error
/// (io) when the executable cannot be read.
Json run_fingerprint(const ValidateOptions& o, const std::vector<ReferenceState>& refs);

/// The item's key and its slot (one entry per slot: a newer key replaces the
/// older), or nothing when an input cannot be read (the item then runs and
/// reports the problem itself, and is not stored).
struct ItemKey {
    std::string key, slot;
};
std::optional<ItemKey> item_key(const Json& fingerprint, const Item& item,
                                const ValidateOptions& o);

struct ItemLookup {
    std::optional<ItemRecord> record;   ///< set on a hit, its files copied into OUT
    std::vector<std::string> warnings;  ///< the warnings it raised when it ran
    std::string state;                  ///< "hit", "miss", "corrupted: <why>", "off"
};

class ItemStore {
  public:
    /// `enabled` false: every lookup is "off" and nothing is stored.
    ItemStore(std::filesystem::path root, bool enabled);
    bool enabled() const { return m_enabled; }

    /// The stored record under `key`, its files copied into `out`, after every
    /// check above; `reference_root` is the reference cache's folder.
    ItemLookup find(const ItemKey& key, const std::filesystem::path& out,
                    const std::filesystem::path& reference_root) const;

    /// Stores `record` and the files under OUT/`rel_dir` (nothing when
    /// empty), replacing the slot's entry. Throws Error on a write failure (the
    /// caller makes it a warning: a store that cannot be written costs time only).
    void store(const ItemKey& key, const ItemRecord& record, const ItemTrace& trace,
               const std::filesystem::path& out, const std::string& rel_dir) const;

  private:
    std::filesystem::path m_root;
    bool m_enabled;
};

/// The folder under OUT that an item's files are in: "scenes/NAME",
/// "atlas/NAME", or "" (a chart writes none of its own).
std::string item_folder(const ItemRecord& record);

}  // namespace shadecheck::validate
