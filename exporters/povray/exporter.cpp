#include "exporters/povray/exporter.h"

#include <fmt/format.h>

#include "exporters/povray/context.h"
#include "exporters/povray/sdl.h"
#include "scene/error.h"
#include "util/atomic_write.h"

namespace shadecheck::exporters::povray {

namespace {

std::vector<Pass> passes_of(const Context& ctx) {
    if (!ctx.shadows.two_passes()) return {{0, "the whole scene"}};
    return {{0, "ambient and the shadowed lights"},
            {1, "the unshadowed lights, every object no_shadow"}};
}

std::string ini_text(const Export& e) {
    std::string out = fmt::format(
        "; POV-Ray 3.7 options for {0}.pov, written by shadecheck. Render: povray {0}.ini\n"
        "; One ray per pixel centre (no antialiasing), linear output (File_Gamma=1.0).\n"
        "; OpenEXR is written as half floats (~5e-4 relative); for 16-bit PNG use\n"
        "; Output_File_Type=N and Bits_Per_Color=16 (clipped to [0, 1]: set SC_Exposure).\n"
        "Input_File_Name={0}.pov\n"
        "Output_File_Name={0}.exr\n",
        e.name);
    for (const std::string& s : render_settings(e, "E")) out += s + "\n";
    for (std::size_t p = 1; p < e.passes.size(); ++p)
        out += fmt::format(
            "\n; Pass {0} ({1}): povray {2}.ini[pass{0}]; add its image to pass 0's.\n"
            "[pass{0}]\nOutput_File_Name={2}.pass{0}.exr\nDeclare=SC_Pass={0}\n",
            p, comment_line(e.passes[p].what), e.name);
    return out;
}

}  // namespace

Export export_scene(const scene::Scene& scene, const ExportOptions& options) {
    const Context ctx(scene, options);
    Export e;
    e.name = scene.name;
    e.width = scene.image.width;
    e.height = scene.image.height;
    e.fidelity = ctx.table;
    e.passes = passes_of(ctx);
    e.pov = header_sdl(ctx) + settings_sdl(ctx) + camera_sdl(ctx) + lights_sdl(ctx) +
            textures_sdl(ctx) + objects_sdl(ctx);
    e.ini = ini_text(e);
    return e;
}

std::vector<std::string> render_settings(const Export& e, const std::string& output_type) {
    std::vector<std::string> s = {fmt::format("Width={}", e.width),
                                  fmt::format("Height={}", e.height),
                                  "Antialias=Off",
                                  "Jitter=Off",
                                  "Display=Off",
                                  "Pause_When_Done=Off",
                                  "Output_To_File=On",
                                  "Output_Alpha=Off",
                                  "File_Gamma=1.0",
                                  "Quality=9",
                                  "Bounding=On",
                                  "Output_File_Type=" + output_type};
    if (output_type == "N") s.push_back("Bits_Per_Color=16");
    return s;
}

ExportFiles write_export(const Export& e, const std::filesystem::path& dir) {
    create_output_folder(dir, "export");
    ExportFiles files{dir / (e.name + ".pov"), dir / (e.name + ".ini"),
                      dir / (e.name + ".fidelity.json")};
    write_text_atomically(files.pov, e.pov);
    write_text_atomically(files.ini, e.ini);
    write_text_atomically(files.fidelity, to_json(e.fidelity, e.name));
    return files;
}

}  // namespace shadecheck::exporters::povray
