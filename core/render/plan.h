// The render plan: everything decided once per frame from scene + config —
// the camera, the lights in use, the lighting parameters, and the set of
// features the scene actually needs (what the renderer models, and reports).
#pragma once

#include <array>
#include <atomic>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "core/config/config.h"
#include "core/lighting/environment.h"
#include "core/lighting/shading.h"
#include "core/render/camera.h"
#include "core/scene/scene.h"

namespace shade {

/// The terms and inputs a scene actually uses.
struct Features {
    bool directional_lights = false;
    bool point_lights = false;
    bool spot_lights = false;
    bool specular = false;       ///< some light and some material have a specular colour
    bool textures = false;       ///< some drawn primitive samples a base-colour texture
    bool vertex_colors = false;  ///< some drawn primitive has COLOR_0
    bool emission = false;
    bool two_sided = false;  ///< some drawn back face is lit with the flipped normal
    bool local_viewer = false;
    bool fog = false;
    bool alpha_mask = false;                  ///< some drawn material is alphaMode MASK
    bool transparency = false;                ///< some drawn material is alphaMode BLEND
    std::array<bool, map_slot_count> maps{};  ///< per MapSlot: some drawn material samples it per point
};

/// Tiles shaded so far, for a progress display polling from another thread.
struct RenderProgress {
    std::atomic<std::size_t> tiles_done{0}, tiles_total{0};
    /// Set by another thread to stop the render: tiles not begun are skipped and the
    /// render throws RuntimeFailure("render", "cancelled") (Python's Ctrl-C).
    std::atomic<bool> cancelled{false};
};

/// Whether a material's back faces are lit with the flipped normal. Culling is the
/// material's alone: a single-sided material's back faces are culled, whatever the
/// config, so only a double-sided one has back faces to light. They get the flipped
/// normal when the config's two_sided is true, the front normal when it is false (GL's
/// GL_LIGHT_MODEL_TWO_SIDE), and glTF's rule, the flipped normal, when it is unset.
inline bool lit_two_sided(std::optional<bool> config_two_sided, bool double_sided) {
    return double_sided && config_two_sided.value_or(true);
}

struct RenderPlan {
    int width = 0, height = 0;
    glm::vec4 background{0.0f};  ///< premultiplied by its alpha
    ViewSetup view;
    ShadingMode shading = ShadingMode::phong;
    Brdf brdf = Brdf::classic;
    /// The environment's light (core/jobs/job.cpp prepares it when the config names a
    /// map): a_global under classic, both lobes' indirect light under gltf.
    std::shared_ptr<const Environment> environment;
    bool environment_background = false;  ///< drawn where no surface is (the plan's background is then clear)
    bool gl_compat = false;               ///< GL 2.1's clamping and Mesa's fog (see Config::gl_compat)
    std::optional<bool> two_sided;        ///< the config's GL_LIGHT_MODEL_TWO_SIDE (see lit_two_sided)
    FlatSource flat_source = FlatSource::face;
    Precision precision = Precision::single;
    KernelChoice kernel = KernelChoice::automatic;
    int samples = 1;
    bool aovs = false;  ///< write the per-term and geometry images
    FogSettings fog;
    TransparencySort transparency_sort = TransparencySort::triangle;
    BlendMode blend = BlendMode::over;
    std::vector<Light> lights;
    std::string light_source;   ///< where the lights came from
    LightSet<float> lights_f;   ///< the lights grouped by type, for float shading
    LightSet<double> lights_d;  ///< and for the float64 reference
    LightingParams<float> params;
    LightingParams<double> params_d;
    Features features;
    /// The specular model the specialised kernels evaluate: the config's, or none when
    /// no drawn light and material can make a highlight (Features::specular).
    SpecularModel specular = SpecularModel::none;
    /// Per Scene::textures: whether the kernel samples it (the job decodes only these).
    std::vector<bool> textures_read;
    int threads = 1;
    RenderProgress* progress = nullptr;  ///< when set, counts the tiles shaded
    double light_scale = 1.0;            ///< applied to the file's photometric lights
    std::vector<std::string> warnings;
    /// What the scene uses and this render leaves out (the scene's own list, then
    /// the plan's: normal maps in per-vertex modes, maps under gl_compat, ...).
    std::vector<Scene::Ignored> ignored;
};

/// The lighting part of a per-pixel kernel's name: the specular model ('_' for '-') and
/// the viewer, "blinn_infinite", or "nospec" (the viewer then does not matter).
std::string kernel_lighting_name(SpecularModel model, bool local_viewer);

/// Decides the plan. Throws InputError for choices the scene cannot satisfy.
RenderPlan make_plan(const Scene& scene, const Config& config);

nlohmann::json features_json(const Features& f);

}  // namespace shade
