// Khronos sample models that test one glTF feature each, rendered end to end and
// checked against what each model's README says a correct renderer shows: normal
// maps and tangents, texture transforms, uv sets, emissive strength, colour spaces
// per slot, morph targets, quantised attributes, instancing.
#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/config/config.h"
#include "core/output/colour.h"
#include "core/output/metrics.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "tests/test_util.h"

namespace shade {
namespace {

std::filesystem::path model(const std::string& name) { return test::models_dir() / name / "glTF" / (name + ".gltf"); }

/// The pixel position of a world point (pixel centres at half-integers).
glm::dvec2 project(const RenderPlan& plan, const glm::vec3& world) {
    const glm::dvec4 clip = plan.view.clip_from_world * glm::dvec4(glm::dvec3(world), 1.0);
    const glm::dvec3 ndc = glm::dvec3(clip) / clip.w;
    return {(ndc.x + 1.0) * 0.5 * plan.width, (1.0 - ndc.y) * 0.5 * plan.height};
}

glm::vec3 pixel(const Image& image, glm::dvec2 p) { return glm::vec3(image.at(int(p.x), int(p.y))); }

float luma(const glm::vec3& c) { return 0.2126f * c.r + 0.7152f * c.g + 0.0722f * c.b; }

RenderResult render_with(Scene& scene, const std::string& yaml, RenderPlan* plan_out = nullptr, bool aovs = false) {
    const Config config = parse_config(yaml, "test.yaml");
    apply_material_overrides(config, scene);
    RenderPlan plan = make_plan(scene, config);
    plan.threads = 2;
    plan.aovs = aovs;
    RenderResult r = render(scene, plan);
    if (plan_out) *plan_out = plan;
    return r;
}

// ---- texture coordinates, transforms, uv sets ------------------------------------

/// Checks a slot's mapping point by point: inside every triangle whose material fills
/// `slot`, the rendered pixel must be `expected(texel)` for the nearest texel of the
/// slot's texture at the slot's (transformed) uv. Only points whose texel
/// neighbourhood (a pixel's footprint and one more) is uniform are checked, so
/// filtering and rounding cannot decide.
struct MappingCheck {
    std::size_t checked = 0, matched = 0;
};

MappingCheck check_mapping(const Scene& scene, const RenderPlan& plan, const RenderResult& render, MapSlot slot,
                           const std::function<glm::vec3(const Material&, const glm::vec4&)>& expected) {
    MappingCheck check;
    const Image& image = render.beauty;
    for (const Instance& inst : scene.instances) {
        for (int pi : scene.meshes[std::size_t(inst.mesh)].primitives) {
            const Primitive& prim = scene.primitives[std::size_t(pi)];
            if (prim.material < 0) continue;
            const Material& m = scene.materials[std::size_t(prim.material)];
            if (!m.has_map(slot)) continue;
            const TextureSlot& s = m.gltf->map(slot);
            const Texture& texture = scene.textures[std::size_t(s.texture)];
            const MipLevel& level = texture.levels[0];
            const auto& uvs = s.texcoord == 1 ? prim.texcoords1 : prim.texcoords;
            auto texel_at = [&](int x, int y) {
                x = std::clamp(x, 0, level.width - 1);
                y = std::clamp(y, 0, level.height - 1);
                return texture.texel(0, x, y);
            };
            for (std::size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
                const std::uint32_t* v = &prim.indices[t];
                // Texels per pixel along an edge: the neighbourhood that must be uniform
                // covers what a pixel's footprint can reach.
                auto screen = [&](std::uint32_t k) {
                    return project(plan, glm::vec3(inst.world_from_object * glm::vec4(prim.positions[k], 1.0f)));
                };
                auto texel_pos = [&](std::uint32_t k) {
                    return glm::vec2(s.uv_transform * glm::vec3(uvs[k], 1.0f)) *
                           glm::vec2(float(level.width), float(level.height));
                };
                double ratio = 1.0;
                for (int e = 0; e < 3; ++e) {
                    const double pixels = glm::length(screen(v[(e + 1) % 3]) - screen(v[e]));
                    const double texels = glm::length(texel_pos(v[(e + 1) % 3]) - texel_pos(v[e]));
                    if (pixels > 0.0) ratio = std::max(ratio, texels / pixels);
                }
                // Trilinear filtering at that minification reaches two of its texels.
                const int radius = 1 + 2 * int(std::ceil(ratio));
                constexpr int steps = 24;
                for (int i = 1; i < steps; ++i) {
                    for (int j = 1; i + j < steps; ++j) {
                        const float b1 = float(i) / float(steps), b2 = float(j) / float(steps), b0 = 1.0f - b1 - b2;
                        const glm::vec3 p =
                            b0 * prim.positions[v[0]] + b1 * prim.positions[v[1]] + b2 * prim.positions[v[2]];
                        const glm::vec2 uv = b0 * uvs[v[0]] + b1 * uvs[v[1]] + b2 * uvs[v[2]];
                        const glm::vec2 st = glm::vec2(s.uv_transform * glm::vec3(uv, 1.0f));
                        const glm::vec3 world = glm::vec3(inst.world_from_object * glm::vec4(p, 1.0f));
                        const glm::dvec2 at = project(plan, world);
                        if (at.x < 0 || at.y < 0 || at.x >= plan.width || at.y >= plan.height) continue;
                        // Hidden behind another surface (the depth AOV is the nearest)?
                        const float depth = glm::dot(world - plan.view.eye, plan.view.forward);
                        const float seen =
                            render.aovs
                                ->depth[std::size_t(int(at.y)) * std::size_t(plan.width) + std::size_t(int(at.x))];
                        if (std::abs(seen - depth) > 1e-3f * std::abs(depth) + 1e-4f) continue;
                        const int tx = int(std::floor(st.x * float(level.width))),
                                  ty = int(std::floor(st.y * float(level.height)));
                        const glm::vec4 centre = texel_at(tx, ty);
                        bool uniform = true;
                        for (int dy = -radius; dy <= radius && uniform; ++dy) {
                            for (int dx = -radius; dx <= radius && uniform; ++dx)
                                uniform = glm::length(texel_at(tx + dx, ty + dy) - centre) < 1e-4f;
                        }
                        if (!uniform) continue;
                        ++check.checked;
                        check.matched += glm::length(pixel(image, at) - expected(m, centre)) < 0.02f;
                    }
                }
            }
        }
    }
    return check;
}

/// Lit by a white global ambient only: a dielectric's pixel is its base colour.
constexpr const char* ambient_only = "ambient: [1, 1, 1]\nscene_lights: replace\nimage: {width: 640, height: 480}\n";

TEST(GltfSamples, TextureTransformTestCellsShowTheirTransformedTexture) {
    Scene scene = load_gltf(model("TextureTransformTest"));
    RenderPlan plan;
    const RenderResult image = render_with(scene, ambient_only, &plan, true);
    const MappingCheck check = check_mapping(
        scene, plan, image, MapSlot::base_color,
        [](const Material& m, const glm::vec4& t) { return glm::vec3(m.gltf->base_color) * glm::vec3(t); });
    EXPECT_GT(check.checked, 500u);
    EXPECT_GE(double(check.matched), 0.99 * double(check.checked)) << check.matched << " of " << check.checked;
    std::size_t transformed = 0;
    for (const Material& m : scene.materials)
        transformed += m.has_map(MapSlot::base_color) && m.gltf->map(MapSlot::base_color).transformed;
    EXPECT_EQ(transformed, 6u);
}

TEST(GltfSamples, TextureTransformTestArrowsPointAtTheGreenMarkers) {
    // The check above follows our own transform; this one follows the README: with the
    // marker quads taken away, the arrow's head lies where the green "correct" marker
    // stood, not at the red "wrong direction" or the yellow "not applied" one.
    Scene scene = load_gltf(model("TextureTransformTest"));
    std::vector<Instance> markers, cells;
    for (const Instance& inst : scene.instances) {
        (scene.nodes[std::size_t(inst.node)].name.find(" - ") != std::string::npos ? markers : cells).push_back(inst);
    }
    ASSERT_EQ(markers.size(), 6u);
    scene.instances = cells;
    RenderPlan plan;
    // A white background: only the arrow is black.
    const Image image =
        render_with(
            scene,
            "ambient: [1, 1, 1]\nscene_lights: replace\nimage: {width: 960, height: 720, background: [1, 1, 1, 1]}\n",
            &plan)
            .beauty;
    for (const Instance& m : markers) {
        const std::string& name = scene.nodes[std::size_t(m.node)].name;
        Bounds b;
        for (int p : scene.meshes[std::size_t(m.mesh)].primitives) {
            for (const glm::vec3& v : scene.primitives[std::size_t(p)].positions)
                b.extend(glm::vec3(m.world_from_object * glm::vec4(v, 1.0f)));
        }
        // The arrow's head touches its marker's corner: look for black within twice the
        // marker's half size around where it stood.
        const glm::dvec2 centre = project(plan, b.center());
        const double r = std::abs(project(plan, b.max).x - project(plan, b.min).x) / 2.0;
        int black = 0;
        for (int dy = -int(2 * r); dy <= int(2 * r); ++dy) {
            for (int dx = -int(2 * r); dx <= int(2 * r); ++dx)
                black += luma(pixel(image, centre + glm::dvec2(dx, dy))) < 0.1f;
        }
        if (name.find("Correct") != std::string::npos) {
            EXPECT_GT(black, 5) << name << ": the arrow should point here";
        } else {
            EXPECT_EQ(black, 0) << name << ": the arrow should not point here";
        }
    }
}

TEST(GltfSamples, MultiUvTestReadsEachSlotsOwnUvSet) {
    Scene scene = load_gltf(model("MultiUVTest"));
    ASSERT_FALSE(scene.primitives[0].texcoords1.empty());
    const Material& m = scene.materials[0];
    ASSERT_TRUE(m.has_map(MapSlot::emissive));
    EXPECT_EQ(m.gltf->map(MapSlot::emissive).texcoord, 1);
    EXPECT_EQ(m.gltf->map(MapSlot::base_color).texcoord, 0);
    // Emission alone (no light, no ambient): the pixel is the emissive texel at TEXCOORD_1.
    RenderPlan plan;
    const RenderResult emissive = render_with(
        scene, "ambient: [0, 0, 0]\nscene_lights: replace\nimage: {width: 640, height: 480}\n", &plan, true);
    const MappingCheck e = check_mapping(scene, plan, emissive, MapSlot::emissive,
                                         [](const Material&, const glm::vec4& t) { return glm::vec3(t); });
    EXPECT_GT(e.checked, 200u);
    EXPECT_GE(double(e.matched), 0.98 * double(e.checked)) << e.matched << " of " << e.checked;
    // Ambient alone, emission fixed to zero: the base texel at TEXCOORD_0 (a rough metal: ambient = base).
    Scene base_scene = load_gltf(model("MultiUVTest"));
    const RenderResult base = render_with(
        base_scene, std::string(ambient_only) + "materials: {Material: {emission: [0, 0, 0]}}\n", &plan, true);
    const MappingCheck b = check_mapping(base_scene, plan, base, MapSlot::base_color,
                                         [](const Material&, const glm::vec4& t) { return glm::vec3(t); });
    EXPECT_GT(b.checked, 200u);
    EXPECT_GE(double(b.matched), 0.98 * double(b.checked)) << b.matched << " of " << b.checked;
}

// ---- emission and colour spaces ----------------------------------------------------

/// The pixel at each named node's origin (its mesh's centre, facing the camera).
glm::vec3 at_node(const Scene& scene, const RenderPlan& plan, const Image& image, const std::string& name) {
    for (const Instance& inst : scene.instances) {
        if (scene.nodes[std::size_t(inst.node)].name == name)
            return pixel(image, project(plan, glm::vec3(inst.world_from_object[3])));
    }
    ADD_FAILURE() << "no node " << name;
    return glm::vec3(0.0f);
}

TEST(GltfSamples, EmissiveStrengthTestCubesDoubleToTheRight) {
    Scene scene = load_gltf(model("EmissiveStrengthTest"));
    RenderPlan plan;
    const Image image =
        render_with(scene, "ambient: [0, 0, 0]\nscene_lights: replace\nimage: {width: 960, height: 320}\n", &plan)
            .beauty;
    for (int strength : {1, 2, 4, 8, 16}) {
        const glm::vec3 c = at_node(scene, plan, image, "Cube" + std::to_string(strength));
        const glm::vec3 expected = glm::vec3(0.1f, 0.5f, 0.9f) * float(strength);
        EXPECT_NEAR(c.r, expected.r, 1e-4f * float(strength)) << strength;
        EXPECT_NEAR(c.g, expected.g, 1e-4f * float(strength)) << strength;
        EXPECT_NEAR(c.b, expected.b, 1e-4f * float(strength)) << strength;
    }
}

/// The instances whose primitive uses material `index`, as pixel positions.
std::vector<glm::dvec2> centres_of_material(const Scene& scene, const RenderPlan& plan, int index) {
    std::vector<glm::dvec2> out;
    for (const Instance& inst : scene.instances) {
        for (int p : scene.meshes[std::size_t(inst.mesh)].primitives) {
            const Primitive& prim = scene.primitives[std::size_t(p)];
            if (prim.material != index) continue;
            Bounds b;
            for (const glm::vec3& v : prim.positions) b.extend(glm::vec3(inst.world_from_object * glm::vec4(v, 1.0f)));
            out.push_back(project(plan, b.center()));
        }
    }
    return out;
}

TEST(GltfSamples, TextureLinearInterpolationTestFiltersInLinearLight) {
    // A 2×1 texture of black and sRGB green, sampled half way: 0.5 in linear light
    // (decoded, then filtered), as the left sphere's plain emissive factor of 0.5.
    Scene scene = load_gltf(model("TextureLinearInterpolationTest"));
    RenderPlan plan;
    const Image image =
        render_with(scene, "ambient: [0, 0, 0]\nscene_lights: replace\nimage: {width: 800, height: 400}\n", &plan)
            .beauty;
    for (int material : {0, 1}) {
        const std::vector<glm::dvec2> at = centres_of_material(scene, plan, material);
        ASSERT_EQ(at.size(), 1u) << material;
        const glm::vec3 c = pixel(image, at[0]);
        EXPECT_NEAR(c.g, 0.5f, 0.01f) << "material " << material;  // decoding after filtering would give 0.21
        EXPECT_NEAR(c.r, 0.0f, 1e-6f);
    }
}

TEST(GltfSamples, TextureEncodingTestDecodesColourSlotsAndKeepsDataLinear) {
    // Three slots × four ways (factor; 1×1 texture; the same with a gamma chunk; with an
    // ICC profile): base colour and emissive are sRGB-decoded to 0.2462, the
    // metallic-roughness texel 136/255 is roughness 0.5333 as stored. Each row's four
    // spheres must look alike.
    Scene scene = load_gltf(model("TextureEncodingTest"));
    RenderPlan plan;
    const Image image = render_with(scene, "image: {width: 1200, height: 900}\n", &plan).beauty;
    const float code136 = srgb_decode(136.0f / 255.0f);
    for (int row = 0; row < 3; ++row) {
        std::vector<glm::vec3> means;
        for (int column = 0; column < 4; ++column) {
            const std::vector<glm::dvec2> at = centres_of_material(scene, plan, 4 * row + column);
            ASSERT_EQ(at.size(), 1u);
            // A window around the centre: the highlight's spread is what roughness decides.
            glm::vec3 sum(0.0f);
            int n = 0;
            for (int dy = -12; dy <= 12; ++dy) {
                for (int dx = -12; dx <= 12; ++dx, ++n) sum += pixel(image, at[0] + glm::dvec2(dx, dy));
            }
            means.push_back(sum / float(n));
        }
        for (int column = 1; column < 4; ++column) {
            // 3 %: the spheres stand at different places under the headlight. Decoding the
            // metallic-roughness texel from sRGB would make the exponent 544 instead of 23.
            EXPECT_NEAR(means[std::size_t(column)].g, means[0].g, 0.03f * std::max(0.1f, means[0].g))
                << "row " << row << " column " << column << ": " << means[0].g << " " << means[1].g << " " << means[2].g
                << " " << means[3].g;
        }
    }
    EXPECT_NEAR(scene.textures[std::size_t(scene.materials[1].base_color_texture)].texel(0, 0, 0).g, code136, 1e-6f);
    const Material& mr = scene.materials[9];
    ASSERT_TRUE(mr.has_map(MapSlot::metallic_roughness));
    EXPECT_NEAR(scene.textures[std::size_t(mr.gltf->map(MapSlot::metallic_roughness).texture)].texel(0, 0, 0).g,
                136.0f / 255.0f, 1e-6f);
}

// ---- normal maps -----------------------------------------------------------------------

/// The covered cells of a grid-like model, found from the coverage: runs of covered
/// columns × runs of covered rows, a run several cells wide (cells that touch) split
/// into square pieces.
std::vector<std::array<int, 4>> cells(const Image& image) {
    auto runs = [](const std::vector<int>& count, int min_length) {
        std::vector<std::array<int, 2>> out;
        int start = -1;
        for (int i = 0; i <= int(count.size()); ++i) {
            const bool on = i < int(count.size()) && count[std::size_t(i)] > 0;
            if (on && start < 0) start = i;
            if (!on && start >= 0) {
                if (i - start >= min_length) out.push_back({start, i});
                start = -1;
            }
        }
        return out;
    };
    std::vector<int> rows(std::size_t(image.height), 0);
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) rows[std::size_t(y)] += image.at(x, y).a > 0.5f;
    }
    std::vector<std::array<int, 4>> out;
    for (const auto& r : runs(rows, 24)) {
        // Columns counted within the row's band only: perspective shifts lower rows.
        std::vector<int> columns(std::size_t(image.width), 0);
        for (int y = r[0]; y < r[1]; ++y) {
            for (int x = 0; x < image.width; ++x) columns[std::size_t(x)] += image.at(x, y).a > 0.5f;
        }
        for (const auto& c : runs(columns, 24)) {
            const int pieces = std::max(1, int(std::lround(double(c[1] - c[0]) / double(r[1] - r[0]))));
            for (int k = 0; k < pieces; ++k) {
                out.push_back({c[0] + (c[1] - c[0]) * k / pieces, r[0], c[0] + (c[1] - c[0]) * (k + 1) / pieces, r[1]});
            }
        }
    }
    return out;
}

