// The camera a render uses: from the config's look-at, a glTF camera, or a
// default that frames the scene's bounds — in that order of precedence.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "core/config/config.h"
#include "core/scene/scene.h"

namespace shade {

struct ViewSetup {
    std::string source;  ///< "config", "gltf camera 'name'" or "default framing"
    Projection projection = Projection::perspective;
    // In double: with near/far ratios of 1e-7 a float projection matrix alone would
    // push surfaces near the far plane through it.
    glm::dmat4 view_from_world{1.0};
    glm::dmat4 clip_from_view{1.0};
    glm::dmat4 clip_from_world{1.0};       ///< clip_from_view · view_from_world
    glm::vec3 eye{0.0f};                   ///< camera position in the world
    glm::vec3 forward{0.0f, 0.0f, -1.0f};  ///< unit viewing direction in the world
    float znear = 0.1f, zfar = 100.0f;     ///< zfar 0: infinite
    float yfov = 0.0f;                     ///< perspective, radians
    float ortho_height = 0.0f;             ///< orthographic: half the view volume's height
};

/// Resolves the camera for an image of the given aspect ratio (width / height).
/// Throws InputError when `gltf_camera` names no camera of the scene.
ViewSetup resolve_camera(const Scene& scene, const CameraSettings& settings, float aspect);

}  // namespace shade
