#include "core/plan.h"

#include <thread>

#include <nlohmann/json.hpp>

namespace shade {
namespace {

/// OpenGL's light 0 (white, directional, from the viewer) placed in the world:
/// what a scene with no lights at all is lit by.
Light headlight(const ViewSetup& view) {
    Light l;
    l.name = "headlight (GL light 0)";
    l.type = LightType::directional;
    l.direction = view.forward;
    l.ambient = glm::vec3(0.0f);
    l.diffuse = l.specular = glm::vec3(1.0f);
    return l;
}

}  // namespace

RenderPlan make_plan(const Scene& scene, const Config& config) {
    RenderPlan plan;
    plan.width = config.width;
    plan.height = config.height;
    plan.background = glm::vec4(glm::vec3(config.background) * config.background.a, config.background.a);
    plan.view = resolve_camera(scene, config.camera, float(config.width) / float(config.height));
    plan.shading = config.shading;
    plan.two_sided = config.two_sided;
    plan.flat_source = config.flat_source;
    plan.precision = config.precision;
    plan.kernel = config.kernel;
    plan.samples = config.samples;
    plan.fog = config.fog;
    plan.transparency_sort = config.transparency_sort;
    plan.blend = config.blend;
    plan.threads = config.threads > 0 ? config.threads : int(std::max(1u, std::thread::hardware_concurrency()));

    switch (config.scene_lights) {
        case SceneLights::automatic:
            if (!config.lights.empty()) {
                plan.lights = config.lights;
                plan.light_source = "config";
            } else if (!scene.lights.empty()) {
                plan.lights = scene.lights;
                plan.light_source = "scene";
            }
            break;
        case SceneLights::keep:
            plan.lights = scene.lights;
            plan.light_source = "scene";
            break;
        case SceneLights::replace:
            plan.lights = config.lights;
            plan.light_source = "config";
            break;
        case SceneLights::add:
            plan.lights = scene.lights;
            plan.lights.insert(plan.lights.end(), config.lights.begin(), config.lights.end());
            plan.light_source = "scene+config";
            break;
    }
    if (plan.lights.empty() && config.scene_lights == SceneLights::automatic) {
        plan.lights.push_back(headlight(plan.view));
        plan.light_source = "default headlight";
    }
    if (plan.lights.empty()) plan.warnings.push_back("no lights: only emission and global ambient light the scene");

    // An orthographic camera has its eye at infinity, so its viewer is infinite.
    const bool local_viewer = config.local_viewer && plan.view.projection == Projection::perspective;
    plan.params.global_ambient = config.global_ambient;
    plan.params.specular = config.specular;
    plan.params.local_viewer = local_viewer;
    plan.params.eye = plan.view.eye;
    plan.params.view_direction = -plan.view.forward;
    plan.lights_f = make_light_set<float>(plan.lights, plan.params.view_direction);
    plan.params_d.global_ambient = glm::dvec3(plan.params.global_ambient);
    plan.params_d.specular = plan.params.specular;
    plan.params_d.local_viewer = plan.params.local_viewer;
    plan.params_d.eye = glm::dvec3(plan.params.eye);
    plan.params_d.view_direction = glm::dvec3(plan.params.view_direction);
    plan.lights_d = make_light_set<double>(plan.lights, plan.params_d.view_direction);

    Features& f = plan.features;
    bool light_specular = false;
    for (const Light& l : plan.lights) {
        f.directional_lights |= l.type == LightType::directional;
        f.point_lights |= l.type == LightType::point;
        f.spot_lights |= l.type == LightType::spot;
        light_specular |= glm::any(glm::greaterThan(l.specular, glm::vec3(0.0f)));
    }
    bool material_specular = false;
    auto visit_material = [&](int index) {
        const Material m = index >= 0 ? scene.materials[std::size_t(index)] : Material{};
        material_specular |= glm::any(glm::greaterThan(m.specular, glm::vec3(0.0f)));
        f.textures |= m.base_color_texture >= 0;
        f.emission |= glm::any(glm::greaterThan(m.emission, glm::vec3(0.0f)));
        f.two_sided |= m.double_sided;
        f.alpha_mask |= m.alpha_mode == AlphaMode::mask;
        f.transparency |= m.alpha_mode == AlphaMode::blend;
    };
    for (const Instance& inst : scene.instances) {
        for (int p : scene.meshes[std::size_t(inst.mesh)].primitives) {
            const Primitive& prim = scene.primitives[std::size_t(p)];
            visit_material(prim.material);
            f.vertex_colors |= !prim.colors.empty();
        }
    }
    f.specular = light_specular && material_specular && config.specular != SpecularModel::none;
    f.two_sided |= config.two_sided;
    f.local_viewer = local_viewer;
    f.fog = config.fog.mode != FogMode::none;
    return plan;
}

nlohmann::json features_json(const Features& f) {
    return {{"directional_lights", f.directional_lights}, {"point_lights", f.point_lights},
            {"spot_lights", f.spot_lights},               {"specular", f.specular},
            {"textures", f.textures},                     {"vertex_colors", f.vertex_colors},
            {"emission", f.emission},                     {"two_sided", f.two_sided},
            {"local_viewer", f.local_viewer},             {"fog", f.fog},
            {"alpha_mask", f.alpha_mask},                 {"transparency", f.transparency}};
}

}  // namespace shade
