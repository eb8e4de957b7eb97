// Whole renders against closed forms. A pixel's ray is traced (in double) to
// the mesh; the brief's equation, written out here independently of
// core/lighting/shading.h, is evaluated where the shading mode says — at the hit point
// with the interpolated normal (Phong), at the vertices and interpolated with
// the hit's barycentrics (Gouraud), at the centroid with the face normal (flat)
// — and compared with the rendered pixel.
#include "core/render/render.h"

#include <cmath>
#include <functional>
#include <numbers>
#include <optional>

#include <gtest/gtest.h>

#include "core/render/plan.h"
#include "core/render/shading_simd.h"
#include "core/scene/meshes.h"
#include "tests/render/closed_form.h"

namespace shade {
namespace {

using test::compare_pixels;
using test::Comparison;
using test::D3;
using test::Hit;
using test::trace;

/// A square in the y = 0 plane, normal +y, split into n×n quads, uv over [0, uv_scale].
Primitive plane(float half, int n, float uv_scale = 1.0f) {
    Primitive p;
    p.name = "plane/0";
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            const float u = float(i) / float(n), v = float(j) / float(n);
            p.positions.emplace_back(-half + 2 * half * u, 0.0f, -half + 2 * half * v);
            p.normals.emplace_back(0.0f, 1.0f, 0.0f);
            p.texcoords.emplace_back(u * uv_scale, v * uv_scale);
        }
    }
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n + 1), d = c + 1;
            p.indices.insert(p.indices.end(), {a, c, b, b, c, d});  // counter-clockwise from +y
        }
    }
    return p;
}

/// The brief's equation in float64, for one surface point.
D3 reference_colour(const D3& position, const D3& normal, const Material& m, const Config& config) {
    D3 c = D3(m.emission) + D3(config.global_ambient) * D3(m.ambient);
    const D3 v = config.local_viewer ? glm::normalize(D3(*config.camera.eye) - position)
                                     : glm::normalize(D3(*config.camera.eye) - D3(*config.camera.target));
    for (const Light& light : config.lights) {
        D3 l;
        double scale = 1.0;
        if (light.type == LightType::directional) {
            l = -glm::normalize(D3(light.direction));
        } else {
            const D3 to = D3(light.position) - position;
            const double d = glm::length(to);
            l = to / d;
            scale = 1.0 / (light.constant + light.linear * d + light.quadratic * d * d);
            if (light.type == LightType::spot) {
                const double cos_angle = glm::dot(-l, glm::normalize(D3(light.direction)));
                const double cos_cutoff = std::cos(light.spot_cutoff_deg * std::numbers::pi / 180.0);
                scale *=
                    cos_angle >= cos_cutoff ? std::pow(std::max(cos_angle, 0.0), double(light.spot_exponent)) : 0.0;
            }
        }
        const double n_dot_l = glm::dot(normal, l);
        c += scale * D3(light.ambient) * D3(m.ambient);
        if (n_dot_l <= 0) continue;
        c += scale * n_dot_l * D3(light.diffuse) * D3(m.diffuse);
        double spec = 0.0;
        const double e = m.shininess;
        const D3 h = glm::normalize(l + v);
        switch (config.specular) {
            case SpecularModel::phong:
                spec = std::pow(std::max(glm::dot(2 * n_dot_l * normal - l, v), 0.0), e);
                break;
            case SpecularModel::blinn:
                spec = std::pow(std::max(glm::dot(normal, h), 0.0), e);
                break;
            case SpecularModel::blinn_matched:
                spec = std::pow(std::max(glm::dot(normal, h), 0.0), 4 * e);
                break;
            case SpecularModel::blinn_normalized:
                spec = (e + 8) / (8 * std::numbers::pi) * std::pow(std::max(glm::dot(normal, h), 0.0), e);
                break;
            case SpecularModel::none:
                break;
        }
        c += scale * spec * D3(light.specular) * D3(m.specular);
    }
    return c;
}

