// Fog factors against closed forms, and height fog's closed-form integral
// against numerical quadrature.
#include "core/lighting/fog.h"

#include <cmath>

#include <gtest/gtest.h>

namespace shade {
namespace {

FogSettings fog_of(FogMode mode) {
    FogSettings f;
    f.mode = mode;
    f.density = 0.15f;
    f.start = 2.0f;
    f.end = 20.0f;
    return f;
}

TEST(Fog, LinearAtStartEndAndHalfway) {
    const FogSettings f = fog_of(FogMode::linear);
    EXPECT_DOUBLE_EQ(fog_factor(f, 2.0), 1.0);
    EXPECT_DOUBLE_EQ(fog_factor(f, 20.0), 0.0);
    EXPECT_DOUBLE_EQ(fog_factor(f, 11.0), 0.5);
    EXPECT_DOUBLE_EQ(fog_factor(f, 0.0), 1.0);   // clamped before start
    EXPECT_DOUBLE_EQ(fog_factor(f, 99.0), 0.0);  // and after end
}

TEST(Fog, ExpAndExp2AtStartEndAndHalfway) {
    for (double c : {2.0, 11.0, 20.0}) {
        const double d = double(0.15f);
        EXPECT_NEAR(fog_factor(fog_of(FogMode::exp), c), std::exp(-d * c), 1e-15) << c;
        EXPECT_NEAR(fog_factor(fog_of(FogMode::exp2), c), std::exp(-(d * c) * (d * c)), 1e-15) << c;
    }
    EXPECT_DOUBLE_EQ(fog_factor(fog_of(FogMode::exp), 0.0), 1.0);
}

TEST(Fog, LinearWithStartEqualEndDoesNotDivideByZero) {
    FogSettings f = fog_of(FogMode::linear);
    f.start = f.end = 5.0f;
    // Mesa: the scale becomes 1, so f = clamp(end − c, 0, 1).
    EXPECT_DOUBLE_EQ(fog_factor(f, 4.75), 0.25);
    EXPECT_DOUBLE_EQ(fog_factor(f, 5.0), 0.0);
    EXPECT_DOUBLE_EQ(fog_factor(f, 1.0), 1.0);
    EXPECT_DOUBLE_EQ(fog_factor(f, 9.0), 0.0);
}

TEST(Fog, EyeZOrRadialCoordinate) {
    FogSettings f = fog_of(FogMode::linear);
    const glm::dvec3 eye(0.0), forward(0, 0, -1), p(6, 0, -8);  // z = 8, distance 10
    EXPECT_DOUBLE_EQ(surface_fog_factor(f, eye, forward, p), fog_factor(f, 8.0));
    f.coordinate = FogCoordinate::radial;
    EXPECT_DOUBLE_EQ(surface_fog_factor(f, eye, forward, p), fog_factor(f, 10.0));
}

/// ∫ ρ(y) ds along the segment by composite Simpson in double.
double quadrature(const FogSettings& f, const glm::dvec3& a, const glm::dvec3& b, int n = 20000) {
    const double length = glm::length(b - a);
    auto rho = [&](double t) {
        const double y = a.y + (b.y - a.y) * t;
        return double(f.density) * std::exp(-double(f.falloff) * (y - double(f.base)));
    };
    double sum = rho(0.0) + rho(1.0);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4.0 : 2.0) * rho(double(i) / n);
    return sum / (3.0 * n) * length;
}

TEST(Fog, HeightFogIntegralMatchesQuadrature) {
    FogSettings f;
    f.mode = FogMode::height;
    f.density = 0.3f;
    f.falloff = 0.8f;
    f.base = 0.0f;
    const glm::dvec3 eye(0.0, 1.5, 5.0);
    for (const glm::dvec3& p : {glm::dvec3(0, 0, 0), glm::dvec3(3, -2, -10), glm::dvec3(-4, 6, -3),
                                glm::dvec3(1, 1.5, -20), glm::dvec3(0, 1.5 + 1e-9, -7)}) {
        const double exact = height_fog_optical_depth(f, eye, p);
        EXPECT_NEAR(exact, quadrature(f, eye, p), 1e-5) << p.x << "," << p.y << "," << p.z;
        EXPECT_NEAR(surface_fog_factor(f, eye, glm::dvec3(0, 0, -1), p), std::exp(-exact), 1e-12);
    }
}

TEST(Fog, HorizontalRayTakesTheLimit) {
    FogSettings f;
    f.mode = FogMode::height;
    f.density = 0.3f;
    f.falloff = 0.8f;
    f.base = 1.0f;
    const glm::dvec3 eye(0.0, 2.0, 0.0), p(7.0, 2.0, -3.0);  // exactly horizontal: Δy = 0
    const double tau = height_fog_optical_depth(f, eye, p);
    EXPECT_TRUE(std::isfinite(tau));
    EXPECT_NEAR(tau, double(0.3f) * std::exp(-double(0.8f) * 1.0) * glm::length(p - eye), 1e-12);
    EXPECT_NEAR(tau, quadrature(f, eye, p), 1e-9);
}

TEST(Fog, HeightFogWithNoFalloffIsExpFogOverRadialDistance) {
    FogSettings h;
    h.mode = FogMode::height;
    h.density = 0.15f;
    h.falloff = 0.0f;
    FogSettings e = h;
    e.mode = FogMode::exp;
    e.coordinate = FogCoordinate::radial;
    const glm::dvec3 eye(1, 2, 3), forward(0, 0, -1);
    for (const glm::dvec3& p : {glm::dvec3(0, 0, 0), glm::dvec3(5, -3, -9), glm::dvec3(1, 9, 3)}) {
        EXPECT_NEAR(surface_fog_factor(h, eye, forward, p), surface_fog_factor(e, eye, forward, p), 1e-15);
    }
}

TEST(Fog, BackgroundIsFogAtInfinity) {
    FogSettings f = fog_of(FogMode::exp);
    EXPECT_EQ(background_fog_factor(f, glm::dvec3(0), glm::dvec3(0, 0, -1)), 0.0);
    f.mode = FogMode::height;
    f.density = 0.3f;
    f.falloff = 0.5f;
    // Looking up, the density falls off: τ = ρ0·e^(−k·y_eye)/(k·dir.y).
    const glm::dvec3 up = glm::normalize(glm::dvec3(0, 1, -1));
    EXPECT_NEAR(background_fog_factor(f, glm::dvec3(0, 1, 0), up), std::exp(-0.3 * std::exp(-0.5) / (0.5 * up.y)),
                1e-7);
    EXPECT_EQ(background_fog_factor(f, glm::dvec3(0, 1, 0), glm::dvec3(0, 0, -1)), 0.0);  // horizontal: infinite fog
}

}  // namespace
}  // namespace shade
