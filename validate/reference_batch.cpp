// The run's reference batches: before the scene jobs start, every reference
// render they will need and the cache lacks is planned, and each renderer
// renders its share in one batch (one Blender process; POV-Ray animations)
// on a thread of its own, while the jobs do their native work. A job takes
// its scene's render (or that scene's error) from Context::batched.
#include <fmt/format.h>

#include "scene/error.h"
#include "scene/loader.h"
#include "validate/run_context.h"

namespace shadecheck::validate {

namespace fs = std::filesystem;

Context::~Context() {
    join_reference_batches(*this);
}

void Context::spent(const std::string& renderer, int processes, double seconds) {
    std::lock_guard<std::mutex> lock(log_mutex);
    RendererTime& t = renderer_time[renderer];
    t.processes += processes;
    t.seconds += seconds;
}

namespace {

/// The scene as run_scene loads it, or nothing when it does not load (the job
/// reports that).
std::optional<scene::Scene> loaded(const Context& c, const fs::path& file) {
    try {
        scene::Scene s = scene::load_scene(file, c.options.limits);
        shrink(s, c.options.max_height);
        return s;
    } catch (const std::exception&) {
        return std::nullopt;
    }
}

/// One renderer's batch: the exports to render and a promise for each.
struct Batch {
    ReferenceState* ref = nullptr;
    std::vector<Prepared> prepared;
    std::vector<std::promise<BatchItem>> promises;
};

/// Each scene's promise is kept as soon as the batch reports its item (a
/// job waiting for it goes on while the rest render); any not reported by
/// the end get the batch's result or its error.
void run_batch(Context& c, Batch& b) {
    std::vector<const Prepared*> list;
    for (const Prepared& p : b.prepared) list.push_back(&p);
    std::mutex m;
    std::vector<bool> kept(list.size());
    auto keep = [&](std::size_t k, const BatchItem& item) {
        std::lock_guard lock(m);
        if (k >= kept.size() || kept[k]) return;
        kept[k] = true;
        b.promises[k].set_value(item);
    };
    std::vector<BatchItem> items;
    BatchStats stats;
    try {
        items = b.ref->ref->render_batch(list, stats, keep);
    } catch (const std::exception& e) {
        items.assign(list.size(), BatchItem{std::nullopt, e.what()});
    }
    items.resize(list.size(), BatchItem{std::nullopt, "the batch gave no result for this scene"});
    c.spent(b.ref->ref->name(), stats.processes, stats.seconds);
    for (std::size_t k = 0; k < items.size(); ++k) keep(k, items[k]);
}

}  // namespace

void start_reference_batches(Context& c, const std::vector<fs::path>& scene_files,
                             const std::vector<RendererScene>& extra) {
    std::vector<std::shared_ptr<Batch>> batches;
    for (ReferenceState& r : c.references)
        if (r.available && !r.ref->subject())
            batches.push_back(std::make_shared<Batch>()), batches.back()->ref = &r;
    const auto plan_into = [&c](Batch& b, const scene::Scene& s) {
        ReferencePlan plan;
        try {
            plan = plan_reference(*b.ref, s);
        } catch (const std::exception&) {
            return;  // the job's own plan meets and reports the same error
        }
        if (!plan.prepared) return;
        const std::string key = batch_key(plan.key);
        // An entry that exists is verified by the job; one that fails is rendered there.
        std::error_code ec;
        if (c.batched.count(key) || (c.cache.enabled() && fs::exists(c.cache.entry(plan.key), ec)))
            return;
        auto slot = std::make_shared<BatchedRender>();
        b.promises.emplace_back();
        slot->item = b.promises.back().get_future().share();
        c.batched[key] = slot;
        b.prepared.push_back(std::move(*plan.prepared));
    };
    for (const fs::path& file : scene_files) {
        const std::optional<scene::Scene> s = loaded(c, file);
        if (!s) continue;
        for (const std::shared_ptr<Batch>& b : batches) plan_into(*b, *s);
    }
    for (const RendererScene& x : extra)
        for (const std::shared_ptr<Batch>& b : batches)
            if (b->ref->ref->name() == x.renderer) plan_into(*b, x.scene);
    for (const std::shared_ptr<Batch>& b : batches) {
        if (b->prepared.empty()) continue;
        c.progress(fmt::format("rendering {} scene(s) with {} in one batch", b->prepared.size(),
                               b->ref->ref->label()));
        c.batch_threads.emplace_back([&c, b] { run_batch(c, *b); });
    }
}

void join_reference_batches(Context& c) {
    for (std::thread& t : c.batch_threads)
        if (t.joinable()) t.join();
}

}  // namespace shadecheck::validate