Material test_material() {
    Material m;
    m.name = "test";
    m.ambient = glm::vec3(0.2f, 0.1f, 0.1f);
    m.diffuse = glm::vec3(0.7f, 0.5f, 0.3f);
    m.specular = glm::vec3(0.5f);
    m.emission = glm::vec3(0.01f, 0.0f, 0.02f);
    m.shininess = 40.0f;
    return m;
}

Light sun() {
    Light l;
    l.type = LightType::directional;
    l.direction = glm::normalize(glm::vec3(-1.0f, -0.5f, -1.0f));
    l.ambient = glm::vec3(0.05f);
    l.diffuse = glm::vec3(0.8f, 0.8f, 0.7f);
    l.specular = glm::vec3(1.0f);
    return l;
}

Light bulb() {
    Light l;
    l.type = LightType::point;
    l.position = glm::vec3(2.0f, 1.0f, 2.0f);
    l.diffuse = glm::vec3(0.3f, 0.4f, 0.9f);
    l.specular = glm::vec3(0.6f);
    l.constant = 1.0f;
    l.linear = 0.1f;
    l.quadratic = 0.05f;
    return l;
}

Light spotlight() {
    Light l;
    l.type = LightType::spot;
    l.position = glm::vec3(0.3f, 3.0f, 0.5f);
    l.direction = glm::normalize(glm::vec3(-0.1f, -1.0f, -0.2f));
    l.diffuse = glm::vec3(1.0f, 0.9f, 0.6f);
    l.specular = glm::vec3(0.8f);
    l.spot_exponent = 10.0f;
    l.spot_cutoff_deg = 35.0f;
    l.quadratic = 0.02f;
    return l;
}

Config test_config(std::vector<Light> lights) {
    Config config;
    config.width = 160;
    config.height = 120;
    config.camera.eye = glm::vec3(0.3f, 1.4f, 4.0f);
    config.camera.target = glm::vec3(0.0f);
    config.camera.fov_y_deg = 40.0f;
    config.global_ambient = glm::vec3(0.1f);
    config.lights = std::move(lights);
    config.threads = 2;
    return config;
}

struct ModeCase {
    ShadingMode mode;
    SpecularModel specular;
    bool local_viewer;
    bool on_plane;
};

void PrintTo(const ModeCase& c, std::ostream* os) {
    *os << to_string(c.mode) << "_" << to_string(c.specular) << (c.local_viewer ? "_local" : "_infinite")
        << (c.on_plane ? "_plane" : "_sphere");
}

class RenderMode : public ::testing::TestWithParam<ModeCase> {};

// Every shading mode and specular model, with a directional, a point and a spot
// light together, on a sphere and on a plane.
TEST_P(RenderMode, MatchesClosedForm) {
    const ModeCase& c = GetParam();
    const Material m = test_material();
    const Scene scene = scene_of(c.on_plane ? plane(1.5f, 12) : make_uv_sphere(64, 32, 1.0f), m);
    Config config = test_config({sun(), bulb(), spotlight()});
    config.shading = c.mode;
    config.specular = c.specular;
    config.local_viewer = c.local_viewer;
    const RenderPlan plan = make_plan(scene, config);
    const RenderResult result = render(scene, plan);
    const Primitive& prim = scene.primitives[0];
    auto vertex = [&](const Hit& h, int k) { return prim.indices[h.triangle + std::size_t(k)]; };
    const Comparison cmp = compare_pixels(
        scene, config, result, plan,
        [&](const Hit& h) {
            switch (c.mode) {
                case ShadingMode::phong:
                    return reference_colour(h.position, h.normal, m, config);
                case ShadingMode::gouraud: {
                    // The interpolation of the vertex colours, perspective-correct: the
                    // hit's barycentrics are the perspective-correct weights.
                    D3 sum(0.0);
                    for (int k = 0; k < 3; ++k) {
                        const std::uint32_t i = vertex(h, k);
                        sum += h.weights[k] * reference_colour(D3(prim.positions[i]), D3(prim.normals[i]), m, config);
                    }
                    return sum;
                }
                case ShadingMode::flat:
                default: {
                    const D3 a(prim.positions[vertex(h, 0)]), b(prim.positions[vertex(h, 1)]),
                        cc(prim.positions[vertex(h, 2)]);
                    return reference_colour((a + b + cc) / 3.0, glm::normalize(glm::cross(b - a, cc - a)), m, config);
                }
            }
        },
        1e-4);
    EXPECT_GE(cmp.checked, 100);
}

