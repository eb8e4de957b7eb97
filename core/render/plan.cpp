#include "core/render/plan.h"

#include <algorithm>

#include <nlohmann/json.hpp>

#include "core/config/choices.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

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

/// What gl_compat changes in a light: glTF's falloff and cone have no GL state, so
/// they become the nearest GL ones (1/d², the outer cone as the cut-off), and the
/// spot exponent is held to GL's range. Each change is a warning.
Light to_gl_light(Light l, std::vector<std::string>& warnings) {
    const std::string name = "light '" + l.name + "'";
    if (l.falloff == Falloff::inverse_square) {
        if (l.range > 0.0f)
            warnings.push_back("gl_compat: " + name + ": range " + std::to_string(l.range) +
                               " dropped (GL has no range window)");
        l.falloff = Falloff::polynomial;
        l.constant = l.linear = 0.0f;
        l.quadratic = 1.0f;
    }
    if (l.type == LightType::spot && l.spot_shape == SpotShape::smooth_cone) {
        warnings.push_back("gl_compat: " + name +
                           ": the smooth cone becomes GL's cut-off at the outer cone, exponent 0");
        l.spot_shape = SpotShape::gl_exponent;
        l.spot_cutoff_deg = glm::degrees(l.outer_cone);
        l.spot_exponent = 0.0f;
    }
    if (l.spot_exponent > gl_max_exponent) {
        warnings.push_back("gl_compat: " + name + ": spot exponent clamped to GL's 128");
        l.spot_exponent = gl_max_exponent;
    }
    return l;
}

/// The choices fixed-function GL cannot make, refused rather than approximated.
void check_gl_compat(const Scene& scene, const Config& config) {
    const std::string where =
        (config.source.empty() ? std::string("config") : config.source.string()) + ": gl_compat: ";
    if (config.fog.mode == FogMode::height) {
        throw InputError("config", where + "height fog is no OpenGL fog mode (use linear, exp or exp2)");
    }
    if (config.brdf == Brdf::gltf) {
        throw InputError("config", where + "shading.brdf gltf is no OpenGL 2.1 model (use brdf classic)");
    }
    if (config.environment.map) {
        throw InputError("config", where + "an environment map is no OpenGL 2.1 light (remove environment)");
    }
    if (config.specular == SpecularModel::blinn_normalized) {
        throw InputError("config",
                         where + "specular blinn-normalized is not OpenGL's (use blinn, blinn-matched, phong or none)");
    }
    if (config.specular == SpecularModel::phong) {
        bool vertex_lit = config.shading != ShadingMode::phong;
        for (const Material& m : scene.materials)
            vertex_lit |= m.shading.value_or(ShadingMode::phong) != ShadingMode::phong;
        if (vertex_lit) {
            throw InputError("config", where +
                                           "fixed-function GL lights flat and Gouraud shading with Blinn-Phong; "
                                           "specular phong needs shading mode phong (per pixel)");
        }
    }
}

/// What the glTF BRDF cannot take: it is evaluated per pixel, so every drawn material
/// must be shaded phong.
void check_gltf_brdf(const Scene& scene, const Config& config) {
    const std::string why =
        "shading.brdf gltf is evaluated per pixel; flat and Gouraud shading light with the "
        "classic model (use shading.mode phong, or brdf classic)";
    if (config.shading != ShadingMode::phong) {
        throw InputError("config", "shading.mode " + std::string(to_string(config.shading)) + ": " + why);
    }
    for (const Material& m : scene.materials) {
        if (m.shading && *m.shading != ShadingMode::phong)
            throw InputError("config", "materials." + m.name + ".shading " + to_string(*m.shading) + ": " + why);
    }
}

/// The plan's part of "what the scene uses and the render leaves out".
void ignore(RenderPlan& plan, const std::string& feature, const std::string& where, const std::string& consequence) {
    for (const Scene::Ignored& i : plan.ignored) {
        if (i.feature == feature && i.where == where) return;
    }
    plan.ignored.push_back({feature, where});
    plan.warnings.push_back(where + ": " + feature + " is not used (" + consequence + ")");
}

