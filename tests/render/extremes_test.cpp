// Stability at the extremes: every case has a defined behaviour (docs/reliability.md)
// and none lets a NaN or Inf reach the image.
#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/jobs/job.h"
#include "core/lighting/shading.h"
#include "core/output/image_io.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/meshes.h"
#include "core/util/error.h"
#include "tests/test_util.h"

namespace shade {
namespace {

using D3 = glm::dvec3;

bool all_finite(const Image& image) {
    for (const glm::vec4& p : image.pixels) {
        if (!std::isfinite(p.r) || !std::isfinite(p.g) || !std::isfinite(p.b) || !std::isfinite(p.a)) return false;
    }
    return true;
}

Light sun(glm::vec3 direction = glm::vec3(-0.3f, -1.0f, -0.5f)) {
    Light l;
    l.type = LightType::directional;
    l.direction = glm::normalize(direction);
    return l;
}

Config small_config(std::vector<Light> lights) {
    Config c;
    c.width = 48;
    c.height = 36;
    c.threads = 1;
    c.lights = std::move(lights);
    c.camera.eye = glm::vec3(0.0f, 0.4f, 3.0f);
    c.camera.target = glm::vec3(0.0f);
    return c;
}

Material shiny(float shininess) {
    Material m;
    m.diffuse = glm::vec3(0.6f);
    m.specular = glm::vec3(0.5f);
    m.shininess = shininess;
    return m;
}

// ---- the equation ---------------------------------------------------------------

LightingTerms<double> one_light(const Light& light, const D3& n, double shininess, SpecularModel model, const D3& eye) {
    LightingParams<double> params;
    params.specular = model;
    params.eye = eye;
    SurfaceMaterial<double> m;
    m.ambient = D3(0.2);
    m.diffuse = D3(0.8);
    m.specular = D3(1.0);
    m.shininess = shininess;
    return evaluate_lighting(D3(0), n, m, make_light_set<double>({light}, params.view_direction), params);
}

TEST(Extremes, ShininessFromZeroToAMillion) {
    const Light l = sun(glm::vec3(0, 0, -1));
    const D3 eye = D3(std::sin(0.01), 0, std::cos(0.01)) * 10.0;  // 0.01 rad off the mirror direction
    for (double e : {0.0, 1e-6, 128.0, 1e4, 1e6}) {
        for (SpecularModel model : {SpecularModel::phong, SpecularModel::blinn, SpecularModel::blinn_normalized}) {
            const auto t = one_light(l, D3(0, 0, 1), e, model, eye);
            EXPECT_TRUE(std::isfinite(t.specular.x)) << e;
            EXPECT_GE(t.specular.x, 0.0);
        }
        // Phong: cos(0.01)^e, which underflows to exactly 0 for e = 1e6 (no NaN, no denormal trap).
        EXPECT_NEAR(one_light(l, D3(0, 0, 1), e, SpecularModel::phong, eye).specular.x,
                    e == 0 ? 1.0 : std::pow(std::cos(0.01), e), 1e-9);
    }
}

TEST(Extremes, NDotLAtPlusAndMinusZeroAndGrazing) {
    // Light exactly in the tangent plane, from either side: n·l = ±0 gives no diffuse and no highlight.
    for (float sign : {1.0f, -1.0f}) {
        const auto t = one_light(sun(glm::vec3(sign, 0, 0)), D3(0, 0, 1), 0.0, SpecularModel::phong, D3(0, 0, 5));
        EXPECT_EQ(t.diffuse, D3(0));
        EXPECT_EQ(t.specular, D3(0));
    }
    // Within 1e-7 rad of 90°: n·l = sin(1e-7), tiny but lit, and finite.
    const double a = 1e-7;
    Light grazing = sun();
    grazing.direction = glm::vec3(glm::normalize(-D3(std::cos(a), 0, std::sin(a))));
    const auto t = one_light(grazing, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5));
    const double n_dot_l = glm::dot(D3(0, 0, 1), -glm::normalize(D3(grazing.direction)));
    EXPECT_NEAR(t.diffuse.x, 0.8 * n_dot_l, 1e-15);
    EXPECT_TRUE(std::isfinite(t.specular.x));
}

TEST(Extremes, SpotCutoffsAndExponents) {
    for (float cutoff : {0.0f, 90.0f}) {
        for (float exponent : {0.0f, 1e4f}) {
            Light l;
            l.type = LightType::spot;
            l.position = glm::vec3(0, 0, 1);
            l.direction = glm::vec3(0, 0, -1);
            l.spot_cutoff_deg = cutoff;
            l.spot_exponent = exponent;
            const auto on_axis = one_light(l, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5));
            EXPECT_TRUE(std::isfinite(on_axis.diffuse.x));
            EXPECT_NEAR(on_axis.diffuse.x, 0.8, 1e-12) << cutoff << " " << exponent;  // the axis is inside any cone
        }
    }
}

