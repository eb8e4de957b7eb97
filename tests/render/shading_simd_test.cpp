// The SIMD lighting (core/render/shading_simd.h) against the scalar equation of
// core/lighting/shading.h, on every SIMD target this CPU runs, at ordinary and extreme
// inputs: the stated tolerance holds everywhere, and nothing non-finite appears.
#include "core/render/shading_simd.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <random>

#include <gtest/gtest.h>

#include "core/render/non_finite.h"

#include <array>
#include <memory>

namespace shade {
namespace {

struct Inputs {
    SimdPoints points;
    SimdMaterials materials;
    SimdLighting lighting;
};

Inputs random_inputs(std::uint32_t seed, SpecularModel model, bool local) {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), colour(0.0f, 1.0f);
    Inputs in;
    // Shininess from 0 to 1e6 (the extremes table's range), one material each.
    for (float shininess : {0.0f, 1.0f, 10.0f, 128.0f, 1e3f, 1e6f}) {
        in.materials.push({colour(rng), colour(rng), colour(rng)}, {colour(rng), colour(rng), colour(rng)},
                          {colour(rng), colour(rng), colour(rng)}, {0.01f, 0.02f, 0.03f}, shininess);
    }
    for (int i = 0; i < 997; ++i) {  // not a multiple of any lane count
        const glm::vec3 p(unit(rng), unit(rng), unit(rng));
        glm::vec3 n(unit(rng), unit(rng), unit(rng));
        if (i % 50 == 0) n = glm::vec3(0.0f);  // a zero normal: ambient and emission only
        in.points.push(p, n, std::int32_t(i % int(in.materials.size())));
    }
    in.points.push(glm::vec3(2.0f, 1.0f, 2.0f), glm::vec3(0, 1, 0), 1);  // exactly on the point light
    in.points.pad();
    SimdLight sun;
    sun.to_light = glm::normalize(glm::vec3(0.3f, 1.0f, 0.5f));
    sun.fixed_half = glm::normalize(sun.to_light + glm::vec3(0, 0, 1));
    sun.diffuse = sun.specular = glm::vec3(0.9f);
    SimdLight bulb;
    bulb.type = LightType::point;
    bulb.position = glm::vec3(2.0f, 1.0f, 2.0f);
    bulb.diffuse = glm::vec3(0.3f, 0.4f, 0.9f), bulb.specular = glm::vec3(1.0f), bulb.ambient = glm::vec3(0.05f);
    bulb.constant = 0.0f, bulb.quadratic = 1.0f;  // 1/d², floored at the light
    SimdLight physical = bulb;
    physical.position = glm::vec3(-2.0f, 0.5f, 1.5f);
    physical.falloff = Falloff::inverse_square;
    physical.range = 3.0f;
    SimdLight spot;
    spot.type = LightType::spot;
    spot.position = glm::vec3(0, 3, 1);
    spot.spot_direction = glm::normalize(glm::vec3(0, -1, -0.3f));
    spot.has_cone = true;
    spot.spot_exponent = 10.0f;
    spot.cos_cutoff = std::cos(35.0f * 3.14159265f / 180.0f);
    SimdLight cone = spot;
    cone.spot_shape = SpotShape::smooth_cone;
    cone.cos_inner = std::cos(0.2f), cone.cos_outer = std::cos(0.6f);
    in.lighting.lights = {sun, bulb, physical, spot, cone};
    in.lighting.eye = glm::vec3(0.0f, 0.3f, 2.6f);
    in.lighting.view_direction = glm::vec3(0, 0, 1);
    in.lighting.specular = model;
    in.lighting.local_viewer = local;
    return in;
}

TEST(ShadeSimd, EveryTargetAgreesWithTheScalarEquationWithinTheTolerance) {
    const std::vector<std::int64_t> targets = simd_targets_available();
    ASSERT_FALSE(targets.empty());
    for (std::int64_t target : targets) {
        use_simd_target(target);
        for (SpecularModel model : {SpecularModel::phong, SpecularModel::blinn, SpecularModel::blinn_matched,
                                    SpecularModel::blinn_normalized, SpecularModel::none}) {
            for (bool local : {true, false}) {
                const Inputs in = random_inputs(7, model, local);
                const std::size_t n = in.points.px.size();
                std::vector<float> r(n), g(n), b(n), rs(n), gs(n), bs(n);
                shade_points(in.points, in.materials, in.lighting, r.data(), g.data(), b.data());
                shade_points_scalar(in.points, in.materials, in.lighting, rs.data(), gs.data(), bs.data());
                double worst = 0.0;  // the error as a share of each point's tolerance
                for (std::size_t i = 0; i < in.points.count; ++i) {
                    const double tolerance = simd_tolerance(in.materials.shininess[std::size_t(in.points.material[i])]);
                    for (auto [simd, scalar] :
                         {std::pair{r[i], rs[i]}, std::pair{g[i], gs[i]}, std::pair{b[i], bs[i]}}) {
                        ASSERT_TRUE(std::isfinite(simd)) << simd_target_name(target) << " point " << i;
                        worst = std::max(worst, double(std::abs(simd - scalar)) /
                                                    std::max(1.0, double(std::abs(scalar))) / tolerance);
                    }
                }
                EXPECT_LE(worst, 1.0) << simd_target_name(target) << " model " << int(model) << " local " << local;
            }
        }
    }
    use_simd_target(0);
    EXPECT_EQ(simd_target(), simd_target_name(targets.front()));
}

/// A light that reaches none of a vector's lanes (unlit, outside its cone, past its
/// range) is skipped there (SimdLighting::finite_colours): each point's colour must be
/// the same bits alone in its vector, where the skips apply to it, as among points the
/// lights reach, where they do not.
TEST(ShadeSimd, SkippingALightNoLaneSeesChangesNoBitOnEveryTarget) {
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (SpecularModel model : {SpecularModel::phong, SpecularModel::blinn, SpecularModel::none}) {
            for (bool local : {true, false}) {
                const Inputs in = random_inputs(11, model, local);
                const std::size_t n = in.points.px.size();
                std::vector<float> r(n), g(n), b(n);
                shade_points(in.points, in.materials, in.lighting, r.data(), g.data(), b.data());
                int alone_unlit = 0;
                for (std::size_t i = 0; i < in.points.count; ++i) {
                    SimdPoints alone;
                    alone.push({in.points.px[i], in.points.py[i], in.points.pz[i]},
                               {in.points.nx[i], in.points.ny[i], in.points.nz[i]}, in.points.material[i]);
                    alone.pad();
                    std::vector<float> ra(alone.px.size()), ga(ra.size()), ba(ra.size());
                    shade_points(alone, in.materials, in.lighting, ra.data(), ga.data(), ba.data());
                    const glm::vec3 n_i(in.points.nx[i], in.points.ny[i], in.points.nz[i]);
                    if (glm::dot(n_i, in.lighting.lights[0].to_light) <= 0.0f) ++alone_unlit;
                    ASSERT_EQ(std::bit_cast<std::uint32_t>(ra[0]), std::bit_cast<std::uint32_t>(r[i]))
                        << simd_target_name(target) << " point " << i;
                    ASSERT_EQ(std::bit_cast<std::uint32_t>(ga[0]), std::bit_cast<std::uint32_t>(g[i]));
                    ASSERT_EQ(std::bit_cast<std::uint32_t>(ba[0]), std::bit_cast<std::uint32_t>(b[i]));
                }
                EXPECT_GT(alone_unlit, 100);  // the skips were taken: the sun misses many points
            }
        }
    }
    use_simd_target(0);
}

