// libFuzzer target: the bytes as an OBJ file and, after a line "%%MTL", the
// MTL file every `mtllib` of it reads (in memory: parse_obj's mtl_text).
// Any shadecheck::Error is an accepted outcome; anything else is a finding.
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene/error.h"
#include "scene/obj_import.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    const std::string bytes(reinterpret_cast<const char*>(data), size);
    const std::string separator = "\n%%MTL\n";
    const std::size_t split = bytes.find(separator);
    std::string obj = bytes.substr(0, split);
    const std::string mtl =
        split == std::string::npos ? std::string() : bytes.substr(split + separator.size());
    shadecheck::scene::ObjOptions options;
    options.max_file_bytes = 1u << 20;
    options.max_materials = 4096;
    options.before_build = [](const shadecheck::scene::ObjCounts& counts) {
        if (counts.triangles > 200'000 || counts.transient_bytes() > 256e6)
            throw shadecheck::Error(shadecheck::ErrorKind::limit, "fuzz: too large");
    };
    try {
        shadecheck::scene::parse_obj(std::move(obj), "fuzz.obj", options, &mtl);
    } catch (const shadecheck::Error&) {
    }
    return 0;
}