/// The mean luma of the cell's quarter toward (sx, sy) minus that of the opposite
/// quarter, over the central square of the cell (the sphere).
float lit_toward(const Image& image, const std::array<int, 4>& cell, int sx, int sy) {
    const int cx = (cell[0] + cell[2]) / 2, cy = (cell[1] + cell[3]) / 2, r = (cell[2] - cell[0]) / 4;
    float toward = 0.0f, away = 0.0f;
    for (int dy = -r; dy < r; ++dy) {
        for (int dx = -r; dx < r; ++dx) {
            const float l = luma(glm::vec3(image.at(cx + dx, cy + dy)));
            const int s = (sx != 0 ? (dx < 0 ? -1 : 1) * sx : (dy < 0 ? -1 : 1) * sy);
            (s > 0 ? toward : away) += l;
        }
    }
    return (toward - away) / float(4 * r * r);
}

/// Lit from the upper left, only diffuse: every sphere, geometric or normal-mapped,
/// is brighter on its upper-left side. A wrong bitangent sign or a flipped green
/// channel turns one of the two gradients around.
void expect_lit_from_upper_left(Scene& scene, std::size_t min_cells) {
    const std::filesystem::path file = scene.path;
    const Image image = render_with(scene,
                                    "image: {width: 960, height: 720, background: [0, 0, 0, 0]}\nambient: [0, 0, 0]\n"
                                    "lights: [{type: directional, direction: [1, -1, -1], specular: [0, 0, 0]}]\n")
                            .beauty;
    std::size_t checked = 0;
    for (const auto& cell : cells(image)) {
        if (cell[2] - cell[0] < 30 || cell[3] - cell[1] < 30) continue;  // labels
        const float left = lit_toward(image, cell, -1, 0), up = lit_toward(image, cell, 0, -1);
        if (std::abs(left) < 1e-3f && std::abs(up) < 1e-3f) continue;  // a dark (metal) cell: no diffuse to judge by
        ++checked;
        EXPECT_GT(left, 0.0f) << file.filename() << " cell at " << cell[0] << "," << cell[1];
        EXPECT_GT(up, 0.0f) << file.filename() << " cell at " << cell[0] << "," << cell[1];
    }
    EXPECT_GE(checked, min_cells) << file.filename();
}

