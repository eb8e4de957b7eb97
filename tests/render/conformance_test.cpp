// Our gl_compat renders against Mesa's (OSMesa, llvmpipe) on the same scene, camera
// and lights: fixed-function GL for flat and Gouraud shading, the lecture's GLSL
// for per-pixel Phong and Blinn. Compared in 8-bit sRGB display codes: PSNR ≥ 45 dB
// and fewer than 0.5 % of pixels off by more than 2/255 in any channel.
//
// `shade_tests --gtest_filter='Conformance*'` prints one line per case: docs/gl_compat.md's
// table.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <string>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/config/config.h"
#include "core/output/colour.h"
#include "core/output/image_io.h"
#include "core/output/metrics.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/meshes.h"
#include "peer/mesa_peer.h"
#include "tests/test_util.h"

namespace shade {
namespace {

/// A square of (n × n) quads in the y = 0 plane, normal +y, counter-clockwise from above.
Primitive grid(float half, int n) {
    Primitive p;
    p.name = "grid/0";
    for (int j = 0; j <= n; ++j) {
        for (int i = 0; i <= n; ++i) {
            p.positions.emplace_back(-half + 2 * half * float(i) / float(n), 0.0f,
                                     -half + 2 * half * float(j) / float(n));
            p.normals.emplace_back(0.0f, 1.0f, 0.0f);
        }
    }
    for (int j = 0; j < n; ++j) {
        for (int i = 0; i < n; ++i) {
            const std::uint32_t a = std::uint32_t(j * (n + 1) + i), b = a + 1, c = a + std::uint32_t(n + 1), d = c + 1;
            p.indices.insert(p.indices.end(), {a, c, b, b, c, d});
        }
    }
    return p;
}

Material material(const char* name, glm::vec3 diffuse, glm::vec3 specular, float shininess) {
    Material m;
    m.name = name;
    m.ambient = diffuse * 0.5f;
    m.diffuse = diffuse;
    m.specular = specular;
    m.shininess = shininess;
    return m;
}

void add(Scene& scene, Primitive prim, const Material& m, const glm::mat4& world) {
    prim.material = int(scene.materials.size());
    scene.materials.push_back(m);
    scene.primitives.push_back(std::move(prim));
    scene.meshes.push_back({"mesh", {int(scene.primitives.size()) - 1}});
    scene.instances.push_back({int(scene.meshes.size()) - 1, 0, world});
}

enum class SceneKind { sphere_on_ground, two_sided_sheet, glass_panes, vertex_colours, textured_ground };

/// A 64×64 sRGB checker of 8-texel squares, sampled trilinearly with repeat.
Texture checker() {
    std::vector<std::uint8_t> rgba(64 * 64 * 4);
    for (int y = 0; y < 64; ++y) {
        for (int x = 0; x < 64; ++x) {
            const bool light = ((x / 8) + (y / 8)) % 2 == 0;
            std::uint8_t* p = &rgba[std::size_t(y * 64 + x) * 4];
            p[0] = light ? 235 : 40;
            p[1] = light ? 220 : 90;
            p[2] = light ? 180 : 140;
            p[3] = 255;
        }
    }
    return Texture::from_srgb8("checker", 64, 64, rgba.data(), Sampler{});
}

/// A lit sphere on a tessellated ground; the same with a coloured sphere (COLOR_0)
/// or a textured ground;
/// a double-sided sheet seen and lit from below; or two transparent panes in front
/// of the sphere.
Scene make_scene(SceneKind kind) {
    Scene scene;
    Primitive sphere = make_uv_sphere(48, 24, 1.0f);
    Material sphere_material = material("sphere", {0.8f, 0.35f, 0.2f}, glm::vec3(0.7f), 40.0f);
    if (kind == SceneKind::vertex_colours) {
        // COLOR_0 from the position; ambient = diffuse, where GL's colour material and
        // our modulation agree.
        for (const glm::vec3& p : sphere.positions) sphere.colors.push_back(glm::vec4(0.5f + 0.5f * p, 1.0f));
        sphere_material.diffuse = glm::vec3(0.9f);
        sphere_material.ambient = sphere_material.diffuse;
    }
    add(scene, std::move(sphere), sphere_material, glm::mat4(1.0f));
    Material ground = material("ground", {0.3f, 0.55f, 0.35f}, glm::vec3(0.25f), 8.0f);
    if (kind == SceneKind::two_sided_sheet) ground.double_sided = true;
    Primitive floor = grid(3.0f, 12);
    if (kind == SceneKind::textured_ground) {
        // Four repeats: magnified near the camera, minified (mip-mapped) far away.
        for (const glm::vec3& p : floor.positions)
            floor.texcoords.emplace_back((p.x + 3.0f) / 1.5f, (p.z + 3.0f) / 1.5f);
        ground.base_color_texture = int(scene.textures.size());
        scene.textures.push_back(checker());
    }
    add(scene, std::move(floor), ground, glm::translate(glm::mat4(1.0f), glm::vec3(0.0f, -1.0f, 0.0f)));
    if (kind == SceneKind::glass_panes) {
        for (int i = 0; i < 2; ++i) {
            Material glass =
                material(i == 0 ? "glass near" : "glass far",
                         i == 0 ? glm::vec3(0.2f, 0.4f, 0.9f) : glm::vec3(0.9f, 0.8f, 0.2f), glm::vec3(0.5f), 20.0f);
            glass.alpha_mode = AlphaMode::blend;
            glass.alpha = i == 0 ? 0.45f : 0.6f;
            glass.double_sided = true;
            // Upright panes facing the camera (+z), the far one behind, both in front of the sphere.
            glm::mat4 world =
                glm::translate(glm::mat4(1.0f), glm::vec3(i == 0 ? -0.5f : 0.4f, 0.2f, i == 0 ? 2.0f : 1.4f));
            world = glm::rotate(world, glm::radians(90.0f), glm::vec3(1.0f, 0.0f, 0.0f));
            add(scene, grid(0.9f, 2), glass, world);
        }
    }
    scene.world_bounds = compute_world_bounds(scene);
    return scene;
}

struct Case {
    const char* name;
    SceneKind scene;
    const char* yaml;  ///< the config, after the common part
};

constexpr const char* common = R"(
gl_compat: true
image: {width: 320, height: 240, background: [0.05, 0.05, 0.08, 1]}
ambient: [0.2, 0.2, 0.2]
)";

constexpr const char* sun = "lights: [{type: directional, direction: [-0.4, -1, -0.6], ambient: [0.05, 0.05, 0.05]}]\n";
constexpr const char* lamp =
    "lights: [{type: point, position: [2, 2, 2], diffuse: [1, 0.9, 0.8], ambient: [0.1, 0.1, 0.1],"
    " attenuation: {constant: 0.6, linear: 0.12, quadratic: 0.04}}]\n";
constexpr const char* spot =
    "lights: [{type: spot, position: [0.5, 3.5, 1.5], direction: [-0.1, -1, -0.45], ambient: [0.05, 0.05, 0.05],"
    " attenuation: {constant: 1, linear: 0.05, quadratic: 0}, spot: {exponent: 12, cutoff: 32}}]\n";
constexpr const char* four =
    "lights:\n"
    "  - {type: directional, direction: [-0.4, -1, -0.6], diffuse: [0.5, 0.5, 0.6], specular: [0.5, 0.5, 0.5]}\n"
    "  - {type: point, position: [2, 1.5, 2], diffuse: [0.9, 0.6, 0.3], attenuation: {constant: 1, linear: 0.2, "
    "quadratic: 0.05}}\n"
    "  - {type: spot, position: [-1.5, 3, 1], direction: [0.4, -1, -0.3], spot: {exponent: 6, cutoff: 40}}\n"
    "  - {type: point, position: [-2, 0.5, -1], diffuse: [0.2, 0.4, 0.9], ambient: [0.05, 0.05, 0.05]}\n";
constexpr const char* below_camera =
    "camera: {eye: [0.3, -3.5, 4.0], target: [0, -1, 0], fov_y: 45, near: 0.5, far: 30}\n";
constexpr const char* below_light =
    "lights: [{type: directional, direction: [0.3, 1, -0.4]}, {type: directional, direction: [-0.2, -1, -0.5]}]\n";

constexpr const char* front_camera =
    "camera: {eye: [0.5, 1.6, 5.0], target: [0, -0.2, 0], fov_y: 45, near: 0.5, far: 30}\n";

/// The common part, the case's own, and the front camera unless the case has one.
std::string config_text(const Case& c) {
    std::string text = std::string(common) + c.yaml;
    if (text.find("%b") == std::string::npos) text += front_camera;
    return text;
}

const Case cases[] = {
    {"directional_flat", SceneKind::sphere_on_ground, "shading: {mode: flat}\n%s"},
    {"directional_gouraud", SceneKind::sphere_on_ground, "shading: {mode: gouraud}\n%s"},
    {"directional_phong", SceneKind::sphere_on_ground, "shading: {mode: phong}\n%s"},
    {"point_attenuation_gouraud", SceneKind::sphere_on_ground, "shading: {mode: gouraud}\n%l"},
    {"point_attenuation_phong", SceneKind::sphere_on_ground, "shading: {mode: phong}\n%l"},
    {"spot_flat", SceneKind::sphere_on_ground, "shading: {mode: flat}\n%p"},
    {"spot_gouraud", SceneKind::sphere_on_ground, "shading: {mode: gouraud}\n%p"},
    {"spot_phong", SceneKind::sphere_on_ground, "shading: {mode: phong}\n%p"},
    {"local_viewer_gouraud", SceneKind::sphere_on_ground, "shading: {mode: gouraud, local_viewer: true}\n%l"},
    {"local_viewer_phong", SceneKind::sphere_on_ground, "shading: {mode: phong, local_viewer: true}\n%l"},
    {"phong_specular_phong", SceneKind::sphere_on_ground,
     "shading: {mode: phong, specular: phong, local_viewer: true}\n%s"},
    {"four_lights_gouraud", SceneKind::sphere_on_ground, "shading: {mode: gouraud}\n%4"},
    {"four_lights_phong", SceneKind::sphere_on_ground, "shading: {mode: phong, local_viewer: true}\n%4"},
    {"two_sided_gouraud", SceneKind::two_sided_sheet, "shading: {mode: gouraud, two_sided: true}\n%b%B"},
    {"two_sided_phong", SceneKind::two_sided_sheet, "shading: {mode: phong, two_sided: true}\n%b%B"},
    // GL_LIGHT_MODEL_TWO_SIDE false: the sheet's back faces lit with the front normal.
    {"one_sided_lighting_gouraud", SceneKind::two_sided_sheet, "shading: {mode: gouraud, two_sided: false}\n%b%B"},
    {"one_sided_lighting_phong", SceneKind::two_sided_sheet, "shading: {mode: phong, two_sided: false}\n%b%B"},
    {"fog_linear_gouraud", SceneKind::sphere_on_ground,
     "shading: {mode: gouraud}\nfog: {mode: linear, start: 3, end: 9, color: [0.6, 0.65, 0.7]}\n%s"},
    {"fog_linear_phong", SceneKind::sphere_on_ground,
     "shading: {mode: phong}\nfog: {mode: linear, start: 3, end: 9, color: [0.6, 0.65, 0.7]}\n%s"},
    {"fog_exp_gouraud", SceneKind::sphere_on_ground,
     "shading: {mode: gouraud}\nfog: {mode: exp, density: 0.15, color: [0.6, 0.65, 0.7]}\n%l"},
    {"fog_exp_phong", SceneKind::sphere_on_ground,
     "shading: {mode: phong}\nfog: {mode: exp, density: 0.15, color: [0.6, 0.65, 0.7]}\n%l"},
    {"fog_exp2_flat", SceneKind::sphere_on_ground,
     "shading: {mode: flat}\nfog: {mode: exp2, density: 0.14, color: [0.6, 0.65, 0.7]}\n%s"},
    {"fog_exp2_gouraud", SceneKind::sphere_on_ground,
     "shading: {mode: gouraud}\nfog: {mode: exp2, density: 0.14, color: [0.6, 0.65, 0.7]}\n%s"},
    {"fog_exp2_radial_phong", SceneKind::sphere_on_ground,
     "shading: {mode: phong}\nfog: {mode: exp2, density: 0.14, coordinate: radial, color: [0.6, 0.65, 0.7]}\n%s"},
    {"vertex_colours_flat", SceneKind::vertex_colours, "shading: {mode: flat}\n%4"},
    {"vertex_colours_gouraud", SceneKind::vertex_colours, "shading: {mode: gouraud}\n%4"},
    {"vertex_colours_phong", SceneKind::vertex_colours, "shading: {mode: phong}\n%4"},
    {"texture_flat", SceneKind::textured_ground, "shading: {mode: flat}\n%l"},
    {"texture_gouraud", SceneKind::textured_ground, "shading: {mode: gouraud}\n%l"},
    {"texture_phong", SceneKind::textured_ground, "shading: {mode: phong}\n%l"},
    {"transparency_triangle_gouraud", SceneKind::glass_panes,
     "shading: {mode: gouraud}\ntransparency: {sort: triangle}\n%s"},
    {"transparency_object_gouraud", SceneKind::glass_panes,
     "shading: {mode: gouraud}\ntransparency: {sort: object}\n%s"},
    {"transparency_triangle_phong", SceneKind::glass_panes,
     "shading: {mode: phong}\ntransparency: {sort: triangle}\n%s"},
    {"transparency_object_phong", SceneKind::glass_panes, "shading: {mode: phong}\ntransparency: {sort: object}\n%s"},
};

/// The case's YAML with its placeholders for the shared light and camera blocks.
std::string expand(const Case& c) {
    std::string text = config_text(c), out;
    for (std::size_t i = 0; i < text.size(); ++i) {
        if (text[i] != '%' || i + 1 == text.size()) {
            out += text[i];
            continue;
        }
        switch (text[++i]) {
            case 's':
                out += sun;
                break;
            case 'l':
                out += lamp;
                break;
            case 'p':
                out += spot;
                break;
            case '4':
                out += four;
                break;
            case 'b':
                out += below_camera;
                break;
            case 'B':
                out += below_light;
                break;
            default:
                ADD_FAILURE() << "unknown placeholder in " << c.name;
        }
    }
    return out;
}

struct Agreement {
    double psnr = 0.0;           ///< dB, over the 8-bit codes of RGB
    double pixels_over_2 = 0.0;  ///< fraction of pixels with a channel off by more than 2 codes
    int max_codes = 0;
};

/// Both images through the exact sRGB curve to 8-bit codes (no dither), compared.
Agreement agreement(const Image& ours, const Image& mesa) {
    DisplaySettings settings;  // exact sRGB
    const DisplayPipeline pipeline(settings);
    const Image a = to_display(ours, pipeline), b = to_display(mesa, pipeline);
    double sum_sq = 0.0;
    std::size_t over = 0;
    Agreement r;
    for (std::size_t i = 0; i < a.pixels.size(); ++i) {
        int worst = 0;
        for (int c = 0; c < 3; ++c) {
            const int d = int(std::lround(a.pixels[i][c] * 255.0f)) - int(std::lround(b.pixels[i][c] * 255.0f));
            sum_sq += double(d) * d;
            worst = std::max(worst, std::abs(d));
        }
        over += worst > 2;
        r.max_codes = std::max(r.max_codes, worst);
    }
    const double mse = sum_sq / (3.0 * double(a.pixels.size())) / (255.0 * 255.0);
    r.psnr = mse > 0.0 ? 10.0 * std::log10(1.0 / mse) : std::numeric_limits<double>::infinity();
    r.pixels_over_2 = double(over) / double(a.pixels.size());
    return r;
}

class Conformance : public ::testing::TestWithParam<Case> {};

TEST_P(Conformance, MatchesMesa) {
    const Case& c = GetParam();
    const Scene scene = make_scene(c.scene);
    const Config config = parse_config(expand(c), std::string(c.name) + ".yaml");
    RenderPlan plan = make_plan(scene, config);
    plan.threads = 2;
    const Image ours = render(scene, plan).beauty;
    const Image mesa = render_with_mesa(scene, plan);

    // The scene must be lit, not black on black: a sanity check on the inputs.
    double mean = 0.0;
    for (const glm::vec4& p : mesa.pixels) mean += (p.r + p.g + p.b) / 3.0;
    mean /= double(mesa.pixels.size());
    EXPECT_GT(mean, 0.06) << "the scene is too dark to compare";

    // SHADE_CONFORMANCE_DIR=folder keeps both images of every case, to look at.
    if (const char* dir = std::getenv("SHADE_CONFORMANCE_DIR")) {
        const DisplayPipeline pipeline{DisplaySettings{}};
        const std::filesystem::path base = std::filesystem::path(dir) / c.name;
        commit(write_display(base.string() + ".shade.png", ours, pipeline, {8, false}));
        commit(write_display(base.string() + ".mesa.png", mesa, pipeline, {8, false}));
    }
    const Agreement r = agreement(ours, mesa);
    // The same settings without gl_compat: how far our own rules are from GL's (reported, not asserted).
    Config own = config;
    own.gl_compat = false;
    RenderPlan own_plan = make_plan(scene, own);
    own_plan.threads = 2;
    const Agreement o = agreement(render(scene, own_plan).beauty, mesa);
    std::printf(
        "conformance %-30s PSNR %6.2f dB  pixels off > 2/255: %6.3f %%  max %2d codes"
        "  | without gl_compat: %6.2f dB, %6.3f %%\n",
        c.name, r.psnr, 100.0 * r.pixels_over_2, r.max_codes, o.psnr, 100.0 * o.pixels_over_2);
    EXPECT_GE(r.psnr, 45.0);
    EXPECT_LT(r.pixels_over_2, 0.005);
}

/// A 256×256 normal map of bumps (a height field's gradient), as glTF stores it:
/// linear, (n + 1)/2, green up.
Texture bump_map() {
    constexpr int size = 256;
    std::vector<std::uint8_t> rgba(std::size_t(size * size * 4));
    for (int y = 0; y < size; ++y) {
        for (int x = 0; x < size; ++x) {
            // h = 0.04·sin(2π·6u)·sin(2π·3v); the bitangent points up the image (−v).
            const double u = (x + 0.5) / size, v = (y + 0.5) / size, k = 2.0 * 3.14159265358979;
            const double dh_du = 0.04 * 6 * k * std::cos(k * 6 * u) * std::sin(k * 3 * v);
            const double dh_dv = 0.04 * 3 * k * std::sin(k * 6 * u) * std::cos(k * 3 * v);
            const glm::dvec3 n = glm::normalize(glm::dvec3(-dh_du, dh_dv, 1.0));
            std::uint8_t* p = &rgba[std::size_t(y * size + x) * 4];
            for (int c = 0; c < 3; ++c) p[c] = std::uint8_t(std::lround((n[c] * 0.5 + 0.5) * 255.0));
            p[3] = 255;
        }
    }
    return Texture::from_pixels("bumps", size, size, rgba.data(), 4, 8, false, Sampler{});
}

TEST(Conformance, NormalMappedSphereMatchesMesa) {
    // Not gl_compat (fixed-function GL has no normal maps): per-pixel Blinn-Phong as the
    // peer's GLSL computes it, with the lecture's normal-mapping step added on both sides.
    Scene scene;
    constexpr int segments = 64, rings = 32;
    Primitive sphere = make_uv_sphere(segments, rings, 1.0f);
    for (int r = 0; r <= rings; ++r) {  // the sphere's own grid: u around, v from the top pole down
        for (int k = 0; k <= segments; ++k) sphere.texcoords.emplace_back(float(k) / segments, float(r) / rings);
    }
    generate_tangents(sphere, 0);
    Material m = material("bumpy", {0.7f, 0.45f, 0.3f}, glm::vec3(0.5f), 30.0f);
    GltfMaterialInputs in;
    in.map(MapSlot::normal).texture = 0;
    in.normal_scale = 1.0f;
    m.gltf = in;
    // The classic parameters stay the config's: only the normal map varies per point.
    m.fixed.ambient = m.fixed.diffuse = m.fixed.specular = m.fixed.emission = m.fixed.shininess = m.fixed.alpha = true;
    scene.textures.push_back(bump_map());
    add(scene, std::move(sphere), m, glm::mat4(1.0f));
    scene.world_bounds = compute_world_bounds(scene);
    const Config config = parse_config(
        "image: {width: 320, height: 240, background: [0.05, 0.05, 0.08, 1]}\nambient: [0.2, 0.2, 0.2]\n"
        "camera: {eye: [0.4, 0.8, 3.2], target: [0, 0, 0], fov_y: 45, near: 0.5, far: 30}\n"
        "shading: {mode: phong, specular: blinn, local_viewer: true}\n"
        "lights: [{type: directional, direction: [-0.5, -0.6, -0.7], diffuse: [0.8, 0.8, 0.8], specular: [0.5, 0.5, "
        "0.5]}]\n",
        "normal_map.yaml");
    RenderPlan plan = make_plan(scene, config);
    plan.threads = 2;
    const RenderResult r = render(scene, plan);
    EXPECT_NE(r.stats.kernel.find("_maps"), std::string::npos) << r.stats.kernel;
    const Image mesa = render_with_mesa(scene, plan);
    const Agreement a = agreement(r.beauty, mesa);
    // And the map matters: without it the sphere is far from Mesa's bumpy one.
    Scene flat = scene;
    flat.materials[0].gltf.reset();
    const Agreement without = agreement(render(flat, plan).beauty, mesa);
    std::printf(
        "conformance %-30s PSNR %6.2f dB  pixels off > 2/255: %6.3f %%  max %2d codes  | without the map: %6.2f dB\n",
        "normal_map_phong", a.psnr, 100.0 * a.pixels_over_2, a.max_codes, without.psnr);
    EXPECT_GE(a.psnr, 45.0);
    EXPECT_LT(without.psnr, 40.0);
}

/// A 2×2 plane at y = 0 (normal +y), diffuse 0.5, nothing else, seen from above or from
/// below with one white directional light from above or from below; its centre pixel.
struct PlaneView {
    bool double_sided, camera_below, light_below;
    const char* two_sided;  ///< the config's value: "true", "false" or "" (unset)
};

RenderPlan plane_plan(const Scene& scene, const PlaneView& v, bool gl_compat, const char* mode) {
    std::string yaml = std::string("gl_compat: ") + (gl_compat ? "true" : "false") +
                       "\nimage: {width: 33, height: 33, background: [0, 0, 0, 1]}\nambient: [0, 0, 0]\n"
                       "shading: {mode: " +
                       mode + (*v.two_sided ? std::string(", two_sided: ") + v.two_sided : "") +
                       ", flat: provoking}\n"
                       "lights: [{type: directional, direction: [0, " +
                       (v.light_below ? "1" : "-1") +
                       ", 0], diffuse: [1, 1, 1], specular: [0, 0, 0], ambient: [0, 0, 0]}]\n"
                       "camera: {eye: [0, " +
                       (v.camera_below ? "-3" : "3") + ", 0], target: [0, 0, 0], up: [0, 0, 1], fov_y: 20}\n";
    RenderPlan plan = make_plan(scene, parse_config(yaml, "plane.yaml"));
    plan.threads = 1;
    return plan;
}

Scene plane(bool double_sided) {
    Scene scene;
    Material m = material("plane", glm::vec3(0.5f), glm::vec3(0.0f), 1.0f);
    m.ambient = glm::vec3(0.0f);
    m.double_sided = double_sided;
    add(scene, grid(1.0f, 2), m, glm::mat4(1.0f));
    scene.world_bounds = compute_world_bounds(scene);
    return scene;
}

// GL's rule (GL-REFERENCE: GL_LIGHT_MODEL_TWO_SIDE): a drawn back face is lit with the
// flipped normal when two-sided lighting is on and with the front normal when it is
// off; culling is separate. glTF's doubleSided decides culling, and two-sided lighting
// when the config leaves it unset. Closed form: 0.5·max(n·l, 0), n the normal used.
TEST(TwoSided, APlaneSeenFromBothSidesIsLitAsGLSaysWithAndWithoutGlCompatAndMesaAgrees) {
    const PlaneView views[] = {
        // Seen from below, lit from below: only the flipped normal faces the light.
        {true, true, true, "true"},
        {true, true, true, "false"},
        {true, true, true, ""},
        // Seen from below, lit from above: only the front normal faces the light.
        {true, true, false, "true"},
        {true, true, false, "false"},
        {true, true, false, ""},
        // Single-sided from below: culled whatever the config says.
        {false, true, true, "true"},
        {false, true, false, "false"},
        {false, true, false, ""},
        // From above: the front face, the same in every case.
        {true, false, false, "true"},
        {true, false, false, "false"},
        {false, false, false, ""},
    };
    for (const PlaneView& v : views) {
        const bool front_facing = !v.camera_below;
        const bool flipped = !front_facing && v.double_sided && std::string(v.two_sided) != "false";
        const float n_dot_l = (flipped ? -1.0f : 1.0f) * (v.light_below ? -1.0f : 1.0f);
        const float expected = front_facing || v.double_sided ? 0.5f * std::max(n_dot_l, 0.0f) : 0.0f;
        const Scene scene = plane(v.double_sided);
        for (bool gl_compat : {false, true}) {
            for (const char* mode : {"flat", "gouraud", "phong"}) {
                const RenderPlan plan = plane_plan(scene, v, gl_compat, mode);
                const Image image = render(scene, plan).beauty;
                const glm::vec4 centre = image.pixels[std::size_t(16 * 33 + 16)];
                const std::string what = std::string(v.double_sided ? "double" : "single") + "-sided, camera " +
                                         (v.camera_below ? "below" : "above") + ", light " +
                                         (v.light_below ? "below" : "above") + ", two_sided '" + v.two_sided + "', " +
                                         mode + (gl_compat ? ", gl_compat" : "");
                EXPECT_NEAR(centre.r, expected, 1e-6f) << what;
                EXPECT_FLOAT_EQ(centre.a, 1.0f) << what;
                if (!gl_compat) continue;
                // Fixed-function GL for flat (provoking vertex) and Gouraud, the lecture's GLSL for Phong.
                const glm::vec4 mesa = render_with_mesa(scene, plan).pixels[std::size_t(16 * 33 + 16)];
                EXPECT_NEAR(mesa.r, expected, 1.0f / 255.0f) << what << " (Mesa)";
            }
        }
    }
}

// docs/gl_compat.md's count of the cases ("compares both in 8-bit sRGB codes (N cases)").
TEST(Conformance, TheDocsCountTheCasesThereAre) {
    std::ifstream readme(test::source_dir() / "docs" / "gl_compat.md");
    const std::string text((std::istreambuf_iterator<char>(readme)), std::istreambuf_iterator<char>());
    std::smatch m;
    ASSERT_TRUE(std::regex_search(text, m, std::regex(R"(8-bit sRGB codes \((\d+) cases)"))) << "the sentence moved";
    EXPECT_EQ(std::stoul(m[1]), std::size(cases));
}

INSTANTIATE_TEST_SUITE_P(Mesa, Conformance, ::testing::ValuesIn(cases),
                         [](const ::testing::TestParamInfo<Case>& param) { return std::string(param.param.name); });

}  // namespace
}  // namespace shade
