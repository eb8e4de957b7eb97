// Whole renders against closed forms: a UV sphere lit by a directional and a
// point light, compared pixel by pixel with the brief's equation evaluated in
// float64 at the point of the mesh the pixel's ray hits.
#include "core/render.h"

#include <cmath>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include "core/plan.h"

namespace shade {
namespace {

using D3 = glm::dvec3;

Primitive uv_sphere(int segments, int rings, float radius) {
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
            // Counter-clockwise seen from outside.
            if (r != 0) p.indices.insert(p.indices.end(), {a, c, b});
            if (r != rings - 1) p.indices.insert(p.indices.end(), {b, c, d});
        }
    }
    return p;
}

Scene sphere_scene(const Material& material) {
    Scene scene;
    scene.path = "sphere";
    scene.primitives.push_back(uv_sphere(64, 32, 1.0f));
    scene.primitives[0].material = 0;
    scene.materials.push_back(material);
    scene.meshes.push_back({"sphere", {0}});
    scene.instances.push_back({0, 0, glm::mat4(1.0f)});
    scene.world_bounds = compute_world_bounds(scene);
    return scene;
}

struct Hit {
    D3 position, normal;
};

/// Ray against every triangle (Möller–Trumbore in double); the nearest hit with
/// the vertex normals interpolated by its barycentrics and renormalised.
std::optional<Hit> trace(const Primitive& p, const D3& origin, const D3& dir) {
    double best = std::numeric_limits<double>::infinity();
    std::optional<Hit> hit;
    for (std::size_t t = 0; t < p.indices.size(); t += 3) {
        const D3 v0(p.positions[p.indices[t]]), v1(p.positions[p.indices[t + 1]]), v2(p.positions[p.indices[t + 2]]);
        const D3 e1 = v1 - v0, e2 = v2 - v0;
        const D3 q = glm::cross(dir, e2);
        const double det = glm::dot(e1, q);
        if (std::abs(det) < 1e-18) continue;
        const D3 s = origin - v0;
        const double u = glm::dot(s, q) / det;
        const D3 r = glm::cross(s, e1);
        const double v = glm::dot(dir, r) / det;
        const double dist = glm::dot(e2, r) / det;
        if (u < 0 || v < 0 || u + v > 1 || dist <= 0 || dist >= best) continue;
        best = dist;
        const D3 n = (1 - u - v) * D3(p.normals[p.indices[t]]) + u * D3(p.normals[p.indices[t + 1]]) +
                     v * D3(p.normals[p.indices[t + 2]]);
        hit = Hit{origin + dist * dir, glm::normalize(n)};
    }
    return hit;
}

/// The brief's equation, written out here independently of core/shading.h.
D3 reference_colour(const Hit& h, const Material& m, const std::vector<Light>& lights, const D3& global_ambient,
                    const D3& eye, double shininess) {
    D3 c = D3(m.emission) + global_ambient * D3(m.ambient);
    const D3 v = glm::normalize(eye - h.position);
    for (const Light& light : lights) {
        D3 l;
        double atten = 1.0;
        if (light.type == LightType::directional) {
            l = -glm::normalize(D3(light.direction));
        } else {
            const D3 to = D3(light.position) - h.position;
            const double d = glm::length(to);
            l = to / d;
            atten = 1.0 / (light.constant + light.linear * d + light.quadratic * d * d);
        }
        const double n_dot_l = glm::dot(h.normal, l);
        c += atten * D3(light.ambient) * D3(m.ambient);
        if (n_dot_l > 0) {
            c += atten * n_dot_l * D3(light.diffuse) * D3(m.diffuse);
            const D3 half = glm::normalize(l + v);
            c += atten * std::pow(std::max(glm::dot(h.normal, half), 0.0), shininess) * D3(light.specular) * D3(m.specular);
        }
    }
    return c;
}

