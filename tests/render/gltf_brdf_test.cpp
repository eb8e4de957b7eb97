// Renders with `shading.brdf: gltf` and with an environment, against closed forms
// written out here, independently of core/lighting/brdf.h and environment.h: the
// specification's Appendix B at each pixel's traced hit point, the white furnace, and the
// lecture's ambient as the special case of a uniform environment.
#include <algorithm>
#include <array>
#include <cmath>
#include <memory>
#include <numbers>

#include <gtest/gtest.h>

#include "core/lighting/environment.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/meshes.h"
#include "core/util/error.h"
#include "tests/render/closed_form.h"

namespace shade {
namespace {

using test::D3;
constexpr double half_turn = std::numbers::pi;  // not `pi`: brdf_test.cpp, in one unity file with this one, has it

struct GltfCase {
    const char* name;
    glm::vec3 base;
    float metallic, roughness;
};

/// glTF 2.0 Appendix B in float64: f·E·(n·l) for one light, v toward the eye.
D3 appendix_b(const D3& n, const D3& v, const D3& l, const GltfCase& m, const D3& strength) {
    const double nl = glm::dot(n, l);
    if (nl <= 0) return D3(0.0);
    const double nv = std::max(glm::dot(n, v), 1e-4);
    const D3 h = glm::normalize(l + v);
    const double nh = std::max(glm::dot(n, h), 0.0), vh = std::max(glm::dot(v, h), 0.0);
    const double a = double(m.roughness) * m.roughness, a2 = std::max(a * a, 1e-8);
    const double d = a2 / (half_turn * std::pow(nh * nh * (a2 - 1.0) + 1.0, 2.0));
    const double vis =
        0.5 / (nl * std::sqrt(nv * nv * (1 - a * a) + a * a) + nv * std::sqrt(nl * nl * (1 - a * a) + a * a));
    const double fc = std::pow(1.0 - vh, 5.0);
    D3 out;
    for (int c = 0; c < 3; ++c) {
        const double base = m.base[c];
        const double f_dielectric = 0.04 + 0.96 * fc, f_metal = base + (1.0 - base) * fc;
        const double dielectric = (1.0 - f_dielectric) * base / half_turn + f_dielectric * d * vis;
        const double metal = f_metal * d * vis;
        out[c] = ((1.0 - m.metallic) * dielectric + m.metallic * metal) * strength[c] * nl;
    }
    return out;
}

Material gltf_material(const GltfCase& c) {
    GltfMaterialInputs in;
    in.base_color = glm::vec4(c.base, 1.0f);
    in.metallic = c.metallic;
    in.roughness = c.roughness;
    Material m = material_from_gltf(in);
    m.name = c.name;
    return m;
}

Light directional(glm::vec3 direction, glm::vec3 strength) {
    Light l;
    l.type = LightType::directional;
    l.direction = glm::normalize(direction);
    l.diffuse = l.specular = strength;
    return l;
}

Config sphere_config() {
    Config config;
    config.width = 160;
    config.height = 120;
    config.camera.eye = glm::vec3(0.3f, 1.0f, 3.5f);
    config.camera.target = glm::vec3(0.0f);
    config.camera.fov_y_deg = 40.0f;
    config.brdf = Brdf::gltf;
    config.threads = 2;
    return config;
}

class GltfSphere : public ::testing::TestWithParam<GltfCase> {};

// Two directional lights on a sphere: every sampled pixel is Appendix B at its hit point
// with the interpolated normal, within 2e-3.
TEST_P(GltfSphere, MatchesAppendixBInFloat64) {
    const GltfCase& c = GetParam();
    const Scene scene = scene_of(make_uv_sphere(96, 48, 1.0f), gltf_material(c));
    Config config = sphere_config();
    config.lights = {directional({-1.0f, -0.6f, -1.0f}, {2.0f, 1.9f, 1.7f}),
                     directional({1.0f, -0.2f, -0.5f}, {0.4f, 0.5f, 0.9f})};
    // The SIMD kernel (the default) and the scalar one, which is its reference.
    for (const KernelChoice kernel : {KernelChoice::automatic, KernelChoice::generic}) {
        config.kernel = kernel;
        const RenderPlan plan = make_plan(scene, config);
        const RenderResult result = render(scene, plan);
        EXPECT_EQ(result.stats.kernel, kernel == KernelChoice::automatic ? "simd_gltf" : "generic_gltf");
        const test::Comparison cmp = test::compare_pixels(
            scene, config, result, plan,
            [&](const test::Hit& h) {
                const D3 v = glm::normalize(D3(*config.camera.eye) - h.position);
                D3 sum(0.0);
                for (const Light& l : config.lights) sum += appendix_b(h.normal, v, -D3(l.direction), c, D3(l.diffuse));
                return sum;
            },
            2e-3);
        EXPECT_GT(cmp.checked, 100);
        std::printf("%s, %s: %d pixels, worst |difference| %.2e\n", c.name, result.stats.kernel.c_str(), cmp.checked,
                    cmp.worst);
    }
}

INSTANTIATE_TEST_SUITE_P(Brdf, GltfSphere,
                         ::testing::Values(GltfCase{"dielectric_roughness_0_5", {0.8f, 0.3f, 0.2f}, 0.0f, 0.5f},
                                           GltfCase{"metal_roughness_0_3", {0.95f, 0.7f, 0.4f}, 1.0f, 0.3f},
                                           GltfCase{"rough_dielectric_roughness_1", {0.3f, 0.6f, 0.9f}, 0.0f, 1.0f}),
                         [](const ::testing::TestParamInfo<GltfCase>& p) { return std::string(p.param.name); });

std::shared_ptr<const Environment> uniform_environment(glm::vec3 radiance) {
    EquirectImage image;
    image.width = 64;
    image.height = 32;
    image.texels.assign(64 * 32, radiance);
    EnvironmentOptions options;
    options.specular_samples = 16;
    return std::make_shared<const Environment>(image, options);
}

/// The split sum's (A + B) for a white metal, integrated here with many samples: what a
/// furnace of radiance 1 returns (the single-scattering GGX loses the rest).
double white_metal_albedo(double n_dot_v, double roughness) {
    const D3 v(std::sqrt(1.0 - n_dot_v * n_dot_v), 0.0, n_dot_v);
    const double a = roughness * roughness;
    const int n = 1 << 16;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
        // Stratified GGX half vectors (phi by golden ratio, cos θ by inversion).
        const double u = (i + 0.5) / n, w = std::fmod(i * 0.6180339887498949, 1.0);
        const double cos_t = std::sqrt((1 - u) / (1 + (a * a - 1) * u)), sin_t = std::sqrt(1 - cos_t * cos_t);
        const D3 h(sin_t * std::cos(2 * half_turn * w), sin_t * std::sin(2 * half_turn * w), cos_t);
        const D3 l = 2.0 * glm::dot(v, h) * h - v;
        if (l.z <= 0) continue;
        const double nl = l.z, vh = glm::dot(v, h);
        const double vis = 0.5 / (nl * std::sqrt(n_dot_v * n_dot_v * (1 - a * a) + a * a) +
                                  n_dot_v * std::sqrt(nl * nl * (1 - a * a) + a * a));
        sum += vis * 4.0 * nl * vh / h.z;
    }
    return sum / n;
}

/// white_metal_albedo on 129 even steps of sqrt(n·v), read linearly: the albedo is smooth
/// in sqrt(n·v) (the interpolation is off by < 4e-4 down to grazing, far inside the test's
/// 0.02), and 65536 samples a pixel made this test 10 s under the sanitizers.
class WhiteMetalAlbedoTable {
public:
    explicit WhiteMetalAlbedoTable(double roughness) {
        for (int i = 0; i <= steps; ++i) {
            const double s = double(i) / steps;
            values_[i] = white_metal_albedo(std::max(s * s, 1e-6), roughness);
        }
    }
    double operator()(double n_dot_v) const {
        const double x = std::sqrt(std::clamp(n_dot_v, 0.0, 1.0)) * steps;
        const int i = std::min(int(x), steps - 1);
        return values_[i] + (x - i) * (values_[i + 1] - values_[i]);
    }

private:
    static constexpr int steps = 128;
    std::array<double, steps + 1> values_{};
};

TEST(Furnace, AWhiteMirrorMetalInAUniformEnvironmentIsOneEverywhereAndRougherOnesLoseWhatGgxLoses) {
    for (float roughness : {0.0f, 0.5f, 1.0f}) {
        const GltfCase white{"white_metal", {1.0f, 1.0f, 1.0f}, 1.0f, roughness};
        const Scene scene = scene_of(make_uv_sphere(96, 48, 1.0f), gltf_material(white));
        Config config = sphere_config();
        config.scene_lights = SceneLights::replace;  // no lights: the environment alone
        RenderPlan plan = make_plan(scene, config);
        plan.environment = uniform_environment(glm::vec3(1.0f));
        const RenderResult result = render(scene, plan);
        const WhiteMetalAlbedoTable albedo(roughness);
        double low = 10, high = 0;
        const test::Comparison cmp = test::compare_pixels(
            scene, config, result, plan,
            [&](const test::Hit& h) {
                const double nv = glm::dot(h.normal, glm::normalize(D3(*config.camera.eye) - h.position));
                const double expected = roughness == 0.0f ? 1.0 : albedo(nv);
                low = std::min(low, expected);
                high = std::max(high, expected);
                return D3(expected);
            },
            0.02);
        EXPECT_GT(cmp.checked, 100);
        std::printf("furnace, roughness %.1f: the white metal returns %.3f to %.3f (worst |difference| %.3f)\n",
                    roughness, low, high, cmp.worst);
    }
}

TEST(Furnace, TheClassicModelInAUniformEnvironmentIsItsAmbient) {
    // The lecture's ambient term is the special case: a uniform environment of radiance L
    // lights a classic material as `ambient: L` does.
    Material m;
    m.name = "classic";
    m.ambient = glm::vec3(0.6f, 0.4f, 0.3f);
    m.diffuse = glm::vec3(0.5f);
    m.specular = glm::vec3(0.3f);
    m.shininess = 20.0f;
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), m);
    const glm::vec3 radiance(0.3f, 0.25f, 0.1f);
    for (ShadingMode mode : {ShadingMode::phong, ShadingMode::gouraud, ShadingMode::flat}) {
        Config config = sphere_config();
        config.brdf = Brdf::classic;
        config.shading = mode;
        config.lights = {directional({-1.0f, -0.6f, -1.0f}, {0.8f, 0.8f, 0.8f})};
        Config with_ambient = config;
        with_ambient.global_ambient = radiance;
        RenderPlan plan = make_plan(scene, config);
        plan.environment = uniform_environment(radiance);
        const Image lit = render(scene, plan).beauty;
        const Image ambient = render(scene, make_plan(scene, with_ambient)).beauty;
        double worst = 0.0;
        for (std::size_t i = 0; i < lit.pixels.size(); ++i) {
            for (int c = 0; c < 4; ++c)
                worst = std::max(worst, double(std::abs(lit.pixels[i][c] - ambient.pixels[i][c])));
        }
        EXPECT_LE(worst, 1e-5) << to_string(mode);
    }
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(GltfBrdf, TheAovsSumToTheBeautyWithTheEnvironmentAsTheAmbientTerm) {
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), gltf_material({"gold", {1.0f, 0.8f, 0.3f}, 0.7f, 0.4f}));
    Config config = sphere_config();
    config.lights = {directional({-1.0f, -0.6f, -1.0f}, {1.5f, 1.5f, 1.5f})};
    config.samples = 4;
    RenderPlan plan = make_plan(scene, config);
    plan.aovs = true;
    plan.environment = uniform_environment(glm::vec3(0.4f, 0.5f, 0.6f));
    const RenderResult r = render(scene, plan);
    ASSERT_TRUE(r.aovs);
    double worst = 0.0, environment = 0.0;
    for (std::size_t i = 0; i < r.beauty.pixels.size(); ++i) {
        const AovImages& a = *r.aovs;
        const glm::vec3 sum = glm::vec3(a.emission.pixels[i] + a.ambient.pixels[i] + a.diffuse.pixels[i] +
                                        a.specular.pixels[i] + a.fog.pixels[i]) +
                              (1.0f - a.coverage[i]) * glm::vec3(plan.background);
        for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(sum[c] - r.beauty.pixels[i][c])));
        environment += a.ambient.pixels[i].g;
    }
    EXPECT_LE(worst, 1e-5);
    EXPECT_GT(environment, 0.0);  // the environment's light is the ambient AOV
}

TEST(GltfBrdf, WhatTheBrdfCannotTakeIsRefusedWithTheReason) {
    const Scene scene = scene_of(make_uv_sphere(8, 4, 1.0f), gltf_material({"m", {1, 1, 1}, 0.0f, 0.5f}));
    auto refusal = [&](const char* yaml) {
        try {
            (void)make_plan(scene, parse_config(yaml, "c.yaml"));
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string("accepted");
    };
    EXPECT_EQ(refusal("gl_compat: true\nshading: {brdf: gltf}\n"),
              "c.yaml: gl_compat: shading.brdf gltf is no OpenGL 2.1 model (use brdf classic)");
    EXPECT_EQ(refusal("shading: {brdf: gltf, mode: gouraud}\n"),
              "shading.mode gouraud: shading.brdf gltf is evaluated per pixel; flat and Gouraud shading light with the "
              "classic model (use shading.mode phong, or brdf classic)");
    EXPECT_EQ(refusal("gl_compat: true\nenvironment: {map: x.exr}\n"),
              "c.yaml: gl_compat: an environment map is no OpenGL 2.1 light (remove environment)");
    EXPECT_EQ(refusal("shading: {brdf: gltf}\n"), "accepted");
}

}  // namespace
}  // namespace shade