TEST(Extremes, HugeAttenuationAndIntensitiesStayFinite) {
    Light l;
    l.type = LightType::point;
    l.position = glm::vec3(0, 0, 1);
    l.constant = l.linear = l.quadratic = 1e30f;
    EXPECT_TRUE(std::isfinite(one_light(l, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5)).diffuse.x));
    for (float intensity : {1e-30f, 1e30f}) {
        Light s = sun(glm::vec3(0, 0, -1));
        s.diffuse = s.specular = s.ambient = glm::vec3(intensity);
        const auto t = one_light(s, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5));
        EXPECT_NEAR(t.diffuse.x / intensity, 0.8, 1e-6);
        EXPECT_TRUE(std::isfinite(t.sum().x));
    }
}

TEST(Extremes, ALightOnTheSurfaceWithNoConstantTermStaysFinite) {
    // GL's 1/(c + l·d + q·d²) divides by zero at d = 0 when c = 0; the distance is
    // floored at 1e-6, so q = 1 gives 1e12 there, and c > 0 gives 1/c as before.
    Light l;
    l.type = LightType::point;
    l.position = glm::vec3(0, 0, 0);
    l.constant = 0.0f;
    l.linear = 0.0f;
    l.quadratic = 1.0f;
    const auto t = one_light(l, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5));
    EXPECT_NEAR(t.diffuse.x / 1e12, 0.8, 1e-6);  // lit head-on (l = n) at the floored distance
    EXPECT_TRUE(std::isfinite(t.sum().x));
    l.constant = 2.0f;
    EXPECT_NEAR(one_light(l, D3(0, 0, 1), 10.0, SpecularModel::blinn, D3(0, 0, 5)).diffuse.x, 0.4, 1e-9);
}

/// Renders `config_yaml` onto the Box to a float and a half EXR; the warnings.
std::vector<std::string> render_box_to_exrs(const test::TempDir& dir, const std::string& config_yaml) {
    RenderJob job;
    job.scene = test::models_dir() / "Box" / "glTF" / "Box.gltf";
    job.config = dir.write("c.yaml", config_yaml);
    job.settings = {{"output.hdr", (dir / "float.exr").string(), "test"},
                    {"output.display", (dir / "display.png").string(), "test"}};
    std::vector<std::string> warnings = run_render_job(job).warnings;
    job.settings.push_back({"output.hdr", (dir / "half.exr").string(), "test"});
    job.settings.push_back({"output.half", "true", "test"});
    for (const std::string& w : run_render_job(job).warnings) warnings.push_back(w);
    return warnings;
}

TEST(Extremes, NoOutputHoldsNaNOrInfAndWhatWasReplacedIsWarned) {
    const std::string base = "image: {width: 64, height: 64, samples: 4}\nshading: {mode: phong}\n";
    const struct {
        const char* what;
        std::string config;
        bool overflows;  ///< float overflows, so values are replaced (and warned about)
    } cases[] = {
        {"a light on a corner of the box, no constant term",
         base + "lights: [{type: point, position: [0.5, 0.5, 0.5], color: [1, 1, 1], intensity: 1, attenuation: "
                "{constant: 0, quadratic: 1}}]\n",
         false},
        {"attenuation coefficients of 1e30",
         base + "lights: [{type: point, position: [0.5, 2, 0.5], color: [1, 1, 1], intensity: 1, attenuation: "
                "{constant: 1e30, linear: 1e30, quadratic: 1e30}}]\n",
         false},
        {"intensities 1e30 and 1e-30",
         base + "lights: [{type: directional, direction: [-0.3, -1, -0.5], color: [1, 1, 1], intensity: 1e30},"
                " {type: point, position: [0, 2, 0], color: [1, 1, 1], intensity: 1e-30}]\n",
         false},
        {"intensity 1e30 times diffuse 1e10",
         base + "lights: [{type: directional, direction: [-0.3, -1, -0.5], color: [1, 1, 1], intensity: 1e30}]\n"
                "materials: {Red: {diffuse: [1e10, 1e10, 1e10]}}\n",
         true},
    };
    for (const auto& c : cases) {
        test::TempDir dir;
        const std::vector<std::string> warnings = render_box_to_exrs(dir, c.config);
        for (const char* file : {"float.exr", "half.exr"}) {
            const Image image = read_image(dir / file);
            EXPECT_TRUE(all_finite(image)) << c.what << ": " << file;
        }
        const auto warned = std::count_if(warnings.begin(), warnings.end(), [](const std::string& w) {
            return w.find("were not finite") != std::string::npos;
        });
        EXPECT_EQ(warned, c.overflows ? 2 : 0) << c.what;
    }
}

