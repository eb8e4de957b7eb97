// The lighting equation against closed-form float64 values, at ordinary and
// extreme inputs.
#include "core/lighting/shading.h"

#include <cmath>
#include <numbers>

#include <gtest/gtest.h>

namespace shade {
namespace {

using D3 = Vec3<double>;

Light directional(glm::vec3 direction) {
    Light l;
    l.type = LightType::directional;
    l.direction = direction;
    l.ambient = glm::vec3(0.0f);
    l.diffuse = l.specular = glm::vec3(1.0f);
    return l;
}

Light point(glm::vec3 position, float c = 1, float lin = 0, float q = 0) {
    Light l;
    l.type = LightType::point;
    l.position = position;
    l.constant = c;
    l.linear = lin;
    l.quadratic = q;
    return l;
}

SurfaceMaterial<double> material(double diffuse, double specular, double shininess) {
    SurfaceMaterial<double> m;
    m.ambient = D3(0.2);
    m.diffuse = D3(diffuse);
    m.specular = D3(specular);
    m.shininess = shininess;
    return m;
}

LightingTerms<double> shade_one(const Light& light, const D3& p, const D3& n, const SurfaceMaterial<double>& m,
                                SpecularModel model = SpecularModel::blinn, bool local = true, D3 eye = D3(0, 0, 10)) {
    LightingParams<double> params;
    params.global_ambient = D3(0.2);
    params.specular = model;
    params.local_viewer = local;
    params.eye = eye;
    params.view_direction = D3(0, 0, 1);
    return evaluate_lighting(p, n, m, make_light_set<double>({light}, params.view_direction), params);
}

TEST(Shading, LambertDiffuseIsCosine) {
    for (double theta : {0.0, 0.3, 1.0, 1.5}) {
        const Light l = directional(-glm::vec3(float(std::sin(theta)), 0.0f, float(std::cos(theta))));
        const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.8, 0.0, 1.0));
        // The light direction went through float: compare with its float cosine.
        const double cos_theta = glm::dot(glm::normalize(D3(-l.direction)), D3(0, 0, 1));
        EXPECT_NEAR(t.diffuse.x, 0.8 * cos_theta, 1e-12) << theta;
        EXPECT_NEAR(t.ambient.x, 0.2 * 0.2, 1e-12);
        EXPECT_EQ(t.specular.x, 0.0);
    }
}

TEST(Shading, NDotLExactlyZeroGivesNoDiffuseNoSpecularButAmbient) {
    Light l = directional(glm::vec3(-1, 0, 0));  // grazing: n·l = 0 exactly
    l.ambient = glm::vec3(0.5f);
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.8, 1.0, 0.0));
    EXPECT_EQ(t.diffuse, D3(0));
    EXPECT_EQ(t.specular, D3(0));  // f = 0 even with shininess 0, where the power would be 1
    EXPECT_NEAR(t.ambient.x, 0.2 * 0.2 + 0.5 * 0.2, 1e-15);
}

TEST(Shading, BackLightGivesNoHighlightEvenWhenReflectionFacesViewer) {
    // l below the surface; with Phong, r·v can still be positive — GL's f-term stops it.
    const Light l = directional(glm::vec3(0, 0.2f, 1));
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.8, 1.0, 1.0), SpecularModel::phong);
    EXPECT_EQ(t.specular, D3(0));
    EXPECT_EQ(t.diffuse, D3(0));
}

TEST(Shading, PhongHighlightIsCosinePowerOfAngleToReflection) {
    // l at 45° in the xz plane; r = (−0.707, 0, 0.707)·(−1,1) mirrored = (0.707, 0, 0.707).
    const Light l = directional(glm::vec3(1, 0, -1));
    const D3 n(0, 0, 1);
    const D3 r = glm::normalize(D3(1, 0, 1));
    for (double alpha : {0.0, 0.1, 0.4}) {
        for (double s : {1.0, 10.0, 128.0}) {
            // Eye far along r rotated by alpha about the y axis.
            const D3 dir(std::sin(std::numbers::pi / 4 + alpha), 0, std::cos(std::numbers::pi / 4 + alpha));
            const auto t = shade_one(l, D3(0), n, material(0.0, 1.0, s), SpecularModel::phong, true, dir * 1e3);
            const double cos_alpha = glm::dot(r, glm::normalize(dir));
            EXPECT_NEAR(t.specular.x, std::pow(cos_alpha, s), 1e-6) << alpha << " " << s;
        }
    }
}