INSTANTIATE_TEST_SUITE_P(Render, RenderMode,
                         ::testing::Values(ModeCase{ShadingMode::phong, SpecularModel::blinn, true, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::blinn, false, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::phong, true, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::blinn_matched, true, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::blinn_normalized, true, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::none, true, false},
                                           ModeCase{ShadingMode::phong, SpecularModel::blinn, true, true},
                                           ModeCase{ShadingMode::phong, SpecularModel::phong, true, true},
                                           ModeCase{ShadingMode::gouraud, SpecularModel::blinn, true, false},
                                           ModeCase{ShadingMode::gouraud, SpecularModel::phong, true, true},
                                           ModeCase{ShadingMode::flat, SpecularModel::blinn, true, false},
                                           ModeCase{ShadingMode::flat, SpecularModel::blinn, true, true}),
                         [](const ::testing::TestParamInfo<ModeCase>& param_info) {
                             std::ostringstream name;
                             PrintTo(param_info.param, &name);
                             std::string s = name.str();
                             for (char& ch : s)
                                 if (ch == '-') ch = '_';
                             return s;
                         });

TEST(Render, FlatFromProvokingVertexIsTheLastVertexLit) {
    const Material m = test_material();
    const Scene scene = scene_of(make_uv_sphere(32, 16, 1.0f), m);
    Config config = test_config({sun(), bulb()});
    config.shading = ShadingMode::flat;
    config.flat_source = FlatSource::provoking;
    const RenderPlan plan = make_plan(scene, config);
    const RenderResult result = render(scene, plan);
    const Primitive& prim = scene.primitives[0];
    const Comparison cmp = compare_pixels(
        scene, config, result, plan,
        [&](const Hit& h) {
            const std::uint32_t last = prim.indices[h.triangle + 2];  // GL: vertex 3i + 2
            return reference_colour(D3(prim.positions[last]), D3(prim.normals[last]), m, config);
        },
        1e-4);
    EXPECT_GE(cmp.checked, 100);
}

TEST(Render, DoublePrecisionAgreesWithFloat) {
    const Material m = test_material();
    const Scene scene = scene_of(make_uv_sphere(64, 32, 1.0f), m);
    Config config = test_config({sun(), bulb(), spotlight()});
    const RenderPlan plan = make_plan(scene, config);
    const RenderResult single = render(scene, plan);
    config.precision = Precision::double_;
    const RenderPlan plan_d = make_plan(scene, config);
    const RenderResult twice = render(scene, plan_d);
    EXPECT_EQ(twice.stats.kernel, "generic_double");
    // Double's pixels are the closed form to ~1e-7; float's differ from them by its rounding.
    const Comparison cmp = compare_pixels(
        scene, config, twice, plan_d, [&](const Hit& h) { return reference_colour(h.position, h.normal, m, config); },
        1e-4);
    EXPECT_GE(cmp.checked, 100);
    double max_diff = 0.0;
    for (std::size_t i = 0; i < single.beauty.pixels.size(); ++i) {
        for (int c = 0; c < 3; ++c)
            max_diff = std::max(max_diff, double(std::abs(single.beauty.pixels[i][c] - twice.beauty.pixels[i][c])));
    }
    EXPECT_LT(max_diff, 1e-5);
}