TEST(Extremes, FloatRendersFlushDenormalsAndDoubleRendersKeepThem) {
    // A light of 1e-38 on a diffuse of 0.5 lights the sphere with 5e-39 and less: below
    // float's smallest normal (1.2e-38). A float render flushes such values to zero
    // (FTZ/DAZ, as llvmpipe); the float64 reference keeps them as IEEE denormals.
    Material m = shiny(10.0f);
    m.ambient = m.specular = m.emission = glm::vec3(0.0f);
    m.diffuse = glm::vec3(0.5f);
    const Scene scene = scene_of(make_uv_sphere(24, 12, 1.0f), m);
    Light faint = sun(glm::vec3(0, 0, -1));
    faint.diffuse = glm::vec3(1e-38f);
    Config config = small_config({faint});
    config.global_ambient = glm::vec3(0.0f);
    config.background = glm::vec4(0.0f);
    const auto brightest = [&](Precision precision) {
        config.precision = precision;
        float most = 0.0f;
        for (const glm::vec4& p : render(scene, make_plan(scene, config)).beauty.pixels) most = std::max(most, p.g);
        return most;
    };
    EXPECT_EQ(brightest(Precision::single), 0.0f);
    const float kept = brightest(Precision::double_);
    EXPECT_GT(kept, 4e-39f);
    EXPECT_LT(kept, std::numeric_limits<float>::min());  // a denormal
}

// ---- geometry ---------------------------------------------------------------------

TEST(Extremes, BadNormalsAreRepairedFromTheFaces) {
    Primitive p = make_uv_sphere(8, 4, 1.0f);
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    p.normals[10] = glm::vec3(0.0f);
    p.normals[11] = glm::vec3(nan, 0, 0);
    p.normals[12] = glm::vec3(inf, 0, 0);
    p.normals[13] = glm::vec3(1e-40f, 0, 0);  // denormal
    EXPECT_EQ(repair_normals(p), 4u);
    for (int i = 10; i <= 13; ++i) {
        EXPECT_NEAR(glm::length(p.normals[std::size_t(i)]), 1.0f, 1e-5f);
        EXPECT_GT(glm::dot(p.normals[std::size_t(i)], glm::normalize(p.positions[std::size_t(i)])), 0.9f);  // outward
    }
    const Scene scene = scene_of(p, shiny(20.0f));
    EXPECT_TRUE(all_finite(render(scene, make_plan(scene, small_config({sun()}))).beauty));
}

TEST(Extremes, DegenerateSliverAndNonFiniteTrianglesDrawNoNaN) {
    Primitive p;
    const float nan = std::numeric_limits<float>::quiet_NaN();
    p.positions = {{-1, -1, 0},       {1, -1, 0},       {1, -1, 0},         // repeated vertex: zero area
                   {-1, 0, 0},        {0, 0, 0},        {1, 0, 0},          // collinear
                   {-1, 0.5f, 0},     {1, 0.5f, 0},     {1, 0.500001f, 0},  // a sliver 1e-6 wide
                   {0, 0, 0},         {nan, 0, 0},      {0, 1, 0},          // a NaN position
                   {-0.5f, -0.5f, 0}, {0.5f, -0.5f, 0}, {0, 0.5f, 0}};      // and one good triangle
    p.normals.assign(p.positions.size(), glm::vec3(0, 0, 1));
    for (std::uint32_t i = 0; i < p.positions.size(); ++i) p.indices.push_back(i);
    Material m = shiny(10.0f);
    m.double_sided = true;
    const Scene scene = scene_of(p, m);
    const RenderResult r = render(scene, make_plan(scene, small_config({sun()})));
    EXPECT_TRUE(all_finite(r.beauty));
    EXPECT_GT(r.stats.samples_shaded, 0u);  // the good triangle is there
}