TEST(Shading, BlinnHighlightUsesHalfVector) {
    const Light l = directional(glm::vec3(0.3f, 0.1f, -1.0f));
    const D3 p(0.5, -0.2, 0.0), n = glm::normalize(D3(0.1, 0.2, 1.0)), eye(1, 2, 5);
    const D3 ld = glm::normalize(D3(-0.3, -0.1, 1.0));
    const D3 v = glm::normalize(eye - p);
    const D3 h = glm::normalize(ld + v);
    for (double s : {0.5, 8.0, 64.0}) {
        const auto blinn = shade_one(l, p, n, material(0.0, 1.0, s), SpecularModel::blinn, true, eye);
        EXPECT_NEAR(blinn.specular.x, std::pow(glm::dot(n, h), s), 1e-6);
        const auto matched = shade_one(l, p, n, material(0.0, 1.0, s), SpecularModel::blinn_matched, true, eye);
        EXPECT_NEAR(matched.specular.x, std::pow(glm::dot(n, h), 4 * s), 1e-6);
        const auto normalized = shade_one(l, p, n, material(0.0, 1.0, s), SpecularModel::blinn_normalized, true, eye);
        EXPECT_NEAR(normalized.specular.x, (s + 8) / (8 * std::numbers::pi) * std::pow(glm::dot(n, h), s), 1e-6);
    }
}

TEST(Shading, InfiniteViewerHalfVectorIsFixed) {
    const Light l = directional(glm::vec3(0.3f, -0.5f, -1.0f));
    const D3 n = glm::normalize(D3(0.2, 0.3, 1.0));
    const auto far_a = shade_one(l, D3(0), n, material(0.0, 1.0, 20.0), SpecularModel::blinn, false);
    const auto far_b = shade_one(l, D3(100, -50, 3), n, material(0.0, 1.0, 20.0), SpecularModel::blinn, false);
    EXPECT_EQ(far_a.specular, far_b.specular);  // independent of position
    const D3 h = glm::normalize(glm::normalize(D3(-0.3, 0.5, 1.0)) + D3(0, 0, 1));
    EXPECT_NEAR(far_a.specular.x, std::pow(glm::dot(n, h), 20.0), 1e-6);
}

TEST(Shading, ShininessZeroIsConstantHighlightWhereLit) {
    const Light l = directional(glm::vec3(0.5f, 0.0f, -1.0f));
    // Viewer placed so r·v < 0: 0^0 is 1, as GL defines a zero exponent.
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.0, 1.0, 0.0), SpecularModel::phong, true, D3(1e3, 0, 1));
    EXPECT_EQ(t.specular.x, 1.0);
}

TEST(Shading, ShininessTenThousandMatchesClosedForm) {
    const Light l = directional(glm::vec3(0, 0, -1));
    for (double angle : {0.0, 1e-3, 1e-2, 0.05}) {
        const D3 eye = D3(std::sin(angle), 0, std::cos(angle)) * 1e4;
        const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.0, 1.0, 1e4), SpecularModel::phong, true, eye);
        const double expected = std::exp(1e4 * std::log(std::cos(angle)));
        EXPECT_NEAR(t.specular.x, expected, 1e-9 + 1e-6 * expected) << angle;
        EXPECT_TRUE(std::isfinite(t.specular.x));
    }
}

TEST(Shading, PolynomialAttenuation) {
    const Light l = point(glm::vec3(0, 0, 2), 1.0f, 0.5f, 0.25f);
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(1.0, 0.0, 1.0));
    EXPECT_NEAR(t.diffuse.x, 1.0 / (1.0 + 0.5 * 2 + 0.25 * 4), 1e-7);
}

TEST(Shading, InverseSquareWithRangeWindow) {
    Light l = point(glm::vec3(0, 0, 2));
    l.falloff = Falloff::inverse_square;
    l.range = 4.0f;
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(1.0, 0.0, 1.0));
    const double w = 1.0 - std::pow(2.0 / 4.0, 4);
    EXPECT_NEAR(t.diffuse.x, w * w / 4.0, 1e-7);
    l.range = 2.0f;  // at the range the light is gone
    EXPECT_EQ(shade_one(l, D3(0), D3(0, 0, 1), material(1.0, 0.0, 1.0)).diffuse.x, 0.0);
}

TEST(Shading, LightAtDistanceZeroIsFiniteAndLightsHeadOn) {
    const Light l = point(glm::vec3(0), 1.0f, 0.0f, 1.0f);
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(0.8, 1.0, 10.0));
    EXPECT_NEAR(t.diffuse.x, 0.8, 1e-11);  // atten = 1/(c + q·(1e-6)²), the distance floored; n·l = 1
    EXPECT_TRUE(std::isfinite(t.specular.x));
    Light physical = l;
    physical.falloff = Falloff::inverse_square;
    const auto u = shade_one(physical, D3(0), D3(0, 0, 1), material(0.8, 1.0, 10.0));
    EXPECT_TRUE(std::isfinite(u.diffuse.x));
    EXPECT_NEAR(u.diffuse.x, 0.8e12, 1e3);  // 1/d² floored at d² = 1e-12
}

TEST(Shading, GlSpotConeExponentAndCutoff) {
    Light l;
    l.type = LightType::spot;
    l.position = glm::vec3(0, 0, 1);
    l.direction = glm::vec3(0, 0, -1);
    l.spot_exponent = 8.0f;
    l.spot_cutoff_deg = 30.0f;
    l.diffuse = glm::vec3(1.0f);
    // Shade points on the plane z = 0 at increasing angle from the axis.
    for (double angle_deg : {0.0, 10.0, 29.0, 31.0, 60.0}) {
        const double a = angle_deg * std::numbers::pi / 180.0;
        const D3 p(std::tan(a), 0, 0);
        const auto t = shade_one(l, p, D3(0, 0, 1), material(1.0, 0.0, 1.0));
        const double d = glm::length(p - D3(0, 0, 1));
        const double n_dot_l = 1.0 / d;
        const double spot = angle_deg <= 30.0 ? std::pow(std::cos(a), 8.0) : 0.0;
        EXPECT_NEAR(t.diffuse.x, spot * n_dot_l, 1e-6) << angle_deg;
    }
}

