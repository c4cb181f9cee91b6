#pragma once
/// The renderer's one way to run a loop in parallel.
///
/// A render of a small scene is a few milliseconds of work spread over
/// several loops. On a loaded machine a TBB worker that steals half of a loop
/// and is then descheduled holds the whole render until it runs again (a
/// scheduler slice, several milliseconds), and waking workers for a loop of a
/// few hundred items costs more than the loop. So: a loop of at most `grain`
/// items runs on the calling thread, and a longer one is cut into chunks of
/// at most `grain` items (simple_partitioner), so the wait for a late worker
/// at the end is at most one chunk. Iterations must be independent; which
/// thread runs which item never changes a result.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>

namespace shadecheck::renderer {

template <class Index, class Body>
void parallel_chunks(Index begin, Index end, Index grain, const Body& body) {
    if (!(begin < end)) return;
    if (end - begin <= grain) {
        for (Index i = begin; i < end; ++i) body(i);
        return;
    }
    tbb::parallel_for(
        tbb::blocked_range<Index>(begin, end, grain),
        [&](const tbb::blocked_range<Index>& r) {
            for (Index i = r.begin(); i < r.end(); ++i) body(i);
        },
        tbb::simple_partitioner());
}

/// Items per chunk for loops over mesh vertices or triangles (cheap items).
inline constexpr std::size_t kItemGrain = 4096;
/// Pixels per chunk for loops that trace or shade pixels.
inline constexpr int kPixelGrain = 4096;

}  // namespace shadecheck::renderer
