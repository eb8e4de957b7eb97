// Light sources of the classic model: directional, point and spot, with GL's
// per-light ambient/diffuse/specular colours. Positions and directions are in
// world space.
#pragma once

#include <string>

#include <glm/glm.hpp>

namespace shade {

enum class LightType { directional, point, spot };

/// How a positional light falls off with distance d.
enum class Falloff {
    polynomial,      ///< GL: 1 / (constant + linear·d + quadratic·d²)
    inverse_square,  ///< physical 1/d², windowed by `range` as glTF recommends
};

/// Spot cone: GL's exponent and cut-off, or glTF's smooth inner/outer cone.
enum class SpotShape { gl_exponent, smooth_cone };

/// Which lights a render uses: the config's, the glTF file's KHR_lights_punctual lights, or both.
enum class SceneLights {
    automatic,  ///< config lights replace the file's when the config has any, else the file's are used
    keep,       ///< only the file's lights (the config's `lights` must be empty)
    replace,    ///< only the config's lights
    add,        ///< both
};

struct Light {
    std::string name;
    LightType type = LightType::directional;
    glm::vec3 position{0.0f};
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  ///< the way the light travels (unit)
    glm::vec3 ambient{0.0f};
    glm::vec3 diffuse{1.0f};
    glm::vec3 specular{1.0f};

    Falloff falloff = Falloff::polynomial;
    float constant = 1.0f, linear = 0.0f, quadratic = 0.0f;
    float range = 0.0f;  ///< inverse_square only; 0: unbounded

    SpotShape spot_shape = SpotShape::gl_exponent;
    float spot_exponent = 0.0f;
    float spot_cutoff_deg = 180.0f;  ///< GL: 180 means no cone
    float inner_cone = 0.0f;         ///< radians, smooth_cone
    float outer_cone = 0.7853982f;   ///< radians, smooth_cone

    /// A KHR_lights_punctual light: its colours carry the file's intensity in candela
    /// (lux for directional), which the plan converts by its light scale.
    bool photometric = false;

    bool positional() const { return type != LightType::directional; }
};

const char* to_string(LightType type);

}  // namespace shade
