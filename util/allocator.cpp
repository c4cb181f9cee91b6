// The executables' allocator settings (cmake/warnings.cmake links this file
// into every executable through shadecheck::allocator, never into a
// library). docs/renderer.md, "Memory", has the measurements.
//
// Renders, comparisons and shadow maps allocate large buffers again and
// again, and on this project's machines a fresh page costs about 8.5 µs to
// fault in (640 MB touched: 1.39 s). glibc's malloc by default serves a
// large request with a fresh mmap (its threshold starts at 128 KiB and
// adapts up to 32 MiB) and returns freed memory to the system, so every
// render paid its page faults again; TBB's scalable allocator, used before,
// does the same for blocks it stops caching (in a run of the suite it took
// 2.5 times the faults of the settings below). So:
// - requests below 32 MiB (glibc's largest threshold) come from the heap,
//   and the heap is not trimmed below 1 GiB of free memory: a buffer freed
//   is the next one's memory and faults in once per run, not once per render;
// - a request of 32 MiB or more is still its own mapping, returned when
//   freed; it is asked for transparent huge pages (madvise, before anything
//   touches it), so that it faults in 2 MiB at a time, not 4 KiB.
#include <malloc.h>
#include <sys/mman.h>

#include <cstdint>
#include <cstdlib>
#include <new>

namespace {

constexpr std::size_t kMmapThreshold = std::size_t(32) << 20;
constexpr std::size_t kHugePage = std::size_t(2) << 20;

struct MallocSettings {
    MallocSettings() {
        mallopt(M_MMAP_THRESHOLD, int(kMmapThreshold));
        mallopt(M_TRIM_THRESHOLD, 1 << 30);
    }
};

const MallocSettings settings;

void* allocate(std::size_t size) {
    for (;;) {
        if (void* p = std::malloc(size ? size : 1)) {
            if (size >= kMmapThreshold) {
                // The 2 MiB-aligned interior of the fresh mapping.
                const auto begin = (std::uintptr_t(p) + kHugePage - 1) & ~(kHugePage - 1);
                const auto end = (std::uintptr_t(p) + size) & ~(kHugePage - 1);
                if (end > begin)
                    madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
            }
            return p;
        }
        std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
}

}  // namespace

void* operator new(std::size_t size) {
    return allocate(size);
}
void* operator new[](std::size_t size) {
    return allocate(size);
}
void operator delete(void* p) noexcept {
    std::free(p);
}
void operator delete[](void* p) noexcept {
    std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
    std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
    std::free(p);
}
