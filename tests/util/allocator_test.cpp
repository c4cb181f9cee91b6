// The executables' allocator settings (util/allocator.cpp): a large buffer
// freed is the next one's memory (no page faults again), and a buffer of
// 32 MiB or more faults in as transparent huge pages where the kernel
// offers them. Each check fails with the settings taken out (planted by
// hand: glibc's defaults give every 16 MiB buffer its 4096 faults again;
// without the madvise the 64 MiB buffer holds no huge page).
#include <sys/resource.h>
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

namespace {

long minor_faults() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_minflt;
}

/// The kernel's THP mode: the bracketed word of its setting, or "" when unknown.
std::string thp_mode() {
    std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(f, line);
    const auto a = line.find('['), b = line.find(']');
    return a == std::string::npos || b == std::string::npos ? "" : line.substr(a + 1, b - a - 1);
}

/// AnonHugePages (kB) of the mapping that holds `p`, from /proc/self/smaps.
long huge_kb_at(const void* p) {
    std::ifstream f("/proc/self/smaps");
    const auto at = std::uintptr_t(p);
    std::string line;
    bool inside = false;
    while (std::getline(f, line)) {
        std::uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = lo <= at && at < hi;
            continue;
        }
        if (inside && line.rfind("AnonHugePages:", 0) == 0) return std::stol(line.substr(14));
    }
    return -1;
}

}  // namespace

TEST_CASE("allocator: a 16 MiB buffer freed is the next one's memory, without faults") {
    const std::size_t n = (std::size_t(16) << 20) / sizeof(float);
    { std::vector<float> warm(n, 1.f); }  // the heap grows once
    const long before = minor_faults();
    for (int k = 0; k < 8; ++k) {
        std::vector<float> v(n, float(k));
        REQUIRE(v[n / 2] == float(k));
    }
    const long per_buffer = (minor_faults() - before) / 8;
    INFO("faults per 16 MiB buffer: " << per_buffer << " (4096 pages)");
    // Reused heap memory takes none (measured 0); a fresh mapping takes one a
    // page, 4096. 64 leaves room for the heap's own bookkeeping pages.
    CHECK(per_buffer < 64);
}

TEST_CASE("allocator: a 64 MiB buffer is backed by transparent huge pages") {
    const std::string mode = thp_mode();
    if (mode != "madvise" && mode != "always") {
        std::cerr << "SKIPPED (allocator huge pages): the kernel's transparent huge pages are '"
                  << mode << "', so no buffer can have them\n";
        std::exit(77);  // counted as skipped (SKIP_RETURN_CODE)
    }
    const std::size_t n = (std::size_t(64) << 20) / sizeof(float);
    std::vector<float> v(n, 1.f);
    const long huge = huge_kb_at(v.data() + n / 2);
    INFO("AnonHugePages of the buffer's mapping: " << huge << " kB");
    // The 2 MiB-aligned interior is at least 62 MiB (measured 63488 kB); half
    // the buffer leaves room for a kernel that cannot find every huge page.
    CHECK(huge >= 32 * 1024);
}