/// Which maps a material's points are evaluated with, and which of them this
/// render cannot use.
void plan_maps(const Material& m, const Config& config, RenderPlan& plan) {
    if (!m.gltf) return;
    const std::string where = "material '" + m.name + "'";
    if (config.gl_compat) {
        for (int s = 0; s < map_slot_count; ++s) {
            if (MapSlot(s) != MapSlot::base_color && m.has_map(MapSlot(s))) {
                ignore(plan, std::string(to_string(MapSlot(s))) + " map", where,
                       "gl_compat: fixed-function GL 2.1 has the base-colour texture only");
            }
        }
        if (m.has_map(MapSlot::base_color) && m.gltf->map(MapSlot::base_color).transformed) {
            ignore(plan, "KHR_texture_transform", where, "gl_compat: the base-colour texture is drawn untransformed");
        }
        return;
    }
    if (!m.needs_maps()) return;
    for (int s = 0; s < map_slot_count; ++s) plan.features.maps[std::size_t(s)] |= m.has_map(MapSlot(s));
    const ShadingMode mode = m.shading.value_or(config.shading);
    if (mode != ShadingMode::phong) {
        const std::string why =
            std::string("shading ") + to_string(mode) + " lights vertices; per-pixel (phong) shading uses it";
        if (m.has_map(MapSlot::normal))
            ignore(plan, "normal map", where, why + " (shaded with the interpolated normal)");
        if (m.has_map(MapSlot::metallic_roughness) || m.has_map(MapSlot::specular_glossiness)) {
            ignore(plan, "per-point exponent of the roughness map", where,
                   why + " (the vertices take the factors' exponent; colours still vary per pixel)");
        }
    }
}

/// A slot reading a uv set the primitive lacks is left empty.
void check_uv_sets(const Primitive& prim, const Scene& scene, RenderPlan& plan) {
    if (prim.material < 0) return;
    const Material& m = scene.materials[std::size_t(prim.material)];
    if (!m.gltf || (!m.needs_maps() && m.base_color_texture < 0)) return;
    for (int s = 0; s < map_slot_count; ++s) {
        const TextureSlot& slot = m.gltf->maps[std::size_t(s)];
        if (!slot.used()) continue;
        const auto& uv = slot.texcoord == 1 ? prim.texcoords1 : prim.texcoords;
        if (uv.empty()) {
            ignore(plan, std::string(to_string(MapSlot(s))) + " map",
                   "primitive '" + prim.name + "' (material '" + m.name + "')",
                   "it reads TEXCOORD_" + std::to_string(slot.texcoord) + ", which the primitive lacks");
        }
    }
}

/// The lighting's constants and lights in the scalar the kernels shade in (float, or
/// double for the reference), from the same float inputs.
template <typename T>
void set_up_lighting(const Config& config, bool local_viewer, const RenderPlan& plan, LightingParams<T>& params,
                     LightSet<T>& lights) {
    params.global_ambient = Vec3<T>(config.global_ambient);
    params.specular = config.specular;
    params.local_viewer = local_viewer;
    params.eye = Vec3<T>(plan.view.eye);
    params.view_direction = Vec3<T>(-plan.view.forward);
    lights = make_light_set<T>(plan.lights, params.view_direction);
}

/// The lights the render uses (scene_lights), the file's scaled to the model's linear
/// colours, GL's under gl_compat, the headlight when there are none.
void choose_lights(const Scene& scene, const Config& config, RenderPlan& plan) {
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
    // The file's lights are photometric: the scale makes them the model's linear colours.
    plan.light_scale = config.light_scale;
    for (Light& l : plan.lights) {
        if (!l.photometric) continue;
        l.diffuse *= float(config.light_scale);
        l.specular *= float(config.light_scale);
    }
    if (config.gl_compat) {
        for (Light& l : plan.lights) l = to_gl_light(l, plan.warnings);
    }
    if (plan.lights.empty()) plan.warnings.push_back("no lights: only emission and global ambient light the scene");
}

/// What the scan saw beside the features, for saying which choices change nothing.
struct SceneFacts {
    bool light_specular = false;     ///< some light has a specular colour
    bool material_specular = false;  ///< some drawn material can have one
    bool any_double_sided = false;
    bool any_flat = false;  ///< some draw is shaded flat
};

