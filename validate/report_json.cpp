// results.json: the results document as written (two-space indented).
#include "util/atomic_write.h"
#include "validate/report_writers.h"

namespace shadecheck::validate {

void write_results_json(const Json& results, const std::filesystem::path& out) {
    write_text_atomically(out / "results.json", results.dump(2) + "\n");
}

}  // namespace shadecheck::validate