/// An environment with the structure a real one has: a sky gradient, a bright sun and
/// dark ground, so lookups land on steep and flat texels alike.
std::shared_ptr<const Environment> test_environment(float rotation) {
    EquirectImage image;
    image.width = 128;
    image.height = 64;
    for (int y = 0; y < image.height; ++y) {
        for (int x = 0; x < image.width; ++x) {
            const float up = 1.0f - float(y) / float(image.height);
            glm::vec3 c = y < image.height / 2 ? glm::vec3(0.3f, 0.5f, 1.0f) * up : glm::vec3(0.1f, 0.08f, 0.05f);
            if (std::abs(x - 40) < 3 && std::abs(y - 12) < 3) c = glm::vec3(500.0f, 450.0f, 400.0f);
            image.texels.push_back(c);
        }
    }
    EnvironmentOptions options;
    options.rotation_deg = rotation;
    options.specular_samples = 32;
    return std::make_shared<const Environment>(image, options);
}

TEST(ShadeSimd, TheGltfBrdfAndTheEnvironmentAgreeWithTheScalarCodeOnEveryTarget) {
    const std::vector<std::int64_t> targets = simd_targets_available();
    const auto environment = test_environment(30.0f);
    for (std::int64_t target : targets) {
        use_simd_target(target);
        for (const Brdf brdf : {Brdf::gltf, Brdf::classic}) {
            for (bool one_material : {true, false}) {
                for (bool with_environment : {true, false}) {
                    Inputs in = random_inputs(11, SpecularModel::blinn, true);
                    if (one_material) {
                        for (std::int32_t& m : in.points.material) m = 2;
                    }
                    std::mt19937 rng(5);
                    std::uniform_real_distribution<float> colour(0.0f, 1.0f);
                    SimdMaterials pbr;
                    for (std::size_t k = 0; k < in.materials.size(); ++k) {
                        PbrSurface<float> s;
                        s.base = {colour(rng), colour(rng), colour(rng)};
                        s.metallic = std::array{0.0f, 0.5f, 1.0f}[k % 3];
                        s.roughness = std::array{0.0f, 0.05f, 0.3f, 0.7f, 1.0f, 0.45f}[k % 6];
                        s.f0 = glm::vec3(0.04f, 0.05f, 0.06f);
                        s.specular_weight = k == 4 ? 0.5f : 1.0f;
                        s.occlusion = k == 5 ? 0.3f : 1.0f;
                        const std::size_t j = k;
                        pbr.push(
                            {in.materials.ambient[0][j], in.materials.ambient[1][j], in.materials.ambient[2][j]},
                            {in.materials.diffuse[0][j], in.materials.diffuse[1][j], in.materials.diffuse[2][j]},
                            {in.materials.specular[0][j], in.materials.specular[1][j], in.materials.specular[2][j]},
                            {in.materials.emission[0][j], in.materials.emission[1][j], in.materials.emission[2][j]},
                            in.materials.shininess[j], s);
                    }
                    in.materials = pbr;
                    in.lighting.brdf = brdf;
                    in.lighting.environment = with_environment ? environment.get() : nullptr;
                    const std::size_t n = in.points.px.size();
                    std::vector<float> r(n), g(n), b(n), rs(n), gs(n), bs(n);
                    shade_points(in.points, in.materials, in.lighting, r.data(), g.data(), b.data());
                    shade_points_scalar(in.points, in.materials, in.lighting, rs.data(), gs.data(), bs.data());
                    double worst = 0.0;
                    for (std::size_t i = 0; i < in.points.count; ++i) {
                        const std::size_t m = std::size_t(in.points.material[i]);
                        const double tolerance = brdf == Brdf::gltf ? simd_gltf_tolerance(in.materials.roughness[m])
                                                                    : simd_tolerance(in.materials.shininess[m]);
                        for (auto [simd, scalar] :
                             {std::pair{r[i], rs[i]}, std::pair{g[i], gs[i]}, std::pair{b[i], bs[i]}}) {
                            ASSERT_TRUE(std::isfinite(simd)) << simd_target_name(target) << " point " << i;
                            worst = std::max(worst, double(std::abs(simd - scalar)) /
                                                        std::max(1.0, double(std::abs(scalar))) / tolerance);
                        }
                    }
                    EXPECT_LE(worst, 1.0) << simd_target_name(target) << " " << to_string(brdf) << " one material "
                                          << one_material << " environment " << with_environment;
                    std::printf("%s %s one material %d environment %d: worst %.3f of the tolerance\n",
                                simd_target_name(target).c_str(), to_string(brdf), one_material, with_environment,
                                worst);
                }
            }
        }
    }
    use_simd_target(0);
}