TEST(Extremes, TrianglesThroughTheNearAndEyePlanes) {
    // A floor running from behind the eye (w < 0) through w = 0 to far ahead.
    Primitive p;
    p.positions = {{-5, -0.5f, 10}, {5, -0.5f, 10}, {5, -0.5f, -20}, {-5, -0.5f, -20}};
    p.normals.assign(4, glm::vec3(0, 1, 0));
    p.indices = {0, 1, 2, 0, 2, 3};
    const Scene scene = scene_of(p, shiny(10.0f));
    Config c = small_config({sun()});
    c.camera.eye = glm::vec3(0, 0, 0);
    c.camera.target = glm::vec3(0, -0.2f, -1);
    c.camera.znear = 0.1f;
    c.camera.zfar = 100.0f;
    const RenderResult r = render(scene, make_plan(scene, c));
    EXPECT_TRUE(all_finite(r.beauty));
    EXPECT_GT(r.stats.triangles_clipped, 0u);
    EXPECT_GT(r.beauty.at(24, 35).g, 0.05f);  // the floor fills the bottom of the image
}

/// Two facing quads 1e-4 apart about 1e3 from the eye, with near/far = 1e-4/1e3.
TEST(Extremes, NearFarRatioOfTenToTheMinusSevenStillResolvesDepth) {
    for (bool near_first : {false, true}) {
        Scene scene;
        scene.path = "quads";
        for (int q = 0; q < 2; ++q) {
            const bool is_near = (q == 0) == near_first;
            Material m;
            m.ambient = m.diffuse = m.specular = glm::vec3(0.0f);
            m.emission = is_near ? glm::vec3(1, 0, 0) : glm::vec3(0, 0, 1);
            Primitive p;
            const float z = is_near ? -999.9f : -999.9001f;
            p.positions = {{-500, -500, z}, {500, -500, z}, {500, 500, z}, {-500, 500, z}};
            p.normals.assign(4, glm::vec3(0, 0, 1));
            p.indices = {0, 1, 2, 0, 2, 3};
            p.material = q;
            scene.materials.push_back(m);
            scene.primitives.push_back(p);
            scene.meshes.push_back({"q", {q}});
            scene.instances.push_back({q, 0, glm::mat4(1.0f)});
        }
        scene.world_bounds = compute_world_bounds(scene);
        Config c = small_config({});
        c.scene_lights = SceneLights::replace;
        c.camera.eye = glm::vec3(0.0f);
        c.camera.target = glm::vec3(0, 0, -1);
        c.camera.znear = 1e-4f;
        c.camera.zfar = 1e3f;
        c.global_ambient = glm::vec3(0.0f);
        const RenderResult r = render(scene, make_plan(scene, c));
        EXPECT_EQ(glm::vec3(r.beauty.at(24, 18)), glm::vec3(1, 0, 0))
            << "near quad submitted " << (near_first ? "first" : "second");
    }
}

TEST(Extremes, ScenesScaledByAMillionthOrAMillionRenderTheSame) {
    auto render_at = [](float scale) {
        Primitive p = make_uv_sphere(48, 24, scale);
        Scene scene = scene_of(p, shiny(30.0f));
        Config c = small_config({sun()});
        c.camera.eye = glm::vec3(0.3f, 0.4f, 3.0f) * scale;
        c.camera.target = glm::vec3(0.0f);
        c.local_viewer = true;
        return render(scene, make_plan(scene, c)).beauty;
    };
    const Image unit = render_at(1.0f);
    for (float scale : {1e-6f, 1e6f}) {
        const Image scaled = render_at(scale);
        double worst = 0.0;
        for (std::size_t i = 0; i < unit.pixels.size(); ++i) {
            for (int ch = 0; ch < 3; ++ch)
                worst = std::max(worst, double(std::abs(unit.pixels[i][ch] - scaled.pixels[i][ch])));
        }
        EXPECT_LT(worst, 1e-4) << scale;
    }
}

