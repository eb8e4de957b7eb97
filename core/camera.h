// The camera a render uses: from the config's look-at, a glTF camera, or a
// default that frames the scene's bounds — in that order of precedence.
#pragma once

#include <string>

#include <glm/glm.hpp>

#include "core/config.h"
#include "core/scene.h"

namespace shade {

struct ViewSetup {
    std::string source;  ///< "config", "gltf camera 'name'" or "default framing"
    Projection projection = Projection::perspective;
    glm::mat4 view_from_world{1.0f};
    glm::mat4 clip_from_view{1.0f};
    glm::mat4 clip_from_world{1.0f};  ///< clip_from_view · view_from_world
    glm::vec3 eye{0.0f};              ///< camera position in the world
    glm::vec3 forward{0.0f, 0.0f, -1.0f};  ///< unit viewing direction in the world
    float znear = 0.1f, zfar = 100.0f;     ///< zfar 0: infinite
    float yfov = 0.0f;                     ///< perspective, radians
};

/// Resolves the camera for an image of the given aspect ratio (width / height).
/// Throws InputError when `gltf_camera` names no camera of the scene.
ViewSetup resolve_camera(const Scene& scene, const CameraSettings& settings, float aspect);

}  // namespace shade
