// `shade info`: what a scene holds, as text or (--json) as shade::describe_scene says it.
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "core/scene/scene.h"

namespace shade_cli {
namespace {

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
    for (const auto& t : info["textures"])
        std::cout << " " << t["name"].get<std::string>() << " " << t["width"] << "x" << t["height"];
    std::cout << "\n  cameras (" << info["cameras"].size() << "):";
    for (const auto& c : info["cameras"])
        std::cout << " '" << c["name"].get<std::string>() << "' " << c["type"].get<std::string>();
    std::cout << "\n  lights (" << info["lights"].size() << "):";
    for (const auto& l : info["lights"])
        std::cout << " '" << l["name"].get<std::string>() << "' " << l["type"].get<std::string>();
    std::cout << "\n";
    if (info["world_bounds"].is_null()) {
        std::cout << "  world bounds: empty\n";
    } else {
        std::cout << "  world bounds: min " << info["world_bounds"]["min"].dump() << " max "
                  << info["world_bounds"]["max"].dump() << "\n";
    }
}

struct InfoFlags {
    std::string scene;
    bool json = false;
};

}  // namespace

Command add_info_command(CLI::App& app) {
    auto f = std::make_shared<InfoFlags>();
    CLI::App* info =
        app.add_subcommand("info", "Describe a scene: nodes, meshes, counts, materials, cameras, lights, bounds");
    info->add_option("scene", f->scene, "glTF 2.0 scene (.gltf or .glb)")->required();
    info->add_flag("--json", f->json, "Print JSON instead of text");
    return {info, [f] {
                const nlohmann::json description =
                    shade::describe_scene(shade::load_gltf(f->scene, {true}));  // no image decoded
                if (f->json)
                    std::cout << description.dump(2) << "\n";
                else
                    print_info_text(description);
                return exit_ok;
            }};
}

}  // namespace shade_cli