/// A warning for every choice the config or a flag gave that cannot change this image:
/// the user asked for something this scene does not let happen (compare says why two
/// variants come out identical from these).
void warn_what_has_no_effect(const Config& config, const SceneFacts& facts, RenderPlan& plan) {
    const auto given = [&](const char* key) { return config.given.count(key) > 0; };
    if (config.two_sided && !facts.any_double_sided) {
        plan.warnings.push_back(std::string("shading.two_sided: ") + (*config.two_sided ? "true" : "false") +
                                " changes nothing here: no drawn material is double-sided, and a single-sided "
                                "material's back faces are culled");
    }
    if (config.brdf == Brdf::gltf) {
        if (given("shading.specular"))
            plan.warnings.push_back("shading.specular has no effect under shading.brdf gltf: its specular lobe is GGX");
        if (given("shading.local_viewer"))
            plan.warnings.push_back(
                "shading.local_viewer has no effect under shading.brdf gltf: it views from the eye");
        for (const Light& l : plan.lights) {
            if (glm::any(glm::greaterThan(l.ambient, glm::vec3(0.0f))))
                plan.warnings.push_back("light '" + l.name +
                                        "': its ambient colour has no effect under shading.brdf gltf (indirect light "
                                        "is the environment's)");
            if (l.specular != l.diffuse)
                plan.warnings.push_back("light '" + l.name +
                                        "': its specular colour has no effect under shading.brdf gltf: its diffuse "
                                        "colour is its strength for both lobes");
        }
    }
    if (given("ambient") && (config.brdf == Brdf::gltf || config.environment.map)) {
        plan.warnings.push_back(config.environment.map
                                    ? "ambient has no effect here: the environment's light replaces it"
                                    : "ambient has no effect under shading.brdf gltf: its indirect light is an "
                                      "environment's (environment.map)");
    }
    if (config.brdf == Brdf::classic && !plan.features.specular && config.specular != SpecularModel::none) {
        const std::string why = plan.lights.empty()     ? "there are no lights"
                                : !facts.light_specular ? "no light has a specular colour"
                                                        : "every drawn material's specular is 0 (glTF materials: "
                                                          "roughness 1 gives none, and no map lowers it)";
        if (given("shading.specular"))
            plan.warnings.push_back(std::string("shading.specular: ") + to_string(config.specular) +
                                    " has no effect here: " + why);
        if (given("shading.local_viewer"))
            plan.warnings.push_back("shading.local_viewer has no effect here: it moves highlights, and " + why);
    }
    if (given("shading.flat") && !facts.any_flat)
        plan.warnings.push_back("shading.flat has no effect here: no draw is shaded flat");
    if (!plan.features.transparency) {
        for (const char* key : {"transparency.sort", "transparency.blend"}) {
            if (given(key))
                plan.warnings.push_back(std::string(key) + " has no effect here: no drawn material is alphaMode BLEND");
        }
    }
    if (config.fog.mode == FogMode::none) {
        for (const char* key : {"fog.color", "fog.density", "fog.start", "fog.end", "fog.falloff", "fog.base",
                                "fog.coordinate", "fog.background"}) {
            if (given(key)) plan.warnings.push_back(std::string(key) + " has no effect here: fog.mode is none");
        }
    }
}

/// What the drawn primitives and their materials use (Features), which textures the
/// kernel samples, and what the render leaves out; the specular model the kernels
/// evaluate follows from it.
void scan_features(const Scene& scene, const Config& config, RenderPlan& plan) {
    Features& f = plan.features;
    SceneFacts facts;
    for (const Light& l : plan.lights) {
        f.directional_lights |= l.type == LightType::directional;
        f.point_lights |= l.type == LightType::point;
        f.spot_lights |= l.type == LightType::spot;
        facts.light_specular |= glm::any(glm::greaterThan(l.specular, glm::vec3(0.0f)));
    }
    plan.ignored = scene.ignored;
    std::vector<bool> maps_checked(scene.materials.size(), false);
    plan.textures_read.assign(scene.textures.size(), false);
    auto visit_material = [&](int index) {
        const Material m = index >= 0 ? scene.materials[std::size_t(index)] : Material{};
        if (index >= 0 && !maps_checked[std::size_t(index)]) {
            maps_checked[std::size_t(index)] = true;
            plan_maps(m, config, plan);
        }
        if (config.gl_compat && m.shininess > gl_max_exponent) {
            const std::string warning = "gl_compat: material '" + m.name + "': shininess clamped to GL's 128";
            if (std::find(plan.warnings.begin(), plan.warnings.end(), warning) == plan.warnings.end())
                plan.warnings.push_back(warning);
        }
        // What the kernel can make of the material: with its maps (where plan_maps let it
        // use them), the specular they can produce, not only the factors'.
        const bool maps_read = m.gltf && !config.gl_compat && m.needs_maps();
        facts.material_specular |=
            maps_read ? m.specular_with_maps() : glm::any(glm::greaterThan(m.specular, glm::vec3(0.0f)));
        facts.any_flat |= m.shading.value_or(config.shading) == ShadingMode::flat;
        if (config.brdf == Brdf::gltf && m.fixed.any()) {
            const std::string warning = "materials." + m.name +
                                        ": the config's classic parameters have no effect under shading.brdf gltf "
                                        "(it reads the glTF inputs)";
            if (std::find(plan.warnings.begin(), plan.warnings.end(), warning) == plan.warnings.end())
                plan.warnings.push_back(warning);
        }
        f.textures |= m.base_color_texture >= 0;
        // What the kernel samples: the base colour always, the other maps where
        // plan_maps let the material use them (never under gl_compat).
        auto reads = [&](int texture) {
            if (texture >= 0 && std::size_t(texture) < plan.textures_read.size())
                plan.textures_read[std::size_t(texture)] = true;
        };
        reads(m.base_color_texture);
        if (maps_read) {
            for (int s = 0; s < map_slot_count; ++s) {
                if (m.has_map(MapSlot(s))) reads(m.gltf->map(MapSlot(s)).texture);
            }
        }
        f.emission |= glm::any(glm::greaterThan(m.emission, glm::vec3(0.0f)));
        f.two_sided |= lit_two_sided(config.two_sided, m.double_sided);
        facts.any_double_sided |= m.double_sided;
        f.alpha_mask |= m.alpha_mode == AlphaMode::mask;
        f.transparency |= m.alpha_mode == AlphaMode::blend;
    };
    scene.for_each_draw([&](const Instance&, const Primitive& prim) {
        visit_material(prim.material);
        f.vertex_colors |= !prim.colors.empty();
        check_uv_sets(prim, scene, plan);
    });
    // The glTF BRDF's specular lobe is there wherever a light is.
    f.specular = config.brdf == Brdf::gltf
                     ? !plan.lights.empty()
                     : facts.light_specular && facts.material_specular && config.specular != SpecularModel::none;
    f.fog = config.fog.mode != FogMode::none;
    plan.specular = f.specular && config.brdf == Brdf::classic ? config.specular : SpecularModel::none;
    warn_what_has_no_effect(config, facts, plan);
}

}  // namespace

