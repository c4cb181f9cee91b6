// shadecheck compare A B [gates] [--mask FILE] [--json FILE] [--html DIR] [--junit FILE]
// Exit codes are the comparison's own (idiff's): 0 pass, 1 warning, 2 failure,
// 3 size/channel mismatch, 4 I/O error. Errors are caught here, not in main.
#include <fmt/format.h>

#include <cmath>
#include <iostream>
#include <stdexcept>

#include "cli/commands.h"
#include "compare/compare.h"
#include "compare/error_maps.h"
#include "compare/reports.h"
#include "util/error.h"

namespace shadecheck::cli {

namespace {

namespace cmp = shadecheck::compare;

struct CompareArgs {
    std::string a, b, mask, object_id, json, html, junit, maps, name;
    std::vector<std::string> channels, mask_gates;
    cmp::Gate gate;
    cmp::CompareOptions options;
    bool allow_nonfinite = false, no_flip = false, no_ssim = false, no_shift = false, quiet = false;
    double scale = 0.0;
    std::uint64_t max_pixels = cmp::LoadOptions::kDefaultMaxPixels;
};

cmp::GateSet gates_from(const CompareArgs& a) {
    cmp::GateSet g;
    g.masks["all"] = a.gate;
    g.allow_nonfinite = a.allow_nonfinite;
    for (const auto& spec : a.mask_gates) cmp::apply_gate_spec(g, spec);
    return g;
}

std::vector<float> plane_of_size(const std::string& file, const std::string& channel,
                                 const cmp::Image& like, const char* what,
                                 std::uint64_t max_pixels) {
    int w = 0, h = 0;
    std::vector<float> v = cmp::load_plane(file, channel, w, h, max_pixels);
    if (w != like.width || h != like.height)
        throw shadecheck::Error(shadecheck::ErrorKind::mismatch,
                                fmt::format("{} {} is {}x{}, the images are {}x{}", what, file, w,
                                            h, like.width, like.height));
    return v;
}

void write_reports(const CompareArgs& a, const cmp::CompareResult& r, const cmp::Image& ia,
                   const cmp::Image& ib) {
    const double scale = a.scale > 0 ? a.scale : cmp::default_scale(r);
    if (!a.json.empty()) cmp::write_json(a.json, r);
    if (!a.html.empty()) cmp::write_html(a.html, r, ia, ib, scale);
    if (!a.maps.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(a.maps, ec);
        if (ec)
            throw shadecheck::Error(
                shadecheck::ErrorKind::io,
                fmt::format("{}: cannot create the --maps folder: {}", a.maps, ec.message()));
        cmp::write_error_maps(r, a.maps, scale);
    }
    if (!a.junit.empty())
        cmp::write_junit(a.junit, "shadecheck.compare", {cmp::junit_case(r, "compare", a.name)});
}

int run_compare(CompareArgs a) {
    if (a.name.empty()) a.name = a.a + " vs " + a.b;
    try {
        const cmp::LoadOptions load{a.channels, a.max_pixels};
        const cmp::Image ia = cmp::load_image(a.a, load), ib = cmp::load_image(a.b, load);
        cmp::require_comparable(ia, ib);
        cmp::CompareOptions o = a.options;
        o.flip = !a.no_flip, o.ssim = !a.no_ssim, o.shift = !a.no_shift;
        if (!a.mask.empty())
            o.user_mask =
                cmp::mask_from_values(plane_of_size(a.mask, "", ia, "--mask", a.max_pixels));
        if (!a.object_id.empty()) {
            o.object_id = plane_of_size(a.object_id, "objectId", ia, "--object-id", a.max_pixels);
            o.object_id_source = "--object-id " + a.object_id;
        }
        const cmp::CompareResult r = cmp::compare_images(ia, ib, o, gates_from(a));
        const std::string summary = cmp::text_summary(r);
        std::cout << (a.quiet ? summary.substr(summary.rfind('\n', summary.size() - 2) + 1)
                              : summary);
        write_reports(a, r, ia, ib);
        return int(r.evaluation.verdict);
    } catch (const shadecheck::Error& e) {
        std::cerr << "shadecheck compare: error: " << e.what() << "\n";
        if (!a.junit.empty()) {
            try {
                cmp::write_junit(a.junit, "shadecheck.compare",
                                 {cmp::junit_error_case("compare", a.name, e.what())});
            } catch (const shadecheck::Error& e2) {
                std::cerr << "shadecheck compare: error: " << e2.what() << "\n";
            }
        }
        return cmp::exit_code_for(e);
    }
}

/// A gate flag's value through cmp::parse_gate_value: NaN, and inf where it
/// would make a gate that can never fail, are usage errors before any work.
CLI::Validator gate_value(const std::string& key) {
    return CLI::Validator(
        [key](std::string& text) {
            try {
                const double v = cmp::parse_gate_value(key, text);
                text = std::isinf(v) ? "inf" : fmt::format("{:.17g}", v);
                return std::string();
            } catch (const std::invalid_argument& e) {
                const std::string m = e.what();  // CLI11 puts the flag's name in front
                return m.rfind(key + ": ", 0) == 0 ? m.substr(key.size() + 2) : m;
            }
        },
        "", "gate value");
}

void add_gate_options(CLI::App* cmd, CompareArgs& a) {
    struct Flag {
        const char* key;
        double* value;
        const char* help;
    };
    const Flag flags[] = {
        {"fail", &a.gate.fail,
         "FAIL when more than --fail-percent % of pixels have |B-A| > T (default 1e-6)"},
        {"warn", &a.gate.warn, "WARN likewise with --warn-percent (default 1e-6)"},
        {"fail-percent", &a.gate.fail_percent,
         "Percent of pixels allowed over --fail, 0-100 (default 0)"},
        {"warn-percent", &a.gate.warn_percent,
         "Percent of pixels allowed over --warn, 0-100 (default 0)"},
        {"hard-fail", &a.gate.hard_fail, "FAIL when any |B-A| > T (default off; inf or off: off)"},
        {"hard-warn", &a.gate.hard_warn, "WARN when any |B-A| > T (default off; inf or off: off)"},
        {"fail-relative", &a.gate.fail_relative,
         "A value exceeds --fail only if also |B-A|/max(|A|,floor) > R (default off = 0)"},
        {"warn-relative", &a.gate.warn_relative, "Likewise for --warn"},
        {"fail-flip", &a.gate.fail_flip, "FAIL when the mean FLIP exceeds T (default off)"},
        {"warn-flip", &a.gate.warn_flip, "WARN when the mean FLIP exceeds T (default off)"},
    };
    for (const Flag& f : flags)
        cmd->add_option(std::string("--") + f.key, *f.value, f.help)->transform(gate_value(f.key));
    cmd->add_option(
           "--mask-gate", a.mask_gates,
           "Per-mask gate MASK:KEY=VALUE[,KEY=VALUE...], e.g. interior:fail=1e-5,fail-percent=0; "
           "masks all interior silhouette background lit shadowed; starts from the global gate")
        ->check([](const std::string& spec) {
            try {
                cmp::GateSet scratch;
                cmp::apply_gate_spec(scratch, spec);
            } catch (const std::invalid_argument& e) {
                return std::string(e.what());
            }
            return std::string();
        });
    cmd->add_flag("--allow-nonfinite", a.allow_nonfinite,
                  "Do not fail on NaN/Inf pixels (still reported)");
}

}  // namespace

Run add_compare_command(CLI::App& app) {
    auto a = std::make_shared<CompareArgs>();
    CLI::App* cmd = app.add_subcommand(
        "compare",
        "Compare image B against reference A (exit 0 pass, 1 warn, 2 fail, 3 mismatch, 4 I/O)");
    cmd->add_option("a", a->a, "Reference image (EXR, PNG, HDR, TIFF, ...)")->required();
    cmd->add_option("b", a->b, "Image to check against A")->required();
    cmd->add_option("--max-pixels", a->max_pixels,
                    "Refuse images with more pixels than this before reading them (default 8192^2)")
        ->check(CLI::PositiveNumber);
    cmd->add_option("--channels", a->channels,
                    "Channels to compare (default: the R, G, B, A, Y present)")
        ->delimiter(',');
    add_gate_options(cmd, *a);
    cmd->add_option("--mask", a->mask,
                    "User mask image: compare only pixels whose first channel > 0.5");
    cmd->add_option("--object-id", a->object_id,
                    "Object-id image (channel objectId, else the first) for the masks");
    cmd->add_option("--ignore-edges", a->options.ignore_edges,
                    "Leave out pixels within N px of a silhouette");
    cmd->add_option("--relative-floor", a->options.relative_floor,
                    "Relative error is |B-A|/max(|A|, floor) (default 0.01)");
    cmd->add_option("--psnr-peak", a->options.psnr_peak, "PSNR peak value (default 1.0)");
    cmd->add_option("--ppd", a->options.ppd, "FLIP pixels per degree (default 67.02)");
    cmd->add_option("--flip-exposure", a->options.flip_exposure,
                    "EV of the fixed tone map of HDR inputs for FLIP and SSIM (default 0)");
    cmd->add_flag("--no-flip", a->no_flip, "Skip FLIP");
    cmd->add_flag("--no-ssim", a->no_ssim, "Skip SSIM");
    cmd->add_flag("--no-shift", a->no_shift, "Skip the shift estimate");
    cmd->add_option("--scale", a->scale, "Full scale of the error maps (default: the max |B-A|)");
    cmd->add_option("--maps", a->maps, "Write abs.png, signed.png, flip.png into this folder");
    cmd->add_option("--json", a->json, "Write every metric, gate and the verdict as JSON");
    cmd->add_option("--html", a->html, "Write an HTML report folder (open DIR/index.html)");
    cmd->add_option("--junit", a->junit, "Write a JUnit XML file with this comparison");
    cmd->add_option("--name", a->name, "Test case name in JUnit (default 'A vs B')");
    cmd->add_flag("-q,--quiet", a->quiet, "Print only the verdict");
    return [a] { return run_compare(*a); };
}

}  // namespace shadecheck::cli