TEST(ShadeSimd, FastPowIsWithinItsStatedErrorOverTheWholeRange) {
    // Bases 0 to 1 (denser near 1, where highlights are), exponents 0 to 1e6.
    std::vector<float> x, e;
    for (int i = 0; i <= 2000; ++i) {
        const double t = i / 2000.0;
        for (double base : {t, 1.0 - std::pow(10.0, -7.0 * t)}) {
            for (double exponent : {0.0, 1e-6, 0.5, 1.0, 4.0, 32.0, 128.0, 1e3, 1e4, 1e5, 1e6}) {
                x.push_back(float(base));
                e.push_back(float(exponent));
            }
        }
    }
    while (x.size() % simd_max_lanes != 0) x.push_back(1.0f), e.push_back(1.0f);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        std::vector<float> out(x.size());
        simd_pow(x.data(), e.data(), out.data(), x.size());
        double worst = 0.0;
        for (std::size_t i = 0; i < x.size(); ++i) {
            const double exact =
                e[i] == 0.0f ? 1.0 : std::pow(double(x[i]), double(e[i]));  // from the same float inputs
            ASSERT_TRUE(std::isfinite(out[i]));
            if (exact >= 1e-30) {
                worst = std::max(worst, std::abs(out[i] - exact) / exact);
            } else {
                EXPECT_LE(out[i], 1e-30) << x[i] << "^" << e[i];
            }
        }
        EXPECT_LE(worst, simd_pow_relative_error) << simd_target_name(target);
        std::printf("fast pow, %s: max relative error %.3g\n", simd_target_name(target).c_str(), worst);
    }
    use_simd_target(0);
}

