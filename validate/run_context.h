#pragma once
/// The state one validate run shares between its steps (the options, the
/// renderers found, the cache, the warnings) and the helpers that render,
/// compare and record.
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "compare/compare.h"
#include "compare/reports.h"
#include "renderer/render.h"
#include "validate/cache.h"
#include "validate/gate_plan.h"
#include "validate/item_store.h"
#include "validate/records.h"
#include "validate/renderers.h"
#include "validate/validate.h"

namespace shadecheck::validate {

/// A reference renderer and whether this run can use it.
struct ReferenceState {
    std::unique_ptr<Reference> ref;
    bool available = false;
    std::string version;
    std::string reason;  ///< why it is not available (a loud skip)
};

/// A reference render made ahead by the run's batches (reference_batch.cpp),
/// waiting for the scene job that needs it.
struct BatchedRender {
    std::shared_future<BatchItem> item;
    std::once_flag stored;  ///< the first job to take it stores it in the cache
};

/// What one reference renderer cost this run: its processes and their wall
/// time, summed (processes side by side count each).
struct RendererTime {
    int processes = 0;
    double seconds = 0;
};

struct Context {
    const ValidateOptions& options;
    ReferenceCache cache;
    bool native = true;
    std::vector<ReferenceState> references;
    std::mutex log_mutex;
    std::vector<std::string> warnings;
    /// Batched renders by batch_key(); filled before the jobs start, then only read.
    std::map<std::string, std::shared_ptr<BatchedRender>> batched;
    std::vector<std::thread> batch_threads;
    std::map<std::string, RendererTime> renderer_time;  ///< by renderer name; under log_mutex

    Context(const ValidateOptions& o, ReferenceCache c) : options(o), cache(std::move(c)) {}
    ~Context();
    Context(const Context&) = delete;
    Context& operator=(const Context&) = delete;
    ReferenceState* find(const std::string& name);
    /// A run warning; also kept with the record of the item this thread runs.
    void warn(const std::string& message);
    /// The item this thread runs made its record from the reference cache's
    /// entry `dir` (its provenance is noted for the item store).
    void used_reference(const std::filesystem::path& dir);
    void progress(const std::string& message);
    void spent(const std::string& renderer, int processes, double seconds);
};

/// The trace of the item the calling thread runs (run.cpp sets it around
/// each item); null outside an item.
ItemTrace*& current_item_trace();

/// A reference render through the cache, or why there is none.
struct ReferenceOutcome {
    std::optional<ReferenceRender> render;
    exporters::FidelityTable fidelity;  ///< the export's table (the render's when rendered)
    std::string cache;                  ///< hit / miss / corrupted: … / off
    RenderStatus status = RenderStatus::error;
    std::string reason;
    double seconds = 0;  ///< this run's wall time for it (0 on a hit)
    /// Gouraud is the only unsupported feature: the renderer shaded those
    /// meshes with Phong, so compare with a native render that does the same.
    bool gouraud_as_phong = false;
    std::string
        gouraud_reason;  ///< the reference's unsupported-Gouraud rows, when compared as Phong
    /// Phong's R·V is the only unsupported feature (GL): the renderer drew the
    /// scene's Blinn twin, so compare with a native render of that twin.
    bool phong_as_blinn = false;
    std::string blinn_reason;  ///< the reference's unsupported R·V rows, when compared as Blinn
};
ReferenceOutcome reference_render(Context& c, ReferenceState& r, const scene::Scene& s);

/// What reference_render decides before rendering: the export to render and
/// its cache key, or (no export) an outcome that is already final (a feature
/// the renderer does not support). Throws Error when the export fails.
struct ReferencePlan {
    ReferenceOutcome out;
    std::optional<Prepared> prepared;
    CacheKeyInputs key;
};
ReferencePlan plan_reference(const ReferenceState& r, const scene::Scene& s);

/// The key of a render in Context::batched: the renderer and its content hash.
std::string batch_key(const CacheKeyInputs& key);

/// A scene that only one renderer is asked for (a chart's GL levels).
struct RendererScene {
    std::string renderer;  ///< Reference::name()
    scene::Scene scene;
};

/// Loads this run's scenes, plans each available reference render and
/// starts, on threads of their own, one batch per renderer
/// (Reference::render_batch) of those the cache does not hold, so that the
/// scene jobs find them in Context::batched. `extra` scenes (after the
/// files' scenes) go to their renderer's batch only.
void start_reference_batches(Context& c, const std::vector<std::filesystem::path>& scene_files,
                             const std::vector<RendererScene>& extra = {});

/// The scenes chart study `name` will ask a renderer for beyond the suite's
/// own files (GL's Gouraud at each tessellation level), as run_chart makes
/// them; none when the base scene does not load (run_chart reports that).
std::vector<RendererScene> chart_reference_scenes(const Context& c, const std::string& name);
/// Waits for every batch to end (their times are then in Context::renderer_time).
void join_reference_batches(Context& c);

/// A linear RGB image as the comparison sees it.
compare::Image to_image(const renderer::Render& r);
compare::Image to_image(const reference::LinearImage& r);

/// Object ids with shadow edges and creases marked as edges (so that the
/// comparison's silhouette mask holds every pixel where two renderers may
/// legitimately disagree by a sample position).
std::vector<float> edge_ids(const renderer::Render& r, const std::vector<std::uint32_t>* shadowed);

/// Which lights are blocked at each pixel: bit k for light k (lights from the
/// 32nd on share the last bit), from a native raytrace of each shadow-casting
/// light alone, with and without shadows. A boundary between "shadowed by one
/// light" and "shadowed by two" is a shadow edge too, which a single
/// darker-than-unshadowed flag cannot see.
std::vector<std::uint32_t> shadow_signature(const scene::Scene& s);

/// Writes the clamp-display sRGB preview; returns its path relative to OUT.
std::string write_preview(const Context& c, const compare::Image& image, const std::string& rel);

/// Compares B against A: per-region gates from `plan` (gate_plan.h), the
/// metrics of compare's masks (from `ids`), error maps under OUT/`rel_dir`;
/// returns the comparison's record. With `only`, just those pixels count.
ComparisonRecord compare_record(Context& c, const std::string& id, const std::string& a_name,
                                const compare::Image& a, const std::string& b_name,
                                const compare::Image& b, const std::vector<float>& ids,
                                const GatePlan& plan, bool gating, const std::string& rel_dir,
                                const std::vector<std::uint8_t>* only = nullptr);
/// A comparison that was not made: `verdict` (SKIPPED or ERROR) and why.
ComparisonRecord skipped_comparison(const std::string& id, const std::string& a,
                                    const std::string& b, Verdict verdict,
                                    const std::string& reason);

/// The whole record of one scene (renders, comparisons, verdicts): loads it,
/// renders it natively with each method and compares them with raytrace, runs
/// the closed-form checks, renders and compares each reference, then each pair
/// of references. A scene that does not load is an ERROR record.
ItemRecord run_scene(Context& c, const std::filesystem::path& file);

/// Scales a scene's image to `height` rows (keeping the aspect ratio).
void shrink(scene::Scene& s, int height);

/// Names of suite items: "scene:<file stem>", "chart:<study>", "atlas:<regime>".
struct Item {
    std::string kind, name;
    std::filesystem::path file;
};

Json run_chart(Context& c, const std::string& study);
Json run_atlas(Context& c, const Item& item);
/// The failure atlas's regimes, in order (files under the atlas folder).
std::vector<Item> atlas_items(const std::filesystem::path& atlas_dir);
std::vector<std::string> chart_studies();

}  // namespace shadecheck::validate