TEST(GltfSamples, NormalTangentTestSpheresAreLitWhereTheLightIs) {
    // No TANGENT in the file: the generated tangents decide every normal-mapped cell.
    Scene scene = load_gltf(model("NormalTangentTest"));
    EXPECT_TRUE(scene.primitives[0].tangents_generated);
    expect_lit_from_upper_left(scene, 20);
}

TEST(GltfSamples, NormalTangentMirrorTestMirroredAndUnmirroredAgree) {
    // TANGENT from the file, with mirrored uvs on half the cells: the file's tangents
    // and the generated ones must both light every cell from the light's side.
    Scene scene = load_gltf(model("NormalTangentMirrorTest"));
    EXPECT_FALSE(scene.primitives[0].tangents_generated);
    expect_lit_from_upper_left(scene, 20);
    Primitive& p = scene.primitives[0];
    p.tangents.clear();
    generate_tangents(p, 0);
    expect_lit_from_upper_left(scene, 20);
}

// ---- geometry ----------------------------------------------------------------------------

TEST(GltfSamples, MorphTargetsTakeTheMeshsAndTheNodesWeights) {
    for (const char* name : {"morph.gltf", "morph-node-weights.gltf"}) {
        const std::filesystem::path file = test::source_dir() / "examples" / "scenes" / name;
        const Scene scene = load_gltf(file);
        std::ifstream in(file);
        const nlohmann::json expected = nlohmann::json::parse(in)["extras"]["expected_bounds"];
        for (int a = 0; a < 3; ++a) {
            EXPECT_FLOAT_EQ(scene.world_bounds.min[a], expected["min"][std::size_t(a)].get<float>())
                << name << " axis " << a;
            EXPECT_FLOAT_EQ(scene.world_bounds.max[a], expected["max"][std::size_t(a)].get<float>())
                << name << " axis " << a;
        }
    }
}