TEST(ShadeSimd, GlCompatClampsEachChannelAtOne) {
    Inputs in = random_inputs(3, SpecularModel::blinn, true);
    for (SimdLight& l : in.lighting.lights) l.diffuse *= 50.0f;
    in.lighting.clamp = true;
    const std::size_t n = in.points.px.size();
    std::vector<float> r(n), g(n), b(n);
    shade_points(in.points, in.materials, in.lighting, r.data(), g.data(), b.data());
    int clamped = 0;
    for (std::size_t i = 0; i < in.points.count; ++i) {
        EXPECT_LE(r[i], 1.0f);
        clamped += r[i] == 1.0f;
    }
    EXPECT_GT(clamped, 100);
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

TEST(NonFinite, EveryTargetFindsAnInfOrNaNAtAnyPlaceAndLengthAndNothingElse) {
    const float bad[] = {std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                         std::numeric_limits<float>::quiet_NaN(), -std::numeric_limits<float>::quiet_NaN()};
    const float fine[] = {0.0f,
                          -0.0f,
                          std::numeric_limits<float>::max(),
                          -std::numeric_limits<float>::max(),
                          std::numeric_limits<float>::denorm_min(),
                          1.0f};
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (std::size_t length = 0; length <= 40; ++length) {
            std::vector<float> values(length);
            for (std::size_t i = 0; i < length; ++i) values[i] = fine[i % std::size(fine)];
            EXPECT_FALSE(any_non_finite(values.data(), length)) << simd_target_name(target) << " length " << length;
            for (std::size_t at = 0; at < length; ++at) {
                for (float b : bad) {
                    const float keep = values[at];
                    values[at] = b;
                    EXPECT_TRUE(any_non_finite(values.data(), length))
                        << simd_target_name(target) << " length " << length << " at " << at;
                    values[at] = keep;
                }
            }
        }
        std::vector<float> image = {1.0f, std::numeric_limits<float>::quiet_NaN(),
                                    -std::numeric_limits<float>::infinity(), 2.0f};
        const NonFiniteCount n = replace_non_finite(image.data(), image.size());
        EXPECT_EQ(n.nan, 1u);
        EXPECT_EQ(n.inf, 1u);
        EXPECT_EQ(image, (std::vector<float>{1.0f, nan_replacement, -inf_replacement, 2.0f}));
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade

namespace shade {
namespace {

/// Samples whose slots lie in one triangle, within one vector's width, within two, and
/// far apart (fetch_triangle_fields' four ways to fetch a triangle's fields): shaded
/// together, each sample's colour is bit for bit the one it gets shaded alone.
TEST(ShadeSimd, EachSampleGetsItsOwnTrianglesColourHoweverFarApartTheSlotsOfItsVectorAre) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f), positive(0.1f, 1.0f);
    const Inputs in = random_inputs(5, SpecularModel::blinn, true);
    SimdTriangles triangles;
    SimdColourTriangles colours;
    constexpr int triangle_count = 300;
    for (int t = 0; t < triangle_count; ++t) {
        double a[3], b[3], c[3];
        glm::vec3 world[3], normal[3], colour[3];
        for (int k = 0; k < 3; ++k) {
            a[k] = unit(rng), b[k] = unit(rng), c[k] = 4.0 + positive(rng);
            world[k] = {unit(rng), unit(rng), unit(rng)}, normal[k] = {unit(rng), unit(rng), unit(rng)};
            colour[k] = {positive(rng), positive(rng), positive(rng)};
        }
        triangles.push(world, normal, std::int32_t(t % int(in.materials.size())));
        colours.push(colour);
        for (int k = 0; k < 3; ++k) {
            triangles.a[k][std::size_t(t)] = colours.a[k][std::size_t(t)] = float(a[k]);
            triangles.b[k][std::size_t(t)] = colours.b[k][std::size_t(t)] = float(b[k]);
            triangles.c[k][std::size_t(t)] = colours.c[k][std::size_t(t)] = float(c[k]);
        }
    }
    SimdSamples samples;
    for (const int spread : {1, 5, 16, 17, 31, 32, 40, triangle_count}) {
        const int first = triangle_count - spread;  // the last slots: the reads past them use the padding
        for (int i = 0; i < 160; ++i) {
            samples.x.push_back(positive(rng) * 64.0f), samples.y.push_back(positive(rng) * 64.0f);
            samples.triangle.push_back(first + int(rng() % unsigned(spread)));
        }
    }
    samples.count = samples.x.size();
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        const std::size_t n = samples.count;
        std::vector<float> r(n), g(n), b(n), vr(n), vg(n), vb(n), fr(n), fg(n), fb(n);
        shade_samples(samples, triangles, in.materials, in.lighting, r.data(), g.data(), b.data());
        shade_vertex_lit_samples(samples, colours, false, vr.data(), vg.data(), vb.data());
        shade_flat_samples(samples, colours, false, fr.data(), fg.data(), fb.data());
        for (std::size_t i = 0; i < n; ++i) {
            SimdSamples alone;  // padded to a vector with copies of itself, as a tile pads its last one
            alone.x.assign(simd_max_lanes, samples.x[i]), alone.y.assign(simd_max_lanes, samples.y[i]);
            alone.triangle.assign(simd_max_lanes, samples.triangle[i]);
            alone.count = 1;
            float c[9][simd_max_lanes];
            shade_samples(alone, triangles, in.materials, in.lighting, c[0], c[1], c[2]);
            shade_vertex_lit_samples(alone, colours, false, c[3], c[4], c[5]);
            shade_flat_samples(alone, colours, false, c[6], c[7], c[8]);
            const float together[9] = {r[i], g[i], b[i], vr[i], vg[i], vb[i], fr[i], fg[i], fb[i]};
            for (int k = 0; k < 9; ++k)
                ASSERT_EQ(together[k], c[k][0]) << simd_target_name(target) << " sample " << i << " output " << k;
        }
    }
    use_simd_target(0);
}

/// number_samples on every target: each id becomes its slot, the ids seen for the first
/// time are numbered in sample order (each once, repeats within a vector included), and
/// the slots given before are kept.
TEST(ShadeSimd, NumberSamplesGivesEachTriangleOneSlotInTheOrderItIsFirstSeen) {
    std::mt19937 rng(5);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (std::size_t count : {1u, 7u, 16u, 17u, 100u, 333u}) {
            std::vector<std::int32_t> ids(count + simd_max_lanes), original(count);
            for (std::size_t k = 0; k < count; ++k)
                original[k] = ids[k] = k > 0 && rng() % 2 ? ids[k - 1] : std::int32_t(rng() % 50);
            std::vector<std::int32_t> slot_of(50, -1);
            slot_of[7] = 1000;  // numbered by an earlier row
            std::vector<std::int32_t> seen;
            number_samples(ids.data(), count, slot_of.data(), seen);
            std::vector<std::int32_t> expected_added;
            for (std::size_t k = 0; k < count; ++k) {
                const std::int32_t id = original[k];
                if (id != 7 && std::find(expected_added.begin(), expected_added.end(), id) == expected_added.end())
                    expected_added.push_back(id);
                ASSERT_EQ(ids[k], slot_of[std::size_t(id)]) << simd_target_name(target) << " sample " << k;
            }
            EXPECT_EQ(seen, expected_added) << simd_target_name(target) << " count " << count;
            for (std::size_t k = 0; k < seen.size(); ++k) EXPECT_EQ(slot_of[std::size_t(seen[k])], std::int32_t(k));
            EXPECT_EQ(slot_of[7], 1000);
        }
    }
    use_simd_target(0);
}