TEST(Render, SpecialisedKernelsEqualTheGenericOne) {
    struct Case {
        ShadingMode mode;
        SpecularModel specular;
        bool local;
        const char* kernel;
    };
    const Case cases[] = {{ShadingMode::phong, SpecularModel::blinn, true, "phong_blinn_local"},
                          {ShadingMode::phong, SpecularModel::phong, false, "phong_phong_infinite"},
                          {ShadingMode::phong, SpecularModel::none, true, "phong_nospec"},
                          {ShadingMode::gouraud, SpecularModel::blinn, true, "gouraud"},
                          {ShadingMode::flat, SpecularModel::blinn, true, "flat"}};
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), test_material());
    for (const Case& c : cases) {
        Config config = test_config({sun(), bulb(), spotlight()});
        config.shading = c.mode;
        config.specular = c.specular;
        config.local_viewer = c.local;
        config.kernel = KernelChoice::scalar;  // the SIMD kernel agrees within a tolerance, not to the bit
        const RenderResult fast = render(scene, make_plan(scene, config));
        config.kernel = KernelChoice::generic;
        const RenderResult generic = render(scene, make_plan(scene, config));
        EXPECT_EQ(fast.stats.kernel, c.kernel);
        EXPECT_EQ(generic.stats.kernel, "generic");
        EXPECT_EQ(fast.beauty.pixels, generic.beauty.pixels) << c.kernel;
    }
}

TEST(Render, DiffuseOnlySceneRunsTheKernelWithoutSpecular) {
    Material m = test_material();
    m.specular = glm::vec3(0.0f);
    const Scene scene = scene_of(make_uv_sphere(16, 8, 1.0f), m);
    const RenderPlan plan = make_plan(scene, test_config({sun()}));
    EXPECT_FALSE(plan.features.specular);
    EXPECT_EQ(render(scene, plan).stats.kernel, "simd_phong_nospec");
    Config scalar = test_config({sun()});
    scalar.kernel = KernelChoice::scalar;
    EXPECT_EQ(render(scene, make_plan(scene, scalar)).stats.kernel, "phong_nospec");
}

/// The largest |a − b| / max(1, |b|) over every channel of two images of one size: the
/// form simd_tolerance bounds.
double worst_relative_difference(const Image& a, const Image& b) {
    double worst = 0.0;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        for (int c = 0; c < 4; ++c) {
            const double s = b.pixels[i][c];
            worst = std::max(worst, std::abs(a.pixels[i][c] - s) / std::max(1.0, std::abs(s)));
        }
    }
    return worst;
}

/// The SIMD agreement tests' material: emissive, double-sided (its back faces lit).
Material agreement_material() {
    Material m = test_material();
    m.emission = glm::vec3(0.02f, 0.01f, 0.0f);
    m.double_sided = true;
    return m;
}

TEST(Render, SimdKernelAgreesWithTheScalarOneWithinItsToleranceOnEveryTarget) {
    // Every light type, both viewers, every specular model, two-sided lighting, 1 and
    // 4 samples, with and without gl_compat's clamp, on every SIMD target this machine
    // runs (the SIMD coverage, collection and shading all dispatch); the scalar kernel
    // is the reference.
    const Material m = agreement_material();
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), m);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (SpecularModel model : {SpecularModel::phong, SpecularModel::blinn, SpecularModel::blinn_matched,
                                    SpecularModel::blinn_normalized, SpecularModel::none}) {
            for (bool local : {true, false}) {
                for (int samples : {1, 4}) {
                    for (bool gl : {false, true}) {
                        if (gl && model == SpecularModel::blinn_normalized)
                            continue;  // not OpenGL's: gl_compat refuses it
                        Config config = test_config({sun(), bulb(), spotlight()});
                        config.specular = model;
                        config.local_viewer = local;
                        config.samples = samples;
                        config.gl_compat = gl;
                        config.two_sided = true;
                        const RenderResult simd = render(scene, make_plan(scene, config));
                        config.kernel = KernelChoice::scalar;
                        const RenderResult scalar = render(scene, make_plan(scene, config));
                        ASSERT_EQ(simd.stats.kernel.rfind("simd_phong", 0), 0u) << simd.stats.kernel;
                        EXPECT_FALSE(simd.stats.simd_target.empty());
                        EXPECT_EQ(scalar.stats.kernel.rfind("phong", 0), 0u) << scalar.stats.kernel;
                        const double worst = worst_relative_difference(simd.beauty, scalar.beauty);
                        EXPECT_LE(worst, simd_tolerance(m.shininess))
                            << simd_target_name(target) << " " << simd.stats.kernel << " " << samples << " spp, gl "
                            << gl;
                    }
                }
            }
        }
    }
    use_simd_target(0);
}

