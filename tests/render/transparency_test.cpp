// Transparency: glTF's alpha modes on the Khronos AlphaBlendModeTest model,
// and sorted blending against the analytic over-composite.
#include <algorithm>
#include <array>

#include <gtest/gtest.h>

#include "core/config/config.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "tests/test_util.h"

namespace shade {
namespace {

// ---- AlphaBlendModeTest -------------------------------------------------------

glm::vec3 patch_mean(const Image& image, int x0, int y0, int x1, int y1) {
    glm::vec3 sum(0.0f);
    for (int y = y0; y < y1; ++y) {
        for (int x = x0; x < x1; ++x) sum += glm::vec3(image.at(x, y));
    }
    return sum / float((x1 - x0) * (y1 - y0));
}

/// One render for the three checks: the model's textures (base, metallic-roughness,
/// normal, occlusion, 2k each) dominate, and gtest's shards would each load them.
class AlphaBlendModeTest : public ::testing::Test {
protected:
    static void SetUpTestSuite() {
        Scene scene = load_gltf(test::models_dir() / "AlphaBlendModeTest/glTF/AlphaBlendModeTest.gltf");
        // Unlit by lights, lit by a white global ambient: pixels are the textures' colours.
        // The bed is made black, so what shows through a cut or a blend is known.
        Config config = parse_config(
            "image: {width: 960, height: 400, background: [0.2, 0.2, 0.2, 1]}\n"
            "camera: {eye: [0, 1.1, 6.5], target: [0, 1.1, 0], fov_y: 38}\n"
            "ambient: [1, 1, 1]\nscene_lights: replace\n"
            "materials: {MatBed: {ambient: [0, 0, 0], diffuse: [0, 0, 0]}}\n",
            "alpha.yaml");
        apply_material_overrides(config, scene);
        image_ = new Image(render(scene, make_plan(scene, config)).beauty);
    }
    static void TearDownTestSuite() { delete image_; }
    static Image* image_;
};
Image* AlphaBlendModeTest::image_ = nullptr;

TEST_F(AlphaBlendModeTest, OpaqueIgnoresTheAlphaBlendFollowsItMaskCutsAtEachCutoff) {
    {
        SCOPED_TRACE("OPAQUE");
        // The texture's alpha ramps from 0 at the top to 1 at the bottom: OPAQUE shows both ends alike.
        const glm::vec3 top = patch_mean(*image_, 200, 140, 250, 160), bottom = patch_mean(*image_, 200, 245, 250, 265);
        EXPECT_NEAR(top.g, bottom.g, 0.01f);
        EXPECT_GT(top.g, 0.5f);
        // The green check next to the OPAQUE label stays; its zero alpha must not hide it.
        const glm::vec3 check = patch_mean(*image_, 225, 298, 240, 308);
        EXPECT_GT(check.g - check.r, 0.1f);
    }
    {
        SCOPED_TRACE("BLEND");
        const glm::vec3 top = patch_mean(*image_, 320, 140, 370, 160), bottom = patch_mean(*image_, 320, 245, 370, 265);
        EXPECT_LT(top.g, 0.15f);  // nearly transparent over the black bed
        EXPECT_GT(bottom.g, 0.45f);
        // The red X above the BLEND label has zero alpha: blended away, the green check shows.
        const glm::vec3 check = patch_mean(*image_, 368, 298, 382, 308);
        EXPECT_GT(check.g - check.r, 0.1f);
    }
    {
        SCOPED_TRACE("MASK");
        // Each MASK box is cut where the ramp crosses its cutoff (0.25, 0.5 default, 0.75):
        // above the cut the bed (black) shows, below it the stripes.
        const std::array<std::array<int, 3>, 3> boxes = {{{480, 150, 200}, {615, 190, 225}, {750, 226, 255}}};
        for (const auto& [x, above, below] : boxes) {
            EXPECT_EQ(patch_mean(*image_, x, above - 4, x + 20, above + 4), glm::vec3(0.0f)) << x;
            EXPECT_GT(patch_mean(*image_, x, below - 8, x + 20, below + 8).g, 0.5f) << x;
        }
    }
}

// ---- three overlapping quads ----------------------------------------------------

/// Three emissive quads at depths 1, 2, 3 in front of an orthographic camera,
/// overlapping so that seven regions see every subset of them.
struct QuadScene {
    Scene scene;
    std::array<glm::vec3, 3> colour = {glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1)};
    std::array<float, 3> depth = {1.0f, 2.0f, 3.0f};  ///< distance from the camera
    std::array<glm::vec2, 3> centre = {glm::vec2(-0.3f, 0.2f), glm::vec2(0.3f, 0.2f), glm::vec2(0.0f, -0.3f)};
    float half = 0.5f;
    float alpha = 0.5f;