TEST(ShadeSimd, CollectVisibleKeepsEachSeenSampleInOrderOnEveryTarget) {
    std::mt19937 rng(3);
    for (std::int64_t target : simd_targets_available()) {
        use_simd_target(target);
        for (int width : {1, 5, 16, 17, 63, 64}) {
            std::vector<std::int32_t> owners(64 + simd_max_lanes, -1);
            for (int x = 0; x < 64; ++x) owners[std::size_t(x)] = rng() % 3 == 0 ? -1 : std::int32_t(rng() % 1000);
            std::vector<float> xs(64 + simd_max_lanes), ys(64 + simd_max_lanes);
            std::vector<std::int32_t> ids(64 + simd_max_lanes);
            const std::size_t n = collect_visible(owners.data(), width, 7.5f, xs.data(), ys.data(), ids.data());
            std::size_t k = 0;
            for (int x = 0; x < width; ++x) {
                if (owners[std::size_t(x)] < 0) continue;
                ASSERT_LT(k, n);
                EXPECT_EQ(ids[k], owners[std::size_t(x)]) << simd_target_name(target);
                EXPECT_EQ(xs[k], float(x) + 0.5f) << simd_target_name(target);
                EXPECT_EQ(ys[k], 7.5f) << simd_target_name(target);
                ++k;
            }
            EXPECT_EQ(n, k) << simd_target_name(target) << " width " << width;
        }
    }
    use_simd_target(0);
}

}  // namespace
}  // namespace shade