TEST(Shading, CutoffOneEightyMeansNoCone) {
    Light l;
    l.type = LightType::spot;
    l.position = glm::vec3(0, 0, 1);
    l.direction = glm::vec3(0, 0, 1);  // pointing away from the surface
    l.spot_exponent = 50.0f;
    l.spot_cutoff_deg = 180.0f;
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), material(1.0, 0.0, 1.0));
    EXPECT_DOUBLE_EQ(t.diffuse.x, 1.0);
}

TEST(Shading, SmoothConeIsSquaredRamp) {
    Light l;
    l.type = LightType::spot;
    l.spot_shape = SpotShape::smooth_cone;
    l.position = glm::vec3(0, 0, 1);
    l.direction = glm::vec3(0, 0, -1);
    l.inner_cone = glm::radians(10.0f);
    l.outer_cone = glm::radians(40.0f);
    const double ci = std::cos(double(l.inner_cone)), co = std::cos(double(l.outer_cone));
    for (double angle_deg : {0.0, 10.0, 25.0, 39.0, 45.0}) {
        const double a = angle_deg * std::numbers::pi / 180.0;
        const D3 p(std::tan(a), 0, 0);
        const auto t = shade_one(l, p, D3(0, 0, 1), material(1.0, 0.0, 1.0));
        const double r = std::clamp((std::cos(a) - co) / (ci - co), 0.0, 1.0);
        const double n_dot_l = 1.0 / glm::length(p - D3(0, 0, 1));
        EXPECT_NEAR(t.diffuse.x, r * r * n_dot_l, 1e-6) << angle_deg;
    }
}

TEST(Shading, SumIsEmissionPlusAmbientPlusDiffusePlusSpecular) {
    Light l = point(glm::vec3(1, 2, 3), 1.0f, 0.1f, 0.01f);
    l.ambient = glm::vec3(0.1f);
    SurfaceMaterial<double> m = material(0.6, 0.5, 32.0);
    m.emission = D3(0.05, 0.0, 0.1);
    const auto t = shade_one(l, D3(0), D3(0, 0, 1), m);
    EXPECT_EQ(t.sum(), t.emission + t.ambient + t.diffuse + t.specular);
    EXPECT_EQ(t.emission, m.emission);
}

TEST(Shading, FloatAgreesWithDouble) {
    Light l = point(glm::vec3(1, 2, 3), 1.0f, 0.1f, 0.01f);
    LightingParams<float> pf;
    LightingParams<double> pd;
    pf.eye = glm::vec3(0, 0, 5);
    pd.eye = D3(0, 0, 5);
    const auto lf = make_light_set<float>({l}, pf.view_direction);
    const auto ld = make_light_set<double>({l}, pd.view_direction);
    SurfaceMaterial<float> mf;
    mf.ambient = glm::vec3(0.2f);
    mf.diffuse = glm::vec3(0.8f);
    mf.specular = glm::vec3(1.0f);
    mf.shininess = 50.0f;
    const SurfaceMaterial<double> md = material(0.8, 1.0, 50.0);
    const glm::vec3 n = glm::normalize(glm::vec3(0.1f, 0.2f, 1.0f));
    const auto tf = evaluate_lighting(glm::vec3(0.1f, 0.2f, 0.0f), n, mf, lf, pf);
    const auto td = evaluate_lighting(D3(0.1, 0.2, 0.0), D3(n), md, ld, pd);
    EXPECT_NEAR(tf.sum().x, td.sum().x, 1e-5);
}

TEST(Shading, StaticOptionsGiveTheSameAnswerAsDynamic) {
    Light l = point(glm::vec3(1, 2, 3), 1.0f, 0.1f, 0.01f);
    LightingParams<double> params;
    params.eye = D3(0, 1, 5);
    const auto lights = make_light_set<double>({l, directional(glm::vec3(0, -1, -1))}, params.view_direction);
    const SurfaceMaterial<double> m = material(0.8, 1.0, 30.0);
    const D3 p(0.1, 0.2, 0.0), n = glm::normalize(D3(0.1, 0.2, 1.0));
    params.specular = SpecularModel::phong;
    params.local_viewer = true;
    EXPECT_EQ(evaluate_lighting(p, n, m, lights, params).sum(),
              evaluate_lighting(p, n, m, lights, params, StaticLighting<SpecularModel::phong, true>{}).sum());
    params.specular = SpecularModel::blinn;
    params.local_viewer = false;
    EXPECT_EQ(evaluate_lighting(p, n, m, lights, params).sum(),
              evaluate_lighting(p, n, m, lights, params, StaticLighting<SpecularModel::blinn, false>{}).sum());
}

}  // namespace
}  // namespace shade