TEST(GltfSamples, QuantisedAttributesRenderAsTheirFloatOriginal) {
    // KHR_mesh_quantization: normalised SHORT positions, BYTE normals, USHORT uvs. The
    // float file holds the same values dequantised, so the renders are identical.
    const std::filesystem::path dir = test::source_dir() / "examples" / "scenes";
    const std::string yaml =
        "image: {width: 320, height: 240}\ncamera: {eye: [140, 160, 320], target: [10, 80, 0], fov_y: 40}\n";
    Scene quantised = load_gltf(dir / "duck-quantized.gltf");
    Scene dequantised = load_gltf(dir / "duck-dequantized.gltf");
    EXPECT_TRUE(quantised.ignored.empty());
    const Image a = render_with(quantised, yaml).beauty;
    const Image b = render_with(dequantised, yaml).beauty;
    EXPECT_EQ(a.pixels, b.pixels);
    // And close to the Duck it was made from (positions within half a quantisation step).
    Scene duck = load_gltf(test::models_dir() / "Duck" / "glTF-Binary" / "Duck.glb");
    EXPECT_GT(psnr(a, render_with(duck, yaml).beauty), 35.0);
}

TEST(GltfSamples, SimpleInstancingDrawsEveryInstance) {
    const Scene scene = load_gltf(model("SimpleInstancing"));
    EXPECT_EQ(scene.instances.size(), 125u);
    EXPECT_TRUE(scene.ignored.empty());
}