TEST(Render, SphereMatchesClosedFormPerPixel) {
    Material m;
    m.name = "sphere";
    m.ambient = glm::vec3(0.2f, 0.1f, 0.1f);
    m.diffuse = glm::vec3(0.7f, 0.5f, 0.3f);
    m.specular = glm::vec3(0.5f);
    m.emission = glm::vec3(0.01f, 0.0f, 0.02f);
    m.shininess = 40.0f;
    const Scene scene = sphere_scene(m);

    Config config;
    config.width = 160;
    config.height = 120;
    config.camera.eye = glm::vec3(0.3f, 0.4f, 4.0f);
    config.camera.target = glm::vec3(0.0f);
    config.camera.fov_y_deg = 40.0f;
    config.shading = ShadingMode::phong;
    config.specular = SpecularModel::blinn;
    config.local_viewer = true;
    config.global_ambient = glm::vec3(0.1f);
    Light sun;
    sun.type = LightType::directional;
    sun.direction = glm::normalize(glm::vec3(-1.0f, -0.5f, -1.0f));
    sun.ambient = glm::vec3(0.05f);
    sun.diffuse = glm::vec3(0.8f, 0.8f, 0.7f);
    sun.specular = glm::vec3(1.0f);
    Light bulb;
    bulb.type = LightType::point;
    bulb.position = glm::vec3(2.0f, 1.0f, 2.0f);
    bulb.diffuse = glm::vec3(0.3f, 0.4f, 0.9f);
    bulb.specular = glm::vec3(0.6f);
    bulb.constant = 1.0f;
    bulb.linear = 0.1f;
    bulb.quadratic = 0.05f;
    config.lights = {sun, bulb};
    config.threads = 2;

    const RenderPlan plan = make_plan(scene, config);
    const RenderResult result = render(scene, plan);
    const glm::dmat4 world_from_clip = glm::inverse(glm::dmat4(plan.view.clip_from_world));

    int checked = 0;
    double worst = 0.0;
    for (int y = 10; y < config.height; y += 9) {
        for (int x = 10; x < config.width; x += 9) {
            const double ndc_x = (x + 0.5) / config.width * 2.0 - 1.0;
            const double ndc_y = 1.0 - (y + 0.5) / config.height * 2.0;
            const glm::dvec4 near = world_from_clip * glm::dvec4(ndc_x, ndc_y, -1.0, 1.0);
            const glm::dvec4 far = world_from_clip * glm::dvec4(ndc_x, ndc_y, 1.0, 1.0);
            const D3 origin = D3(near) / near.w;
            const D3 dir = glm::normalize(D3(far) / far.w - origin);
            const auto hit = trace(scene.primitives[0], origin, dir);
            const glm::vec4 pixel = result.beauty.at(x, y);
            if (!hit) {
                EXPECT_EQ(pixel, config.background) << x << "," << y;
                continue;
            }
            // Skip the silhouette, where the ray and the rasteriser may disagree on coverage.
            if (glm::dot(hit->normal, -dir) < 0.1) continue;
            const D3 expected = reference_colour(*hit, m, config.lights, D3(config.global_ambient), D3(*config.camera.eye), m.shininess);
            for (int c = 0; c < 3; ++c) worst = std::max(worst, std::abs(double(pixel[c]) - expected[c]));
            EXPECT_NEAR(pixel.r, expected.r, 1e-4) << x << "," << y;
            EXPECT_NEAR(pixel.g, expected.g, 1e-4) << x << "," << y;
            EXPECT_NEAR(pixel.b, expected.b, 1e-4) << x << "," << y;
            ++checked;
        }
    }
    EXPECT_GE(checked, 50);
    RecordProperty("max_abs_error", std::to_string(worst));
}

TEST(Render, ImageIsIdenticalForOneTwoAndEightThreads) {
    Material m;
    m.diffuse = glm::vec3(0.6f);
    m.specular = glm::vec3(0.4f);
    m.shininess = 20.0f;
    const Scene scene = sphere_scene(m);
    Config config;
    config.width = 200;
    config.height = 150;
    std::vector<Image> images;
    for (int threads : {1, 2, 8}) {
        config.threads = threads;
        images.push_back(render(scene, make_plan(scene, config)).beauty);
    }
    EXPECT_EQ(images[0].pixels, images[1].pixels);
    EXPECT_EQ(images[0].pixels, images[2].pixels);
}

TEST(Render, BackgroundWhereNothingIsDrawn) {
    Scene scene;
    scene.path = "empty";
    Config config;
    config.width = 8;
    config.height = 4;
    config.background = glm::vec4(0.1f, 0.2f, 0.3f, 1.0f);
    const RenderResult r = render(scene, make_plan(scene, config));
    for (const glm::vec4& p : r.beauty.pixels) EXPECT_EQ(p, config.background);
}

}  // namespace
}  // namespace shade