    explicit QuadScene(const std::array<int, 3>& order) {
        scene.path = "quads";
        for (int q : order) {
            Material m;
            m.name = "q";  // appended: GCC 12 misreports `"q" + std::string&&` (-Wrestrict)
            m.name += std::to_string(q);
            m.ambient = m.diffuse = m.specular = glm::vec3(0.0f);
            m.emission = colour[std::size_t(q)];
            m.alpha = alpha;
            m.alpha_mode = AlphaMode::blend;
            m.double_sided = true;
            Primitive p;
            const glm::vec2 c = centre[std::size_t(q)];
            const float z = -depth[std::size_t(q)];
            p.positions = {{c.x - half, c.y - half, z},
                           {c.x + half, c.y - half, z},
                           {c.x + half, c.y + half, z},
                           {c.x - half, c.y + half, z}};
            p.normals.assign(4, glm::vec3(0, 0, 1));
            p.indices = {0, 1, 2, 0, 2, 3};
            p.material = int(scene.materials.size());
            scene.materials.push_back(m);
            scene.primitives.push_back(p);
            scene.meshes.push_back({m.name, {int(scene.primitives.size()) - 1}});
            scene.instances.push_back({int(scene.meshes.size()) - 1, 0, glm::mat4(1.0f)});
        }
        scene.world_bounds = compute_world_bounds(scene);
    }

    Config config(TransparencySort sort) const {
        Config c;
        c.width = 200;
        c.height = 200;
        c.background = glm::vec4(0, 0, 0, 1);
        c.global_ambient = glm::vec3(0.0f);
        c.scene_lights = SceneLights::replace;
        c.camera.projection = Projection::orthographic;
        c.camera.ortho_height = 1.0f;
        c.camera.eye = glm::vec3(0, 0, 0);
        c.camera.target = glm::vec3(0, 0, -1);
        c.camera.znear = 0.5f;
        c.camera.zfar = 10.0f;
        c.transparency_sort = sort;
        return c;
    }

    bool covers(int q, glm::vec2 p) const {
        const glm::vec2 d = glm::abs(p - centre[std::size_t(q)]);
        return d.x < half && d.y < half;
    }