TEST(Render, SimdVertexLitKernelAgreesWithTheScalarOneWithinItsToleranceOnEveryTarget) {
    // Gouraud and flat (GL's provoking vertex and the face's centroid), lit in SIMD lanes
    // at the vertices and interpolated in them at the samples, against the scalar kernels:
    // every light type, two-sided lighting, 1 and 4 samples, with and without gl_compat's
    // clamp, a camera far and one whose near plane cuts the sphere (clipped vertices carry
    // interpolated lighting), on every SIMD target this machine runs.
    const Material m = agreement_material();
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), m);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (ShadingMode mode : {ShadingMode::gouraud, ShadingMode::flat}) {
            for (int samples : {1, 4}) {
                for (bool gl : {false, true}) {
                    for (float eye_z : {4.0f, 1.05f}) {
                        Config config = test_config({sun(), bulb(), spotlight()});
                        config.shading = mode;
                        config.samples = samples;
                        config.gl_compat = gl;
                        config.two_sided = true;
                        config.camera.eye = glm::vec3(0.3f, 0.2f, eye_z);
                        if (eye_z < 2.0f) config.camera.znear = 0.3f;
                        const RenderResult simd = render(scene, make_plan(scene, config));
                        config.kernel = KernelChoice::scalar;
                        const RenderResult scalar = render(scene, make_plan(scene, config));
                        ASSERT_EQ(simd.stats.kernel, mode == ShadingMode::flat ? "simd_flat" : "simd_gouraud");
                        EXPECT_EQ(scalar.stats.kernel.rfind("simd", 0), std::string::npos);
                        if (eye_z < 2.0f) {
                            EXPECT_GT(simd.stats.triangles_clipped, 0u);
                        }
                        const double worst = worst_relative_difference(simd.beauty, scalar.beauty);
                        EXPECT_LE(worst, simd_tolerance(m.shininess))
                            << simd_target_name(target) << " " << simd.stats.kernel << " " << samples << " spp, gl "
                            << gl << ", eye z " << eye_z;
                    }
                }
            }
        }
    }
    use_simd_target(0);
}

TEST(Render, PerMaterialShadingModeMixesKernels) {
    Material m = test_material();
    m.shading = ShadingMode::flat;
    const Scene scene = scene_of(make_uv_sphere(32, 16, 1.0f), m);
    Config config = test_config({sun()});
    config.shading = ShadingMode::phong;
    const RenderPlan plan = make_plan(scene, config);
    const RenderResult r = render(scene, plan);
    EXPECT_EQ(r.stats.kernel, "simd_flat");  // every draw is flat: still one specialised kernel
    const Primitive& prim = scene.primitives[0];
    compare_pixels(
        scene, config, r, plan,
        [&](const Hit& h) {
            const D3 a(prim.positions[prim.indices[h.triangle]]), b(prim.positions[prim.indices[h.triangle + 1]]),
                c(prim.positions[prim.indices[h.triangle + 2]]);
            return reference_colour((a + b + c) / 3.0, glm::normalize(glm::cross(b - a, c - a)), m, config);
        },
        1e-4);
}

TEST(Render, ImageIsIdenticalForOneTwoAndSevenThreads) {
    // Over 65,536 triangles: several set-up spans and binning runs, merged in order.
    const Scene scene = scene_of(make_uv_sphere(256, 160, 1.0f), test_material());
    ASSERT_GT(scene.instanced_triangle_count(), 65536u);
    for (int samples : {1, 4}) {
        for (KernelChoice kernel : {KernelChoice::automatic, KernelChoice::scalar}) {
            Config config = test_config({sun(), bulb()});
            config.width = 200;
            config.height = 150;
            config.samples = samples;
            config.kernel = kernel;
            std::vector<Image> images;
            for (int threads : {1, 2, 7}) {
                config.threads = threads;
                const RenderResult r = render(scene, make_plan(scene, config));
                if (kernel == KernelChoice::automatic) {
                    EXPECT_EQ(r.stats.kernel.rfind("simd_", 0), 0u) << r.stats.kernel;
                }
                images.push_back(r.beauty);
            }
            EXPECT_EQ(images[0].pixels, images[1].pixels) << samples;
            EXPECT_EQ(images[0].pixels, images[2].pixels) << samples;
        }
    }
}

