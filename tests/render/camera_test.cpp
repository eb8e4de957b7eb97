#include "core/render/camera.h"

#include <gtest/gtest.h>

#include "core/util/error.h"

namespace shade {
namespace {

Scene unit_cube_bounds() {
    Scene s;
    s.path = "s.gltf";
    s.world_bounds.extend(glm::vec3(-1.0f));
    s.world_bounds.extend(glm::vec3(1.0f));
    return s;
}

TEST(Camera, LookAtFromConfig) {
    CameraSettings c;
    c.eye = glm::vec3(0, 0, 5);
    c.target = glm::vec3(0, 0, 0);
    const ViewSetup v = resolve_camera(unit_cube_bounds(), c, 2.0f);
    EXPECT_EQ(v.source, "config");
    EXPECT_NEAR(glm::distance(v.forward, glm::vec3(0, 0, -1)), 0.0f, 1e-6f);
    // The target projects to the centre of the image.
    const glm::dvec4 clip = v.clip_from_world * glm::dvec4(0, 0, 0, 1);
    EXPECT_NEAR(clip.x / clip.w, 0.0f, 1e-6f);
    EXPECT_NEAR(clip.y / clip.w, 0.0f, 1e-6f);
    // The near and far planes fitted to the bounds hold the whole cube.
    EXPECT_LT(v.znear, 5.0f - std::sqrt(3.0f));
    EXPECT_GT(v.zfar, 5.0f + std::sqrt(3.0f));
}

TEST(Camera, DefaultFramingSeesTheWholeScene) {
    const ViewSetup v = resolve_camera(unit_cube_bounds(), CameraSettings{}, 16.0f / 9.0f);
    EXPECT_EQ(v.source, "default framing");
    for (int i = 0; i < 8; ++i) {
        const glm::vec3 corner((i & 1) ? 1 : -1, (i & 2) ? 1 : -1, (i & 4) ? 1 : -1);
        const glm::dvec4 clip = v.clip_from_world * glm::dvec4(corner, 1);
        EXPECT_LE(std::abs(clip.x / clip.w), 1.0f);
        EXPECT_LE(std::abs(clip.y / clip.w), 1.0f);
        EXPECT_LE(std::abs(clip.z / clip.w), 1.0f);
    }
}

TEST(Camera, UnknownGltfCameraNameIsAnError) {
    CameraSettings c;
    c.gltf_camera = "Main";
    try {
        resolve_camera(unit_cube_bounds(), c, 1.0f);
        FAIL();
    } catch (const InputError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "camera.gltf_camera: no camera named or numbered 'Main' in s.gltf (it has none)");
    }
}

TEST(Camera, GltfCameraLooksDownItsMinusZ) {
    Scene s = unit_cube_bounds();
    Camera cam;
    cam.name = "side";
    cam.world_from_camera =
        glm::mat4(glm::vec4(0, 0, -1, 0), glm::vec4(0, 1, 0, 0), glm::vec4(1, 0, 0, 0), glm::vec4(5, 0, 0, 1));
    s.cameras.push_back(cam);
    const ViewSetup v = resolve_camera(s, CameraSettings{}, 1.0f);
    EXPECT_EQ(v.source, "gltf camera 'side'");
    EXPECT_NEAR(glm::distance(v.forward, glm::vec3(-1, 0, 0)), 0.0f, 1e-6f);
    EXPECT_EQ(v.eye, glm::vec3(5, 0, 0));
}

}  // namespace
}  // namespace shade