TEST(GltfSamples, MeshPrimitiveModesDrawsTheTrianglesAndNamesWhatItSkips) {
    const Scene scene = load_gltf(model("MeshPrimitiveModes"));
    std::size_t triangle_primitives = 0;
    for (const Mesh& m : scene.meshes) triangle_primitives += m.primitives.size();
    EXPECT_EQ(triangle_primitives, 3u);   // TRIANGLES, TRIANGLE_STRIP, TRIANGLE_FAN
    ASSERT_EQ(scene.ignored.size(), 4u);  // POINTS, LINES, LINE_LOOP, LINE_STRIP
    EXPECT_EQ(scene.ignored[0].feature, "POINTS primitive");
}

// ---- the AOV identity with every map on ---------------------------------------------------

TEST(GltfSamples, AovsSumToTheBeautyWithEveryMap) {
    Scene scene = load_gltf(model("NormalTangentMirrorTest"));
    for (const char* shading : {"phong", "gouraud"}) {
        const Config config = parse_config(
            std::string("image: {width: 320, height: 240, background: [0, 0, 0, 0]}\n") + "shading: {mode: " + shading +
                "}\n" + "lights: [{type: point, position: [2, 3, 4], color: [1, 1, 1], intensity: 20}]\n",
            "aov.yaml");
        RenderPlan plan = make_plan(scene, config);
        plan.aovs = true;
        const RenderResult r = render(scene, plan);
        ASSERT_TRUE(r.aovs);
        const AovImages& a = *r.aovs;
        EXPECT_EQ(r.stats.kernel, "generic_aov");
        double worst = 0.0, ambient = 0.0;
        for (std::size_t i = 0; i < r.beauty.pixels.size(); ++i) {
            const glm::vec3 sum = glm::vec3(a.ambient.pixels[i]) + glm::vec3(a.diffuse.pixels[i]) +
                                  glm::vec3(a.specular.pixels[i]) + glm::vec3(a.emission.pixels[i]) +
                                  glm::vec3(a.fog.pixels[i]);
            for (int c = 0; c < 3; ++c) worst = std::max(worst, double(std::abs(sum[c] - r.beauty.pixels[i][c])));
            ambient += a.ambient.pixels[i].g;
        }
        EXPECT_LT(worst, 1e-6) << shading;
        EXPECT_GT(ambient, 1.0) << shading;
        const nlohmann::json maps = features_json(plan.features)["maps"];
        EXPECT_EQ(maps, nlohmann::json({"base_color", "metallic_roughness", "normal", "occlusion"})) << shading;
    }
}

}  // namespace
}  // namespace shade