std::string kernel_lighting_name(SpecularModel model, bool local_viewer) {
    if (model == SpecularModel::none) return "nospec";
    std::string name(name_of(model));
    for (char& c : name) c = c == '-' ? '_' : c;
    return name + (local_viewer ? "_local" : "_infinite");
}

RenderPlan make_plan(const Scene& scene, const Config& config) {
    RenderPlan plan;
    plan.width = config.width;
    plan.height = config.height;
    plan.background = glm::vec4(glm::vec3(config.background) * config.background.a, config.background.a);
    plan.view = resolve_camera(scene, config.camera, float(config.width) / float(config.height));
    plan.shading = config.shading;
    plan.brdf = config.brdf;
    plan.gl_compat = config.gl_compat;
    if (config.gl_compat) check_gl_compat(scene, config);
    if (config.brdf == Brdf::gltf) check_gltf_brdf(scene, config);
    // The environment is drawn under the image: the render leaves those samples clear.
    plan.environment_background = config.environment.map && config.environment.background;
    if (plan.environment_background) plan.background = glm::vec4(0.0f);
    plan.two_sided = config.two_sided;
    plan.flat_source = config.flat_source;
    plan.precision = config.precision;
    plan.kernel = config.kernel;
    plan.samples = config.samples;
    plan.fog = config.fog;
    plan.transparency_sort = config.transparency_sort;
    plan.blend = config.blend;
    plan.threads = thread_count(config.threads);
    choose_lights(scene, config, plan);

    // An orthographic camera has its eye at infinity, so its viewer is infinite.
    const bool local_viewer = config.local_viewer && plan.view.projection == Projection::perspective;
    set_up_lighting(config, local_viewer, plan, plan.params, plan.lights_f);
    set_up_lighting(config, local_viewer, plan, plan.params_d, plan.lights_d);
    plan.features.local_viewer = local_viewer;
    scan_features(scene, config, plan);
    if (config.fog.mode == FogMode::linear && config.fog.start > config.fog.end) {
        plan.warnings.push_back("fog: linear with start " + format_number(config.fog.start) + " beyond end " +
                                format_number(config.fog.end) +
                                ": fog thins with distance (GL's rule, f = (end - c)/(end - start))");
    }
    return plan;
}

nlohmann::json features_json(const Features& f) {
    nlohmann::json maps = nlohmann::json::array();
    for (int s = 0; s < map_slot_count; ++s) {
        if (f.maps[std::size_t(s)]) maps.push_back(to_string(MapSlot(s)));
    }
    return {{"directional_lights", f.directional_lights},
            {"point_lights", f.point_lights},
            {"spot_lights", f.spot_lights},
            {"specular", f.specular},
            {"textures", f.textures},
            {"vertex_colors", f.vertex_colors},
            {"emission", f.emission},
            {"two_sided", f.two_sided},
            {"local_viewer", f.local_viewer},
            {"fog", f.fog},
            {"alpha_mask", f.alpha_mask},
            {"transparency", f.transparency},
            {"maps", maps}};
}

}  // namespace shade
