// The shade command line: parses arguments, calls core/, prints, and owns the
// exit codes (0 success, 2 bad input or usage, 1 any other failure).
#include <cstdio>
#include <iostream>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/job.h"
#include "core/scene.h"

namespace {

constexpr int exit_ok = 0;
constexpr int exit_failure = 1;
constexpr int exit_bad_input = 2;

void print_error(const std::string& stage, const std::string& message) {
    std::cerr << "shade: error: " << stage << ": " << message << "\n";
}

void print_info_text(const nlohmann::json& info) {
    std::cout << info["file"].get<std::string>() << "\n";
    std::cout << "  scene " << info["scene"] << " of " << info["scenes"] << ", " << info["nodes"].size() << " nodes, "
              << info["instances"] << " mesh instances\n";
    std::cout << "  " << info["triangles"] << " triangles, " << info["vertices"] << " vertices (instanced)\n";
    std::cout << "  meshes (" << info["meshes"].size() << "):\n";
    for (const auto& m : info["meshes"]) {
        std::cout << "    " << m["name"].get<std::string>() << ": " << m["primitives"].size() << " primitives, "
                  << m["triangles"] << " triangles, " << m["vertices"] << " vertices\n";
    }
    std::cout << "  materials (" << info["materials"].size() << "):";
    for (const auto& m : info["materials"]) std::cout << " '" << m["name"].get<std::string>() << "'";
    std::cout << "\n  textures (" << info["textures"].size() << "):";
    for (const auto& t : info["textures"]) std::cout << " " << t["name"].get<std::string>() << " " << t["width"] << "x" << t["height"];
    std::cout << "\n  cameras (" << info["cameras"].size() << "):";
    for (const auto& c : info["cameras"]) std::cout << " '" << c["name"].get<std::string>() << "' " << c["type"].get<std::string>();
    std::cout << "\n  lights (" << info["lights"].size() << "):";
    for (const auto& l : info["lights"]) std::cout << " '" << l["name"].get<std::string>() << "' " << l["type"].get<std::string>();
    std::cout << "\n";
    if (info["world_bounds"].is_null()) {
        std::cout << "  world bounds: empty\n";
    } else {
        std::cout << "  world bounds: min " << info["world_bounds"]["min"].dump() << " max " << info["world_bounds"]["max"].dump() << "\n";
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"shade: offline shading of glTF 2.0 scenes with the classic lighting model\n"
                 "(ambient, diffuse, specular, emission; Phong and Blinn-Phong; flat, Gouraud and Phong shading),\n"
                 "in linear float, to HDR OpenEXR and a display image."};
    app.set_version_flag("--version", SHADE_VERSION);
    app.require_subcommand(1);

    // shade render
    shade::RenderJob job;
    std::string config_path, shading, specular, stats_format;
    int width = 0, height = 0, threads = 0, samples = 1;
    std::string precision, kernel;
    std::string hdr, display, transform;
    bool quiet = false;
    CLI::App* render = app.add_subcommand("render", "Render a scene to an EXR and a display image");
    render->add_option("scene", job.scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    render->add_option("-c,--config", config_path, "Lighting config (.yaml, .yml or .json); built-in defaults when absent");
    render->add_option("-o,--output", hdr, "HDR output (.exr); default out/<scene>.exr when no output is named");
    render->add_option("--display", display, "Display output (.png, .jpg, .tif); default out/<scene>.png when no output is named");
    render->add_option("--transform", transform, "Display transform: srgb (default), none, gamma:G");
    render->add_option("--width", width, "Image width in pixels (overrides image.width)");
    render->add_option("--height", height, "Image height in pixels (overrides image.height)");
    render->add_option("--shading", shading, "flat, gouraud or phong (overrides shading.mode)");
    render->add_option("--specular", specular, "phong, blinn, blinn-matched, blinn-normalized or none (overrides shading.specular)");
    render->add_option("--samples", samples, "Samples per pixel: 1, 4, 9, 16, ... 256 (overrides image.samples)");
    render->add_option("--precision", precision, "float or double: the scalar the lighting is evaluated in")
        ->check(CLI::IsMember({"float", "double"}));
    render->add_option("--kernel", kernel, "auto (specialised to the scene) or generic")->check(CLI::IsMember({"auto", "generic"}));
    render->add_option("--threads", threads, "Worker threads; 0 = one per hardware thread");
    render->add_option("--stats", stats_format, "Print render statistics to stdout: json")->check(CLI::IsMember({"json"}));
    render->add_flag("-q,--quiet", quiet, "Print no warnings");

    // shade info
    std::string info_scene;
    bool info_json = false;
    CLI::App* info = app.add_subcommand("info", "Describe a scene: nodes, meshes, counts, materials, cameras, lights, bounds");
    info->add_option("scene", info_scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    info->add_flag("--json", info_json, "Print JSON instead of text");

    try {
        app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
        const int code = app.exit(e);
        return code == 0 ? exit_ok : exit_bad_input;
    }

    try {
        if (*info) {
            const nlohmann::json description = shade::describe_scene(shade::load_gltf(info_scene));
            if (info_json) std::cout << description.dump(2) << "\n";
            else print_info_text(description);
            return exit_ok;
        }
        if (!config_path.empty()) job.config = config_path;
        shade::Overrides& o = job.overrides;
        if (render->count("--width")) o.width = width;
        if (render->count("--height")) o.height = height;
        if (render->count("--threads")) o.threads = threads;
        if (render->count("--samples")) o.samples = samples;
        if (!precision.empty()) o.precision = precision == "double" ? shade::Precision::double_ : shade::Precision::single;
        if (!kernel.empty()) o.kernel = kernel == "generic" ? shade::KernelChoice::generic : shade::KernelChoice::automatic;
        if (!shading.empty()) o.shading = shade::parse_shading_mode(shading);
        if (!specular.empty()) o.specular = shade::parse_specular_model(specular);
        if (!hdr.empty()) o.hdr = hdr;
        if (!display.empty()) o.display = display;
        if (!transform.empty()) o.transform = transform;
        const shade::JobResult result = shade::run_render_job(job);
        if (!quiet) {
            for (const std::string& w : result.warnings) std::cerr << "shade: warning: " << w << "\n";
        }
        if (stats_format == "json") std::cout << result.stats.dump(2) << "\n";
        return exit_ok;
    } catch (const shade::InputError& e) {
        print_error(e.stage(), e.what());
        return exit_bad_input;
    } catch (const shade::RuntimeFailure& e) {
        print_error(e.stage(), e.what());
        return exit_failure;
    } catch (const std::exception& e) {
        print_error("internal", e.what());
        return exit_failure;
    }
}
