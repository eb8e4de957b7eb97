// The lighting config: one schema, read from YAML or JSON (chosen by the file's
// extension). Every key is checked: an unknown key, a wrong type or an
// out-of-range value is an InputError naming the file, the place and what was
// expected. See configs/shade-config.schema.json for the schema.
#pragma once

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/colour.h"
#include "core/lights.h"
#include "core/scene.h"
#include "core/shading_model.h"

namespace shade {


/// What happens to the glTF file's own KHR_lights_punctual lights.
enum class SceneLights {
    automatic,  ///< config lights replace them when the config has any, else they are used
    keep,       ///< only the file's lights (the config's `lights` must be empty)
    replace,    ///< only the config's lights
    add,        ///< both
};

struct CameraSettings {
    std::optional<glm::vec3> eye, target, up;
    std::optional<float> fov_y_deg, znear, zfar;
    std::optional<Projection> projection;
    std::optional<float> ortho_height;  ///< half height of the view volume
    std::optional<std::string> gltf_camera;  ///< use the glTF camera with this name
    bool frame_scene = false;                ///< ignore glTF cameras: frame the scene's bounds
};

struct MaterialOverride {
    std::optional<glm::vec3> ambient, diffuse, specular, emission;
    std::optional<float> shininess, alpha;
    std::optional<bool> double_sided;
    std::optional<ShadingMode> shading;
};

struct OutputSettings {
    std::optional<std::filesystem::path> hdr;      ///< EXR
    std::optional<std::filesystem::path> display;  ///< PNG (or any 8-bit format OIIO writes)
    DisplayTransform transform;
};

struct Config {
    std::filesystem::path source;  ///< the file read, empty for the built-in default

    int width = 960;
    int height = 540;
    glm::vec4 background{0.02f, 0.02f, 0.02f, 1.0f};
    int samples = 1;  ///< per pixel, a square number; resolved in linear light

    CameraSettings camera;

    ShadingMode shading = ShadingMode::phong;
    SpecularModel specular = SpecularModel::blinn;
    bool local_viewer = true;
    bool two_sided = false;
    FlatSource flat_source = FlatSource::face;
    Precision precision = Precision::single;
    KernelChoice kernel = KernelChoice::automatic;

    glm::vec3 global_ambient{0.2f};  ///< GL's default light-model ambient

    std::vector<Light> lights;
    SceneLights scene_lights = SceneLights::automatic;

    std::map<std::string, MaterialOverride> materials;

    OutputSettings output;
    int threads = 0;  ///< 0: one per hardware thread
};

/// Reads a config file (.yaml, .yml or .json). Throws InputError.
Config load_config(const std::filesystem::path& path);

/// Parses config text; `name` (whose extension picks YAML or JSON) is used in messages.
Config parse_config(const std::string& text, const std::filesystem::path& name);

ShadingMode parse_shading_mode(const std::string& text);      ///< throws InputError
SpecularModel parse_specular_model(const std::string& text);  ///< throws InputError
const char* to_string(SceneLights mode);

/// Whether n is an accepted samples-per-pixel count (1, 4, 9, ..., 256).
bool valid_sample_count(int n);

/// Applies the config's material overrides (by glTF material name) to the scene.
/// Returns a warning for every override that names no material of the scene.
std::vector<std::string> apply_material_overrides(const Config& config, Scene& scene);

}  // namespace shade
