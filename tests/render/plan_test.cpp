// The render plan: what gl_compat decides, refuses and converts.
#include "core/render/plan.h"

#include <gtest/gtest.h>

#include "core/render/render.h"
#include "core/scene/meshes.h"
#include "core/util/error.h"

namespace shade {
namespace {

Scene sphere_scene(float shininess = 32.0f) {
    Material m;
    m.name = "shiny";
    m.specular = glm::vec3(1.0f);
    m.shininess = shininess;
    return scene_of(make_uv_sphere(32, 16, 1.0f), m);
}

std::string plan_error(const Scene& scene, const std::string& yaml) {
    try {
        make_plan(scene, parse_config(yaml, "gl.yaml"));
    } catch (const InputError& e) {
        return e.what();
    }
    return "(no error)";
}

TEST(GlCompat, TakesGlDefaultsUnlessTheConfigSetsThem) {
    const Config gl = parse_config("gl_compat: true\n", "gl.yaml");
    EXPECT_TRUE(gl.gl_compat);
    EXPECT_FALSE(gl.local_viewer);  // GL_LIGHT_MODEL_LOCAL_VIEWER is false by default
    EXPECT_EQ(gl.flat_source, FlatSource::provoking);
    const Config set = parse_config("gl_compat: true\nshading: {local_viewer: true, flat: face}\n", "gl.yaml");
    EXPECT_TRUE(set.local_viewer);
    EXPECT_EQ(set.flat_source, FlatSource::face);
    const Config own = parse_config("{}\n", "own.yaml");
    EXPECT_FALSE(own.gl_compat);
    EXPECT_TRUE(own.local_viewer);
}

TEST(GlCompat, RefusesWhatFixedFunctionGlCannotDo) {
    const Scene scene = sphere_scene();
    EXPECT_EQ(plan_error(scene, "gl_compat: true\nfog: {mode: height, density: 0.1, falloff: 0.5}\n"),
              "gl.yaml: gl_compat: height fog is no OpenGL fog mode (use linear, exp or exp2)");
    EXPECT_EQ(
        plan_error(scene, "gl_compat: true\nshading: {specular: blinn-normalized}\n"),
        "gl.yaml: gl_compat: specular blinn-normalized is not OpenGL's (use blinn, blinn-matched, phong or none)");
    EXPECT_EQ(
        plan_error(scene, "gl_compat: true\nshading: {mode: gouraud, specular: phong}\n"),
        "gl.yaml: gl_compat: fixed-function GL lights flat and Gouraud shading with Blinn-Phong; specular phong needs "
        "shading mode phong (per pixel)");
    EXPECT_EQ(plan_error(scene, "gl_compat: true\nshading: {mode: phong, specular: phong}\n"), "(no error)");
    // Without gl_compat all of these are ours to choose.
    EXPECT_EQ(plan_error(scene, "shading: {mode: gouraud, specular: phong}\n"), "(no error)");
}

TEST(GlCompat, ConvertsGltfLightsToGlStateWithWarnings) {
    const Scene scene = sphere_scene(400.0f);
    const RenderPlan plan = make_plan(scene, parse_config(R"(
gl_compat: true
lights:
  - {name: bulb, type: point, position: [0, 3, 0], falloff: inverse_square, range: 10}
  - {name: cone, type: spot, position: [0, 3, 0], direction: [0, -1, 0], falloff: inverse_square,
     spot: {inner_cone: 10, outer_cone: 30}}
  - {name: tight, type: spot, position: [0, 3, 0], direction: [0, -1, 0], spot: {exponent: 500, cutoff: 20}}
)",
                                                          "gl.yaml"));
    ASSERT_EQ(plan.lights.size(), 3u);
    for (const Light& l : plan.lights) {
        EXPECT_EQ(l.falloff, Falloff::polynomial);
        EXPECT_EQ(l.spot_shape, SpotShape::gl_exponent);
    }
    EXPECT_FLOAT_EQ(plan.lights[0].constant, 0.0f);
    EXPECT_FLOAT_EQ(plan.lights[0].quadratic, 1.0f);  // 1/d², GL's polynomial with k_q = 1
    EXPECT_NEAR(plan.lights[1].spot_cutoff_deg, 30.0f, 1e-4f);
    EXPECT_FLOAT_EQ(plan.lights[2].spot_exponent, 128.0f);
    const std::string all = [&] {
        std::string s;
        for (const std::string& w : plan.warnings) s += w + "\n";
        return s;
    }();
    EXPECT_NE(all.find("light 'bulb': range"), std::string::npos) << all;
    EXPECT_NE(all.find("light 'cone': the smooth cone becomes GL's cut-off"), std::string::npos) << all;
    EXPECT_NE(all.find("light 'tight': spot exponent clamped to GL's 128"), std::string::npos) << all;
    EXPECT_NE(all.find("material 'shiny': shininess clamped to GL's 128"), std::string::npos) << all;
}

/// The brightest channel of the image.
float peak(const Image& image) {
    float m = 0.0f;
    for (const glm::vec4& p : image.pixels) m = std::max({m, p.r, p.g, p.b});
    return m;
}

TEST(GlCompat, ClampsVertexAndFragmentColoursToOne) {
    const Scene scene = sphere_scene();
    const std::string lights =
        "lights: [{type: directional, direction: [0, 0, -1], diffuse: [3, 3, 3]}]\n"
        "camera: {eye: [0, 0, 4], target: [0, 0, 0]}\nimage: {width: 64, height: 64}\n";
    for (const char* mode : {"flat", "gouraud", "phong"}) {
        const std::string shading = std::string("shading: {mode: ") + mode + "}\n";
        const Image own = render(scene, make_plan(scene, parse_config(shading + lights, "own.yaml"))).beauty;
        const Image gl =
            render(scene, make_plan(scene, parse_config("gl_compat: true\n" + shading + lights, "gl.yaml"))).beauty;
        EXPECT_GT(peak(own), 2.0f) << mode;
        EXPECT_FLOAT_EQ(peak(gl), 1.0f) << mode;
    }
}

TEST(GlCompat, GouraudFogInterpolatesTheCoordinateAsMesaDoes) {
    // exp fog is convex in c: the factor of the interpolated coordinate is below the
    // interpolated factor, so inside the big triangles of a coarse sphere gl_compat's
    // fog is thicker; at the vertices the two agree.
    const Scene scene = scene_of(make_uv_sphere(6, 4, 1.0f), Material{});
    const std::string rest =
        "shading: {mode: gouraud}\nfog: {mode: exp, density: 0.8, color: [1, 1, 1]}\n"
        "camera: {eye: [0, 0, 3], target: [0, 0, 0]}\nimage: {width: 64, height: 64}\n";
    const Image own = render(scene, make_plan(scene, parse_config(rest, "own.yaml"))).beauty;
    const Image gl = render(scene, make_plan(scene, parse_config("gl_compat: true\n" + rest, "gl.yaml"))).beauty;
    double own_sum = 0.0, gl_sum = 0.0;
    for (std::size_t i = 0; i < own.pixels.size(); ++i) {
        own_sum += own.pixels[i].r;
        gl_sum += gl.pixels[i].r;
    }
    EXPECT_GT(gl_sum, own_sum);  // more of the white fog colour
}

bool has_warning(const RenderPlan& plan, const std::string& start) {
    for (const std::string& w : plan.warnings)
        if (w.rfind(start, 0) == 0) return true;
    return false;
}

TEST(Plan, LinearFogWithStartBeyondEndIsGlsRuleAndSaysSo) {
    const Scene scene = sphere_scene();
    const RenderPlan inverted = make_plan(scene, parse_config("fog: {mode: linear, start: 9, end: 3}", "f.yaml"));
    EXPECT_TRUE(has_warning(inverted, "fog: linear with start 9 beyond end 3: fog thins with distance"));
    EXPECT_FALSE(
        has_warning(make_plan(scene, parse_config("fog: {mode: linear, start: 3, end: 9}", "f.yaml")), "fog:"));
}

// Culling is the material's; the config's two_sided only lights drawn back faces.
TEST(Plan, TwoSidedLightingFollowsDoubleSidedUnlessTheConfigSetsIt) {
    EXPECT_TRUE(lit_two_sided(std::nullopt, true));
    EXPECT_FALSE(lit_two_sided(std::nullopt, false));
    EXPECT_TRUE(lit_two_sided(true, true));
    EXPECT_FALSE(lit_two_sided(false, true));
    EXPECT_FALSE(lit_two_sided(true, false));  // culled: no back face to light
    Scene scene = sphere_scene();
    const RenderPlan moot = make_plan(scene, parse_config("shading: {two_sided: true}", "t.yaml"));
    EXPECT_TRUE(has_warning(moot, "shading.two_sided: true changes nothing here"));
    EXPECT_FALSE(moot.features.two_sided);
    scene.materials[0].double_sided = true;
    EXPECT_TRUE(make_plan(scene, parse_config("", "t.yaml")).features.two_sided);
    const RenderPlan off = make_plan(scene, parse_config("shading: {two_sided: false}", "t.yaml"));
    EXPECT_FALSE(off.features.two_sided);
    EXPECT_FALSE(has_warning(off, "shading.two_sided"));
}

}  // namespace
}  // namespace shade