TEST(Extremes, ALightInsideAClosedMeshLightsOnlyItsInside) {
    // A point light at the centre of a sphere seen from outside: every visible face
    // turns away from it, so only ambient (and no NaN) reaches the image.
    Material m = shiny(20.0f);
    m.ambient = glm::vec3(0.3f);
    const Scene scene = scene_of(make_uv_sphere(32, 16, 1.0f), m);
    Light inside;
    inside.type = LightType::point;
    inside.position = glm::vec3(0.0f);
    inside.ambient = glm::vec3(0.0f);
    Config c = small_config({inside});
    c.global_ambient = glm::vec3(0.1f);
    const RenderResult r = render(scene, make_plan(scene, c));
    EXPECT_TRUE(all_finite(r.beauty));
    const glm::vec4 centre = r.beauty.at(24, 18);
    EXPECT_NEAR(centre.r, 0.1f * 0.3f, 1e-6f);  // a_global · m_ambient only
}

TEST(Extremes, ExposurePlusAndMinusFortyStops) {
    DisplaySettings s;
    s.transform.parse("none");
    for (float stops : {-40.0f, 40.0f}) {
        s.exposure = stops;
        std::vector<float> v = {1e-12f, 1.0f, 1e12f};
        DisplayPipeline(s).apply(v.data(), 1);
        for (float x : v) EXPECT_TRUE(std::isfinite(x) && x >= 0.0f && x <= 1.0f) << stops;
    }
}

// ---- image sizes and memory ---------------------------------------------------------

TEST(Extremes, OneByOneImage) {
    const Scene scene = scene_of(make_uv_sphere(16, 8, 1.0f), shiny(10.0f));
    Config c = small_config({sun()});
    c.width = c.height = 1;
    const RenderResult r = render(scene, make_plan(scene, c));
    ASSERT_EQ(r.beauty.pixels.size(), 1u);
    EXPECT_TRUE(all_finite(r.beauty));
    EXPECT_GT(r.beauty.pixels[0].r, 0.0f);  // the centre of the image sees the sphere
}

TEST(Extremes, SixteenThousandSquaredImageRenders) {
    // 16384×16384: 268 million pixels, 4 GiB of framebuffer; a small sphere in the middle.
    const Scene scene = scene_of(make_uv_sphere(16, 8, 0.2f), shiny(10.0f));
    Config c = small_config({sun()});
    c.width = c.height = 16384;
    c.threads = 2;
    const RenderResult r = render(scene, make_plan(scene, c));
    ASSERT_EQ(r.beauty.pixels.size(), 16384u * 16384u);
    EXPECT_GT(r.beauty.at(8192, 8192).r, 0.0f);
    EXPECT_EQ(r.beauty.at(0, 0), c.background);
}

TEST(Extremes, HugeImageOverTheMemoryLimitIsRefusedSayingWhatItNeeds) {
    test::TempDir dir;
    const auto r = test::run(test::shade_command("render " + test::quote(test::models_dir() / "Box/glTF/Box.gltf") +
                                                 " --width 16384 --height 16384 --memory-limit 1 -o " +
                                                 test::quote(dir / "big.exr")));
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.output.find("16384×16384 at 1 samples per pixel would need about"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("the limit is 1.00 GiB"), std::string::npos);
    EXPECT_TRUE(dir.empty_except(""));
}

TEST(Extremes, MemoryEstimateGrowsWithSizeAndSamples) {
    const Scene scene = scene_of(make_uv_sphere(16, 8, 1.0f), shiny(10.0f));
    Config c = small_config({sun()});
    c.width = c.height = 16384;
    const std::uint64_t big = estimate_memory(scene, make_plan(scene, c));
    EXPECT_GT(big, 16384ull * 16384ull * 16ull);  // at least the framebuffer
    c.width = c.height = 64;
    EXPECT_LT(estimate_memory(scene, make_plan(scene, c)), big / 1000);
}

// ---- a property over random scenes ----------------------------------------------------