/// An emissive square covering x ∈ [left, 1] in NDC, in front of a black background.
RenderResult half_covered(int samples, float left_ndc) {
    Material m;
    m.ambient = m.diffuse = glm::vec3(0.0f);
    m.emission = glm::vec3(1.0f);
    Primitive p;
    p.positions = {{left_ndc, -1, 0}, {1, -1, 0}, {1, 1, 0}, {left_ndc, 1, 0}};
    p.normals.assign(4, glm::vec3(0, 0, 1));
    p.indices = {0, 1, 2, 0, 2, 3};
    Scene scene = scene_of(p, m);
    Config config;
    config.width = 20;
    config.height = 4;
    config.background = glm::vec4(0, 0, 0, 1);
    config.global_ambient = glm::vec3(0.0f);
    config.camera.projection = Projection::orthographic;
    config.camera.ortho_height = 1.0f;
    config.camera.eye = glm::vec3(0, 0, 5);
    config.camera.target = glm::vec3(0, 0, 0);
    config.camera.znear = 1.0f;
    config.camera.zfar = 10.0f;
    config.samples = samples;
    config.scene_lights = SceneLights::replace;
    // Orthographic with half height 1 and aspect 5: NDC x = world x / 5.
    for (glm::vec3& v : scene.primitives[0].positions) v.x *= 5.0f;
    scene.world_bounds = compute_world_bounds(scene);
    return render(scene, make_plan(scene, config));
}

TEST(Render, SupersamplingResolvesCoverageInLinearLight) {
    // The edge at NDC x = 0.05 is pixel x = 10.5: pixel 10 is half covered.
    for (int samples : {4, 16, 64}) {
        const RenderResult r = half_covered(samples, 0.05f);
        EXPECT_FLOAT_EQ(r.beauty.at(10, 1).r, 0.5f) << samples;
        EXPECT_FLOAT_EQ(r.beauty.at(9, 1).r, 0.0f);
        EXPECT_FLOAT_EQ(r.beauty.at(11, 1).r, 1.0f);
    }
    const RenderResult one = half_covered(1, 0.05f);
    EXPECT_FLOAT_EQ(one.beauty.at(10, 1).r,
                    1.0f);  // the centre (10.5) is on the quad's left edge: drawn (top-left rule)
}

TEST(Render, TiltedCheckerIsPerspectiveCorrect) {
    // An 8×8 checker (nearest filtering) on a plane seen at a grazing angle: each
    // pixel must show the texel of the exact uv its ray hits.
    std::vector<std::uint8_t> rgba;
    for (int y = 0; y < 8; ++y) {
        for (int x = 0; x < 8; ++x) {
            const std::uint8_t v = (x + y) % 2 ? 255 : 0;
            rgba.insert(rgba.end(), {v, v, v, 255});
        }
    }
    Sampler s;
    s.mag = s.min = Filter::nearest;
    s.mipmaps = false;
    Material m;
    m.ambient = glm::vec3(0.0f);
    m.diffuse = glm::vec3(1.0f);
    m.base_color_texture = 0;
    Scene scene = scene_of(plane(2.0f, 1), m);  // two triangles only: interpolation does all the work
    scene.textures.push_back(Texture::from_srgb8("checker", 8, 8, rgba.data(), s));
    Config config;
    config.width = 160;
    config.height = 120;
    config.camera.eye = glm::vec3(0.0f, 0.8f, 2.6f);
    config.camera.target = glm::vec3(0.0f, 0.0f, -1.0f);
    config.global_ambient = glm::vec3(0.0f);
    Light overhead;
    overhead.type = LightType::directional;
    overhead.direction = glm::vec3(0, -1, 0);
    overhead.specular = glm::vec3(0.0f);
    config.lights = {overhead};
    const RenderPlan plan = make_plan(scene, config);
    const RenderResult r = render(scene, plan);
    const glm::dmat4 world_from_clip = glm::inverse(glm::dmat4(plan.view.clip_from_world));
    int checked = 0;
    for (int y = 0; y < config.height; y += 2) {
        for (int x = 0; x < config.width; x += 2) {
            const glm::dvec4 near =
                world_from_clip * glm::dvec4((x + 0.5) / 80.0 - 1.0, 1.0 - (y + 0.5) / 60.0, -1.0, 1.0);
            const glm::dvec4 far =
                world_from_clip * glm::dvec4((x + 0.5) / 80.0 - 1.0, 1.0 - (y + 0.5) / 60.0, 1.0, 1.0);
            const D3 o = D3(near) / near.w, d = glm::normalize(D3(far) / far.w - o);
            if (d.y >= 0) continue;
            const D3 hit = o - d * (o.y / d.y);
            if (std::abs(hit.x) > 2.0 || std::abs(hit.z) > 2.0) continue;
            const double u = (hit.x + 2.0) / 4.0 * 8.0, v = (hit.z + 2.0) / 4.0 * 8.0;               // in texels
            if (std::abs(u - std::round(u)) < 0.02 || std::abs(v - std::round(v)) < 0.02) continue;  // texel borders
            const float want = (int(u) + int(v)) % 2 ? 1.0f : 0.0f;
            EXPECT_FLOAT_EQ(r.beauty.at(x, y).r, want) << x << "," << y;
            ++checked;
        }
    }
    EXPECT_GE(checked, 500);
}

