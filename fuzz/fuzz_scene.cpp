// libFuzzer target: the bytes as a scene file, through parse_scene. Mesh
// files are looked up in tests/data/meshes, so seeds can name real OBJ files.
// Any shadecheck::Error is an accepted outcome; anything else (a crash, a
// leak, undefined behaviour, another exception, a timeout or more memory
// than -rss_limit_mb) is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene/error.h"
#include "scene/loader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // Limits small enough that each input runs in well under a second.
    shadecheck::scene::Limits limits;
    limits.max_file_bytes = 1u << 20;
    limits.max_triangles = 200'000;
    limits.max_json_values = 200'000;
    limits.max_memory_bytes = 512u << 20;
    limits.max_image_side = 4096;
    try {
        shadecheck::scene::parse_scene(std::string(reinterpret_cast<const char*>(data), size),
                                       "fuzz.json", SHADECHECK_FUZZ_MESHES, limits);
    } catch (const shadecheck::Error&) {
    }
    return 0;
}
