// The glTF BRDF (core/lighting/brdf.h) and the environment (core/lighting/environment.h)
// as pure functions: normalisation, limits and extremes against closed forms.
#include "core/lighting/brdf.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

#include "core/lighting/environment.h"

namespace shade {
namespace {

using D3 = glm::dvec3;
constexpr double pi = std::numbers::pi;

TEST(Brdf, TheGgxDistributionIsNormalisedOverTheHemisphere) {
    // ∫ D(h) (n·h) dω_h = 1, by the midpoint rule in θ (D depends on θ only).
    for (double alpha : {0.1, 0.3, 0.6, 1.0}) {
        const int n = 200000;
        double sum = 0.0;
        for (int i = 0; i < n; ++i) {
            const double theta = (i + 0.5) / n * (pi / 2);
            sum += ggx_distribution(std::cos(theta), alpha) * std::cos(theta) * std::sin(theta) * (pi / 2 / n) * 2 * pi;
        }
        EXPECT_NEAR(sum, 1.0, 1e-4) << alpha;
    }
}

TEST(Brdf, SmithVisibilityAndSchlickHaveTheirClosedFormsAtTheLimits) {
    // Head-on, G = 1: V = 1/(4 n·l n·v) = 1/4 for any roughness.
    for (double alpha : {0.0, 0.25, 1.0}) EXPECT_DOUBLE_EQ(smith_visibility(1.0, 1.0, alpha), 0.25);
    // α = 1: V = 0.5/(n·l + n·v).
    EXPECT_DOUBLE_EQ(smith_visibility(0.3, 0.8, 1.0), 0.5 / (0.3 + 0.8));
    EXPECT_EQ(smith_visibility(0.0, 0.0, 0.5), 0.0);  // no direction: no light, not NaN
    const D3 f0(0.04, 0.5, 1.0);
    EXPECT_EQ(schlick(f0, D3(1.0), 1.0), f0);
    EXPECT_EQ(schlick(f0, D3(1.0), 0.0), D3(1.0));
    EXPECT_NEAR(schlick(D3(0.04), D3(1.0), 0.5).x, 0.04 + 0.96 / 32.0, 1e-15);
}

TEST(Brdf, TheLobesAreAppendixBsWrittenOut) {
    PbrSurface<double> s;
    s.base = D3(0.8, 0.4, 0.2);
    s.metallic = 0.25;
    s.roughness = 0.6;
    const D3 n(0, 0, 1), v = glm::normalize(D3(0.3, 0.1, 1.0)), l = glm::normalize(D3(-0.4, 0.2, 1.0));
    const BrdfLobes<double> f = gltf_brdf(n, v, l, s);
    // By hand from the specification's formulas.
    const D3 h = glm::normalize(l + v);
    const double a = 0.36, a2 = a * a, nl = glm::dot(n, l), nv = glm::dot(n, v), nh = glm::dot(n, h),
                 vh = glm::dot(v, h);
    const double d = a2 / (pi * std::pow(nh * nh * (a2 - 1) + 1, 2));
    const double vis = 0.5 / (nl * std::sqrt(nv * nv * (1 - a2) + a2) + nv * std::sqrt(nl * nl * (1 - a2) + a2));
    const double m5 = std::pow(1 - vh, 5);
    for (int c = 0; c < 3; ++c) {
        const double fd = 0.04 + 0.96 * m5, fm = s.base[c] + (1 - s.base[c]) * m5;
        EXPECT_NEAR(f.diffuse[c], 0.75 * (1 - fd) * s.base[c] / pi * nl, 1e-15);
        EXPECT_NEAR(f.specular[c], (0.75 * fd + 0.25 * fm) * d * vis * nl, 1e-15);
    }
}

TEST(Brdf, ExtremesStayFinite) {
    PbrSurface<float> mirror;
    mirror.roughness = 0.0f;  // a mirror: GGX's delta, floored so a light's highlight is finite
    const glm::vec3 n(0, 0, 1), v(0, 0, 1);
    const BrdfLobes<float> head_on = gltf_brdf(n, v, n, mirror);
    EXPECT_TRUE(std::isfinite(head_on.specular.x)) << head_on.specular.x;
    EXPECT_GT(head_on.specular.x, 0.0f);
    // Grazing and back-facing light; a view below the surface.
    EXPECT_EQ(gltf_brdf(n, v, glm::vec3(1, 0, 0), mirror).specular, glm::vec3(0.0f));
    EXPECT_EQ(gltf_brdf(n, v, glm::vec3(0, 0, -1), mirror).diffuse, glm::vec3(0.0f));
    const BrdfLobes<float> below = gltf_brdf(n, glm::vec3(0, 0.6f, -0.8f), glm::normalize(glm::vec3(0, 1, 1)), mirror);
    EXPECT_TRUE(std::isfinite(below.specular.x) && std::isfinite(below.diffuse.x));
    // l = −v has no half vector: the normal stands in for it.
    PbrSurface<float> rough;
    rough.roughness = 1.0f;
    const BrdfLobes<float> opposite =
        gltf_brdf(n, glm::normalize(glm::vec3(1, 0, 1)), glm::normalize(glm::vec3(-1, 0, -1)), rough);
    EXPECT_EQ(opposite.specular, glm::vec3(0.0f));  // n·l < 0 there
    // A metal has no diffuse lobe; an unlit material reflects nothing.
    PbrSurface<float> metal;
    metal.metallic = 1.0f;
    EXPECT_EQ(gltf_brdf(n, v, glm::normalize(glm::vec3(0.2f, 0, 1)), metal).diffuse, glm::vec3(0.0f));
}

TEST(Brdf, AMaterialsInputsAndTexelsMakeTheSurface) {
    GltfMaterialInputs in;
    in.base_color = glm::vec4(0.5f, 0.6f, 0.7f, 0.8f);
    in.metallic = 0.5f;
    in.roughness = 0.8f;
    in.emissive = glm::vec3(2.0f, 0.0f, 0.0f);
    in.occlusion_strength = 0.5f;
    const Material m = material_from_gltf(in);
    MapTexels t;
    t[MapSlot::base_color] = glm::vec4(0.5f);
    t[MapSlot::metallic_roughness] = glm::vec4(1.0f, 0.25f, 0.5f, 1.0f);  // G roughness, B metallic
    t[MapSlot::occlusion] = glm::vec4(0.2f);
    const PbrSurface<float> s = pbr_surface(m, t);
    EXPECT_EQ(s.base, glm::vec3(0.25f, 0.3f, 0.35f));
    EXPECT_FLOAT_EQ(s.metallic, 0.25f);
    EXPECT_FLOAT_EQ(s.roughness, 0.2f);
    EXPECT_FLOAT_EQ(s.occlusion, 0.6f);  // 1 + 0.5·(0.2 − 1)
    EXPECT_EQ(s.emission, glm::vec3(2.0f, 0.0f, 0.0f));
    EXPECT_EQ(s.f0, glm::vec3(0.04f));
    // A classic material: a dielectric of its diffuse and its shininess's roughness.
    Material classic;
    classic.diffuse = glm::vec3(0.3f);
    classic.shininess = shininess_from_roughness(0.5f);
    const PbrSurface<float> c = pbr_surface(classic, MapTexels{});
    EXPECT_NEAR(c.roughness, 0.5f, 1e-5f);
    EXPECT_EQ(c.metallic, 0.0f);
}

EquirectImage uniform(glm::vec3 radiance, int width = 64) {
    EquirectImage image;
    image.width = width;
    image.height = width / 2;
    image.texels.assign(std::size_t(image.width * image.height), radiance);
    return image;
}

TEST(Environment, DirectionsFollowTheDocumentedConvention) {
    EXPECT_NEAR(direction_to_uv(D3(0, 0, -1)).x, 0.5, 1e-12);  // the centre column looks along −z
    EXPECT_NEAR(direction_to_uv(D3(1, 0, 0)).x, 0.75, 1e-12);
    EXPECT_NEAR(direction_to_uv(D3(0, 1, 0)).y, 0.0, 1e-12);  // the top row is +y
    EXPECT_NEAR(direction_to_uv(D3(0, -1, 0)).y, 1.0, 1e-12);
    for (double u : {0.1, 0.4, 0.9}) {
        for (double v : {0.2, 0.5, 0.7}) {
            const glm::dvec2 back = direction_to_uv(uv_to_direction(u, v));
            EXPECT_NEAR(back.x, u, 1e-12);
            EXPECT_NEAR(back.y, v, 1e-12);
        }
    }
    // A bright texel at the image's +x column is where +x looks, and turns with the rotation.
    EquirectImage image = uniform(glm::vec3(0.0f));
    image.texels[std::size_t(16 * 64 + 48)] = glm::vec3(100.0f);  // u ≈ 0.75, v = 0.5: +x
    EnvironmentOptions options;
    options.specular_samples = 8;
    EXPECT_GT(Environment(image, options).radiance(glm::vec3(1, 0, 0)).x, 10.0f);
    options.rotation_deg = 90.0f;  // counter-clockwise seen from above: +x turns to −z
    EXPECT_GT(Environment(image, options).radiance(glm::vec3(0, 0, -1)).x, 10.0f);
}

TEST(Environment, AUniformEnvironmentIsItsRadianceEverywhereAndTheDfgTableSumsToOneForAMirror) {
    const glm::vec3 l(0.3f, 0.2f, 0.1f);
    EnvironmentOptions options;
    options.specular_samples = 16;
    const Environment env(uniform(l), options);
    for (const glm::vec3 n : {glm::vec3(0, 1, 0), glm::vec3(0.6f, 0, 0.8f), glm::vec3(0, 0, -1)}) {
        const glm::vec3 e = env.irradiance_over_pi(n);
        for (int c = 0; c < 3; ++c) EXPECT_NEAR(e[c], l[c], 1e-6f);
        for (float r : {0.0f, 0.3f, 1.0f}) {
            const glm::vec3 p = env.prefiltered(n, r);
            for (int c = 0; c < 3; ++c) EXPECT_NEAR(p[c], l[c], 1e-5f) << r;
        }
    }
    // A mirror reflects all: A + B = 1 at roughness 0, whatever n·v.
    for (double nv : {0.05, 0.5, 1.0}) {
        const glm::dvec2 ab = integrate_dfg(nv, 0.0, 64);
        EXPECT_NEAR(ab.x + ab.y, 1.0, 1e-12) << nv;
        const glm::vec2 table = env.dfg(float(nv), 0.0f);
        EXPECT_NEAR(table.x + table.y, 1.0f, 2e-3f) << nv;
    }
}

TEST(Environment, IrradianceIsTheCosineIntegralOfTheRadiance) {
    // Radiance L(d) = max(d·z, 0): E(z) = ∫ cos² = 2π/3 over the hemisphere, E(−z) = 0;
    // SH9 reproduces a clamped cosine lobe to ~1 % (Ramamoorthi and Hanrahan).
    EquirectImage image = uniform(glm::vec3(0.0f), 256);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const D3 d = uv_to_direction((x + 0.5) / image.width, (y + 0.5) / image.height);
            image.texels[std::size_t(y * image.width + x)] = glm::vec3(float(std::max(d.z, 0.0)));
        }
    }
    EnvironmentOptions options;
    options.specular_samples = 4;
    const Environment env(image, options);
    EXPECT_NEAR(env.irradiance_over_pi(glm::vec3(0, 0, 1)).x, 2.0 / 3.0, 0.02);
    EXPECT_NEAR(env.irradiance_over_pi(glm::vec3(0, 0, -1)).x, 0.0, 0.03);
}

}  // namespace
}  // namespace shade
