#include "core/scene/meshes.h"

#include <cmath>
#include <numbers>

namespace shade {

Primitive make_uv_sphere(int segments, int rings, float radius) {
    Primitive p;
    p.name = "sphere/0";
    for (int r = 0; r <= rings; ++r) {
        const double theta = std::numbers::pi * r / rings;
        for (int s = 0; s <= segments; ++s) {
            const double phi = 2 * std::numbers::pi * s / segments;
            const glm::vec3 n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                              float(-std::sin(theta) * std::sin(phi)));
            p.positions.push_back(n * radius);
            p.normals.push_back(n);
        }
    }
    const int row = segments + 1;
    for (int r = 0; r < rings; ++r) {
        for (int s = 0; s < segments; ++s) {
            const std::uint32_t a = std::uint32_t(r * row + s), b = a + 1, c = a + std::uint32_t(row), d = c + 1;
            // The rings at the poles are fans: their degenerate halves are left out.
            if (r != 0) p.indices.insert(p.indices.end(), {a, c, b});
            if (r != rings - 1) p.indices.insert(p.indices.end(), {b, c, d});
        }
    }
    return p;
}

Primitive make_torus(int segments, int sides, float ring_radius, float tube_radius) {
    Primitive p;
    p.name = "torus/0";
    for (int i = 0; i <= segments; ++i) {
        const double u = 2 * std::numbers::pi * i / segments;
        const glm::dvec3 centre(ring_radius * std::cos(u), 0.0, -ring_radius * std::sin(u));
        for (int j = 0; j <= sides; ++j) {
            const double v = 2 * std::numbers::pi * j / sides;
            const glm::dvec3 n(std::cos(v) * std::cos(u), std::sin(v), -std::cos(v) * std::sin(u));
            p.positions.push_back(glm::vec3(centre + double(tube_radius) * n));
            p.normals.push_back(glm::vec3(n));
        }
    }
    const int row = sides + 1;
    for (int i = 0; i < segments; ++i) {
        for (int j = 0; j < sides; ++j) {
            const std::uint32_t a = std::uint32_t(i * row + j), b = a + 1, c = a + std::uint32_t(row), d = c + 1;
            p.indices.insert(p.indices.end(), {a, c, b, b, c, d});  // counter-clockwise seen from outside
        }
    }
    return p;
}

Scene scene_of(Primitive primitive, const Material& material) {
    Scene scene;
    scene.path = primitive.name;
    primitive.material = 0;
    scene.primitives.push_back(std::move(primitive));
    scene.materials.push_back(material);
    scene.meshes.push_back({"mesh", {0}});
    scene.instances.push_back({0, 0, glm::mat4(1.0f)});
    scene.world_bounds = compute_world_bounds(scene);
    return scene;
}

}  // namespace shade