    /// The over operator applied far to near over the black background.
    glm::vec4 analytic(glm::vec2 p) const {
        glm::vec4 dst(0, 0, 0, 1);
        for (int q : {2, 1, 0}) {  // depth 3, 2, 1
            if (!covers(q, p)) continue;
            dst = glm::vec4(alpha * colour[std::size_t(q)] + (1 - alpha) * glm::vec3(dst), alpha + (1 - alpha) * dst.a);
        }
        return dst;
    }
};

/// A world point of each of the seven overlap regions (and the pixel that sees it).
std::vector<glm::vec2> region_points(const QuadScene& s) {
    std::vector<glm::vec2> points;
    for (int mask = 1; mask < 8; ++mask) {
        for (float y = -0.95f; y < 0.95f && points.size() < std::size_t(mask); y += 0.01f) {
            for (float x = -0.95f; x < 0.95f; x += 0.01f) {
                bool match = true;
                for (int q = 0; q < 3; ++q) {
                    // Keep away from edges: inside or outside by at least 0.03.
                    const glm::vec2 d = glm::abs(glm::vec2(x, y) - s.centre[std::size_t(q)]);
                    const float margin = std::max(d.x, d.y) - s.half;
                    match &= (std::abs(margin) > 0.03f) && ((margin < 0) == bool(mask & (1 << q)));
                }
                if (match) {
                    points.emplace_back(x, y);
                    break;
                }
            }
        }
    }
    return points;
}

glm::ivec2 pixel_of(glm::vec2 p, int size) {
    return {int((p.x + 1.0f) * 0.5f * float(size)), int((1.0f - (p.y + 1.0f) * 0.5f) * float(size))};
}

TEST(Transparency, TriangleSortGivesTheAnalyticOverCompositeForEverySubmissionOrder) {
    std::array<int, 3> order = {0, 1, 2};
    int none_differs = 0;
    do {
        const QuadScene s(order);
        const std::vector<glm::vec2> points = region_points(s);
        ASSERT_EQ(points.size(), 7u);
        for (TransparencySort sort : {TransparencySort::triangle, TransparencySort::exact, TransparencySort::object}) {
            const RenderResult r = render(s.scene, make_plan(s.scene, s.config(sort)));
            for (const glm::vec2& p : points) {
                const glm::ivec2 px = pixel_of(p, 200);
                const glm::vec4 got = r.beauty.at(px.x, px.y), want = s.analytic(p);
                for (int c = 0; c < 4; ++c) {
                    EXPECT_NEAR(got[c], want[c], 1e-6) << to_string(sort) << " order " << order[0] << order[1]
                                                       << order[2] << " at " << p.x << "," << p.y;
                }
            }
        }
        // Submission order: right only where the quads happen to come far to near.
        const RenderResult r = render(s.scene, make_plan(s.scene, s.config(TransparencySort::none)));
        bool differs = false;
        for (const glm::vec2& p : points) {
            const glm::ivec2 px = pixel_of(p, 200);
            differs |= glm::distance(r.beauty.at(px.x, px.y), s.analytic(p)) > 1e-3f;
        }
        const bool far_to_near = order == std::array<int, 3>{2, 1, 0};
        EXPECT_EQ(differs, !far_to_near) << "order " << order[0] << order[1] << order[2];
        none_differs += differs;
    } while (std::next_permutation(order.begin(), order.end()));
    EXPECT_EQ(none_differs, 5);
}

TEST(Transparency, BlendModes) {
    // One quad of colour c and alpha 0.5 over the black opaque background.
    QuadScene s({0, 1, 2});
    const glm::vec2 only_red = region_points(s)[0];
    const glm::ivec2 px = pixel_of(only_red, 200);
    Config c = s.config(TransparencySort::triangle);
    c.blend = BlendMode::additive;
    EXPECT_NEAR(render(s.scene, make_plan(s.scene, c)).beauty.at(px.x, px.y).r, 0.5f, 1e-6f);  // 0 + α·1
    c.blend = BlendMode::premultiplied;
    EXPECT_NEAR(render(s.scene, make_plan(s.scene, c)).beauty.at(px.x, px.y).r, 1.0f, 1e-6f);  // c_s + (1 − α)·0
    c.background = glm::vec4(0.5f, 0.5f, 0.5f, 1.0f);
    c.blend = BlendMode::multiply;
    const glm::vec4 m = render(s.scene, make_plan(s.scene, c)).beauty.at(px.x, px.y);
    EXPECT_NEAR(m.r, 0.5f * (0.5f + 0.5f * 1.0f), 1e-6f);  // c_d ⊗ ((1 − α) + α·c_s)
    EXPECT_NEAR(m.g, 0.5f * 0.5f, 1e-6f);
}

TEST(Transparency, AlphaIsCoverageOverATransparentBackground) {
    QuadScene s({0, 1, 2});
    Config c = s.config(TransparencySort::triangle);
    c.background = glm::vec4(0.0f);
    const RenderResult r = render(s.scene, make_plan(s.scene, c));
    const std::vector<glm::vec2> points = region_points(s);
    const glm::ivec2 one = pixel_of(points[0], 200), three = pixel_of(points[6], 200);
    EXPECT_NEAR(r.beauty.at(one.x, one.y).a, 0.5f, 1e-6f);
    EXPECT_NEAR(r.beauty.at(three.x, three.y).a, 1.0f - 0.125f, 1e-6f);  // 1 − (1 − α)³
    EXPECT_EQ(r.beauty.at(0, 0).a, 0.0f);
}

}  // namespace
}  // namespace shade
