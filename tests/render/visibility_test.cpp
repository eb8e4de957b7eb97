// A tile's visibility (core/render/visibility.h): the depth test and its ties, MASK's alpha
// test, BLEND fragments kept in front of the opaque surface, and their grouping.
#include "core/render/visibility.h"

#include <gtest/gtest.h>

#include "core/render/raster.h"

namespace shade {
namespace {

/// A frame of axis-aligned quads in one 64×64 tile, each its own draw.
struct QuadFrame {
    static constexpr int size = 64;
    Frame frame;
    RenderPlan plan;
    Primitive primitive;  // no vertex colours
    std::vector<std::uint32_t> list;

    QuadFrame() { frame.plan = &plan; }
    /// Pixels [x0, x1) × [y0, y1) at NDC depth z, with `material`: four vertices of its
    /// own and two triangles.
    void add(double x0, double y0, double x1, double y1, double z, const Material& material) {
        Draw d;
        d.primitive = &primitive;
        d.material = material;
        frame.draws.push_back(d);
        const auto first = std::uint32_t(frame.screen.size());
        frame.varyings.resize(
            first + 4, Varyings{glm::vec3(0.0f), glm::vec3(0.0f, 0.0f, 1.0f), glm::vec2(0.0f), glm::vec4(1.0f), 1.0f});
        frame.screen.resize(first + 4);
        const double corners[4][2] = {{x0, y0}, {x0, y1}, {x1, y1}, {x1, y0}};
        for (std::uint32_t k = 0; k < 4; ++k) {
            const glm::dvec4 clip(corners[k][0] / size * 2.0 - 1.0, 1.0 - corners[k][1] / size * 2.0, z, 1.0);
            EXPECT_TRUE(project_vertex(clip, size, size, frame.screen[first + k]));
        }
        const std::uint32_t draw = std::uint32_t(frame.draws.size() - 1);
        for (const auto& [a, b, c] :
             {std::array{first, first + 1, first + 2}, std::array{first, first + 2, first + 3}}) {
            TriangleRecord t;
            EXPECT_TRUE(setup_record({&frame.screen[a], &frame.screen[b], &frame.screen[c]}, {a, b, c}, size, size,
                                     CullMode::none, draw, 0, t));
            list.push_back(std::uint32_t(frame.triangles.size()));
            frame.triangles.push_back(t);
        }
    }
    TileVisibility visibility(TileBuffers& buffers, std::uint32_t first_transparent,
                              TransparencySort sort = TransparencySort::triangle) {
        static const std::vector<glm::i64vec2> centre = sample_pattern(1);
        TileVisibility vis;
        vis.x1 = vis.y1 = size - 1;
        vis.samples = 1;
        vis.sample_offsets = centre.data();
        tile_visibility(frame, {&list, first_transparent}, first_transparent < frame.triangles.size(), sort, vis,
                        buffers);
        return vis;
    }
    static std::size_t at(int x, int y) { return std::size_t(y * 64 + x); }
};

Material opaque() { return Material{}; }

TEST(Visibility, TheNearestSurfaceOwnsTheSampleAndTheFirstKeepsATie) {
    QuadFrame q;
    q.add(0, 0, 32, 32, 0.5, opaque());     // triangles 0, 1: far
    q.add(16, 16, 48, 48, -0.5, opaque());  // 2, 3: near, drawn second
    q.add(40, 40, 64, 64, -0.5, opaque());  // 4, 5: the same depth as the near quad, drawn after it
    TileBuffers b;
    const TileVisibility vis = q.visibility(b, 6);
    EXPECT_TRUE(vis.owner[q.at(8, 8)] == 0 || vis.owner[q.at(8, 8)] == 1);
    EXPECT_GE(vis.owner[q.at(20, 20)], 2);  // the near quad, though drawn later
    EXPECT_LE(vis.owner[q.at(20, 20)], 3);
    EXPECT_LE(vis.owner[q.at(44, 44)], 3);  // a tie: the first drawn keeps it
    EXPECT_GE(vis.owner[q.at(60, 60)], 4);
    EXPECT_EQ(vis.owner[q.at(60, 4)], -1);
    EXPECT_DOUBLE_EQ(b.depth[q.at(20, 20)], 0.25);  // window depth (z + 1) / 2
}

TEST(Visibility, MaskKeepsOnlySamplesThatPassTheAlphaTest) {
    QuadFrame q;
    Material faint = opaque();
    faint.alpha_mode = AlphaMode::mask;
    faint.alpha = 0.3f;
    faint.alpha_cutoff = 0.5f;
    Material solid = faint;
    solid.alpha = 0.7f;
    q.add(0, 0, 32, 64, -0.5, faint);    // fails the test: it neither covers nor hides
    q.add(0, 0, 64, 64, 0.5, opaque());  // behind it
    q.add(32, 0, 64, 64, -0.5, solid);   // passes
    TileBuffers b;
    const TileVisibility vis = q.visibility(b, 6);
    EXPECT_GE(vis.owner[q.at(10, 10)], 2);
    EXPECT_LE(vis.owner[q.at(10, 10)], 3);
    EXPECT_GE(vis.owner[q.at(50, 10)], 4);
}

TEST(Visibility, BlendFragmentsInFrontAreKeptInListOrderOrSortedFarToNear) {
    QuadFrame q;
    q.add(0, 0, 64, 64, 0.0, opaque());   // 0, 1: the opaque surface
    q.add(0, 0, 64, 64, -0.5, opaque());  // 2, 3: glass, near
    q.add(0, 0, 64, 64, -0.2, opaque());  // 4, 5: glass, farther, drawn after
    q.add(0, 0, 64, 64, 0.5, opaque());   // 6, 7: glass behind the opaque surface: dropped
    for (TransparencySort sort : {TransparencySort::triangle, TransparencySort::exact}) {
        TileBuffers b;
        const TileVisibility vis = q.visibility(b, 2, sort);
        const std::size_t k = q.at(20, 30);
        ASSERT_EQ(vis.fragment_start[k + 1] - vis.fragment_start[k], 2u);
        const Fragment& first = vis.fragments[vis.fragment_start[k]];
        const Fragment& second = vis.fragments[vis.fragment_start[k] + 1];
        if (sort == TransparencySort::exact) {
            EXPECT_GT(first.depth, second.depth);  // far to near: blended in depth order
            EXPECT_GE(first.triangle, 4u);
        } else {
            EXPECT_LT(first.triangle, second.triangle);  // list order
            EXPECT_LE(first.triangle, 3u);
        }
    }
}

TEST(Visibility, GroupingKeepsListOrderWithinASample) {
    TileBuffers b;
    b.found = {{2, {10, 0.5}}, {0, {11, 0.7}}, {2, {12, 0.9}}, {1, {13, 0.1}}, {2, {14, 0.2}}};
    group_fragments(3, TransparencySort::triangle, b);
    EXPECT_EQ(b.starts, (std::vector<std::uint32_t>{0, 1, 2, 5}));
    std::vector<std::uint32_t> order;
    for (const Fragment& f : b.fragments) order.push_back(f.triangle);
    EXPECT_EQ(order, (std::vector<std::uint32_t>{11, 13, 10, 12, 14}));
    group_fragments(3, TransparencySort::exact, b);
    order.clear();
    for (const Fragment& f : b.fragments) order.push_back(f.triangle);
    EXPECT_EQ(order, (std::vector<std::uint32_t>{11, 13, 12, 10, 14}));  // sample 2 far to near: 0.9, 0.5, 0.2
}

}  // namespace
}  // namespace shade