TEST(Render, AovsSumToTheBeauty) {
    // Every term present: emission, global and per-light ambient, diffuse, specular;
    // beauty = Σ terms + fog + (1 − alpha AOV)·background at every pixel, edges too.
    Material m = test_material();
    m.emission = glm::vec3(0.05f, 0.02f, 0.01f);
    const Scene scene = scene_of(make_uv_sphere(48, 24, 1.0f), m);
    for (const glm::vec4 background : {glm::vec4(0.0f), glm::vec4(0.2f, 0.3f, 0.4f, 1.0f)}) {
        for (ShadingMode mode : {ShadingMode::phong, ShadingMode::gouraud, ShadingMode::flat}) {
            for (int samples : {1, 4, 16}) {
                Config config = test_config({sun(), bulb(), spotlight()});
                config.shading = mode;
                config.samples = samples;
                config.background = background;
                config.fog.mode = FogMode::exp;  // fog is an AOV of its own
                config.fog.density = 0.1f;
                config.fog.color = glm::vec3(0.3f, 0.4f, 0.5f);
                RenderPlan plan = make_plan(scene, config);
                plan.aovs = true;
                const RenderResult r = render(scene, plan);
                ASSERT_TRUE(r.aovs);
                const AovImages& a = *r.aovs;
                const std::string what = std::string(to_string(mode)) + " at " + std::to_string(samples) +
                                         " spp, background alpha " + std::to_string(background.a);
                double worst = 0.0, diffuse_total = 0.0, specular_total = 0.0;
                int edges = 0;
                for (std::size_t i = 0; i < r.beauty.pixels.size(); ++i) {
                    const glm::vec3 sum = glm::vec3(a.ambient.pixels[i]) + glm::vec3(a.diffuse.pixels[i]) +
                                          glm::vec3(a.specular.pixels[i]) + glm::vec3(a.emission.pixels[i]) +
                                          glm::vec3(a.fog.pixels[i]) + (1.0f - a.coverage[i]) * glm::vec3(background);
                    for (int c = 0; c < 3; ++c)
                        worst = std::max(worst, double(std::abs(sum[c] - r.beauty.pixels[i][c])));
                    if (background.a == 0.0f) {
                        EXPECT_FLOAT_EQ(a.coverage[i], r.beauty.pixels[i].a);
                    } else {
                        EXPECT_EQ(r.beauty.pixels[i].a, 1.0f);
                    }
                    edges += a.coverage[i] > 0.0f && a.coverage[i] < 1.0f;
                    diffuse_total += a.diffuse.pixels[i].g;
                    specular_total += a.specular.pixels[i].g;
                }
                EXPECT_LT(worst, 1e-6) << what;
                if (samples > 1) {
                    EXPECT_GT(edges, 50) << what;  // partly covered pixels were tested
                }
                EXPECT_GT(diffuse_total, 100.0);
                EXPECT_GT(specular_total, 1.0);
            }
        }
    }
}