/// 10^5 random scenes and configs from the valid ranges: never a NaN or Inf, and
/// every pixel within the equation's upper bound (emission + ambient + Σ lights' maxima).
TEST(Extremes, RandomScenesStayFiniteAndWithinTheAnalyticBound) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<float> unit(0.0f, 1.0f), sym(-1.0f, 1.0f);
    auto colour = [&](float scale) { return glm::vec3(unit(rng), unit(rng), unit(rng)) * scale; };
    const int scenes = 100000;
    int checked_pixels = 0;
    for (int i = 0; i < scenes; ++i) {
        Primitive p;
        for (int v = 0; v < 3; ++v) {
            p.positions.emplace_back(sym(rng), sym(rng), sym(rng) * 0.5f);
            glm::vec3 n(sym(rng), sym(rng), sym(rng));
            p.normals.push_back(i % 97 == 0 ? glm::vec3(0.0f) : n);  // sometimes degenerate normals
        }
        p.indices = {0, 1, 2};
        Material m;
        m.ambient = colour(1.0f);
        m.diffuse = colour(1.0f);
        m.specular = colour(1.0f);
        m.emission = colour(unit(rng) < 0.2f ? 1.0f : 0.0f);
        m.shininess = std::pow(10.0f, 6.0f * unit(rng)) - 1.0f;  // 0 to 1e6
        m.double_sided = unit(rng) < 0.5f;
        repair_normals(p);
        const Scene scene = scene_of(p, m);
        Config c;
        c.width = 4;
        c.height = 4;
        c.threads = 1;
        c.camera.eye = glm::vec3(sym(rng), sym(rng), 2.5f + unit(rng));
        c.camera.target = glm::vec3(0.0f);
        c.shading = ShadingMode(int(unit(rng) * 2.999f));
        c.specular = SpecularModel(int(unit(rng) * 4.999f));
        c.local_viewer = unit(rng) < 0.5f;
        c.two_sided = unit(rng) < 0.5f;
        c.global_ambient = colour(0.3f);
        c.background = glm::vec4(0.0f, 0.0f, 0.0f, 1.0f);
        // The bound, per channel: e + a_g·m_a + Σ max(atten)·(a_k·m_a + d_k·m_d + max(spec)·s_k·m_s).
        const float spec_max =
            c.specular == SpecularModel::blinn_normalized ? (m.shininess + 8.0f) / (8.0f * 3.14159265f) : 1.0f;
        glm::vec3 bound = m.emission + c.global_ambient * m.ambient;
        const int lights = 1 + int(unit(rng) * 2.999f);
        for (int k = 0; k < lights; ++k) {
            Light l;
            const float kind = unit(rng);
            l.type = kind < 0.4f ? LightType::directional : kind < 0.7f ? LightType::point : LightType::spot;
            l.position = glm::vec3(sym(rng), sym(rng), sym(rng)) * 3.0f;
            l.direction = glm::normalize(glm::vec3(sym(rng), sym(rng), sym(rng)) + glm::vec3(0, 0, -1e-3f));
            const float exponent10 = -30.0f + 60.0f * unit(rng);  // intensities from 1e-30 to 1e30
            const float scale = std::pow(10.0f, unit(rng) < 0.1f ? exponent10 : 0.0f);
            l.ambient = colour(0.2f * scale);
            l.diffuse = colour(scale);
            l.specular = colour(scale);
            l.constant = 0.1f + unit(rng);
            l.linear = unit(rng);
            l.quadratic = unit(rng);
            l.spot_cutoff_deg = 90.0f * unit(rng);
            l.spot_exponent = 128.0f * unit(rng);
            const float atten_max = l.positional() ? 1.0f / l.constant : 1.0f;
            bound += atten_max * (l.ambient * m.ambient + l.diffuse * m.diffuse + spec_max * l.specular * m.specular);
            c.lights.push_back(l);
        }
        const RenderResult r = render(scene, make_plan(scene, c));
        for (const glm::vec4& px : r.beauty.pixels) {
            for (int ch = 0; ch < 3; ++ch) {
                ASSERT_TRUE(std::isfinite(px[ch])) << "scene " << i;
                ASSERT_GE(px[ch], 0.0f) << "scene " << i;
                // Float rounding may exceed the bound by a few ulps.
                ASSERT_LE(px[ch], bound[ch] * (1.0f + 1e-5f) + 1e-30f) << "scene " << i << " channel " << ch;
            }
            ++checked_pixels;
        }
    }
    EXPECT_EQ(checked_pixels, scenes * 16);
}

}  // namespace
}  // namespace shade