TEST(Render, FogBlendsTowardTheFogColourPerPixelAndPerVertex) {
    const Material m = test_material();
    const Scene scene = scene_of(plane(1.5f, 12), m);
    for (FogMode mode : {FogMode::linear, FogMode::exp, FogMode::exp2, FogMode::height}) {
        for (ShadingMode shading : {ShadingMode::phong, ShadingMode::gouraud}) {
            Config config = test_config({sun(), bulb()});
            config.shading = shading;
            config.fog.mode = mode;
            config.fog.color = glm::vec3(0.6f, 0.65f, 0.7f);
            config.fog.density = 0.3f;
            config.fog.start = 2.5f;
            config.fog.end = 6.0f;
            config.fog.falloff = 0.8f;
            config.fog.base = -0.5f;
            const RenderPlan plan = make_plan(scene, config);
            const RenderResult r = render(scene, plan);
            const glm::dvec3 eye(plan.view.eye), forward(plan.view.forward);
            const Primitive& prim = scene.primitives[0];
            const Comparison cmp = compare_pixels(
                scene, config, r, plan,
                [&](const Hit& h) {
                    if (shading == ShadingMode::phong) {
                        const double f = surface_fog_factor(config.fog, eye, forward, h.position);
                        return f * reference_colour(h.position, h.normal, m, config) + (1 - f) * D3(config.fog.color);
                    }
                    // GL: colours and fog factors at the vertices, both interpolated.
                    D3 colour(0.0);
                    double f = 0.0;
                    for (int k = 0; k < 3; ++k) {
                        const std::uint32_t i = prim.indices[h.triangle + std::size_t(k)];
                        colour +=
                            h.weights[k] * reference_colour(D3(prim.positions[i]), D3(prim.normals[i]), m, config);
                        f += h.weights[k] * surface_fog_factor(config.fog, eye, forward, D3(prim.positions[i]));
                    }
                    return f * colour + (1 - f) * D3(config.fog.color);
                },
                1e-4);
            EXPECT_GE(cmp.checked, 100) << to_string(mode);
            EXPECT_EQ(r.stats.kernel.find("_fog") != std::string::npos, true) << r.stats.kernel;
        }
    }
}

TEST(Render, FogOnTheBackgroundIsASwitch) {
    const Scene scene = scene_of(make_uv_sphere(16, 8, 0.5f), test_material());
    Config config = test_config({sun()});
    config.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
    config.fog.mode = FogMode::exp;
    config.fog.color = glm::vec3(0.5f);
    config.fog.density = 0.2f;
    EXPECT_EQ(render(scene, make_plan(scene, config)).beauty.at(0, 0), config.background);
    config.fog.background = true;
    EXPECT_EQ(render(scene, make_plan(scene, config)).beauty.at(0, 0), glm::vec4(0.5f, 0.5f, 0.5f, 1.0f));
}

TEST(Render, DepthAndNormalAovs) {
    const Scene scene = scene_of(make_uv_sphere(64, 32, 1.0f), test_material());
    Config config = test_config({sun()});
    RenderPlan plan = make_plan(scene, config);
    plan.aovs = true;
    const RenderResult r = render(scene, plan);
    const AovImages& a = *r.aovs;
    // The pixel at the centre looks at the sphere's point nearest the eye.
    const std::size_t centre =
        std::size_t(config.height / 2) * std::size_t(config.width) + std::size_t(config.width / 2);
    const double eye_distance = glm::length(glm::dvec3(*config.camera.eye));
    EXPECT_NEAR(a.depth[centre], eye_distance - 1.0, 2e-3);
    const glm::vec3 n(a.normal.pixels[centre]);
    EXPECT_NEAR(glm::dot(n, glm::normalize(*config.camera.eye)), 1.0f, 2e-3f);
    EXPECT_TRUE(std::isinf(a.depth[0]));  // a corner sees no surface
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
