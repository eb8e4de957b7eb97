// Fog (OpenGL 2.1 section 3.10, and the lecture's fog in the up direction):
// the fraction f of the surface colour that survives, and the blend
// colour = f·c_surface + (1 − f)·c_fog. Pure functions.
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/glm.hpp>

namespace shade {

enum class FogMode { none, linear, exp, exp2, height };
/// What the fog distance c is: eye-space depth |z_e| (GL's default) or the distance to the eye.
enum class FogCoordinate { eye_z, radial };

struct FogSettings {
    FogMode mode = FogMode::none;
    glm::vec3 color{0.5f};
    float density = 1.0f;            ///< exp, exp2; height: ρ0, the density at `base`
    float start = 0.0f, end = 1.0f;  ///< linear
    FogCoordinate coordinate = FogCoordinate::eye_z;
    float falloff = 0.0f;     ///< height: k in ρ(y) = ρ0·e^(−k(y − base))
    float base = 0.0f;        ///< height: y0
    bool background = false;  ///< fog the background too (as seen at infinite distance)
};

/// f for linear, exp and exp2 fog at fog distance c ≥ 0, clamped to [0, 1].
/// Linear with start == end follows Mesa: the scale 1/(end − start) becomes 1.
inline double fog_factor(const FogSettings& fog, double c) {
    switch (fog.mode) {
        case FogMode::none:
            return 1.0;
        case FogMode::linear: {
            const double span = double(fog.end) - double(fog.start);
            const double scale = span != 0.0 ? 1.0 / span : 1.0;
            return std::clamp((double(fog.end) - c) * scale, 0.0, 1.0);
        }
        case FogMode::exp:
            return std::clamp(std::exp(-double(fog.density) * c), 0.0, 1.0);
        case FogMode::exp2: {
            const double x = double(fog.density) * c;
            return std::clamp(std::exp(-x * x), 0.0, 1.0);
        }
        case FogMode::height:
            return 1.0;  // see height_fog_factor
    }
    return 1.0;
}

/// (1 − e^(−x))/x, with its limit 1 at x = 0 and no cancellation near it.
inline double one_minus_exp_over_x(double x) {
    if (std::abs(x) < 1e-5) return 1.0 - x / 2.0 + x * x / 6.0;
    return -std::expm1(-x) / x;
}

/// The optical depth τ = ∫ ρ(y) ds from the eye to the point, with
/// ρ(y) = ρ0·e^(−k(y − y0)), in closed form: along a segment of length L rising
/// by Δy, τ = ρ0·L·e^(−k(y_eye − y0))·(1 − e^(−kΔy))/(kΔy). A horizontal ray
/// (Δy = 0) or k = 0 takes the limit 1 of the last factor, so k = 0 is exactly
/// exp fog over the radial distance.
inline double height_fog_optical_depth(const FogSettings& fog, const glm::dvec3& eye, const glm::dvec3& point) {
    const double length = glm::length(point - eye);
    const double k = fog.falloff;
    const double rise = point.y - eye.y;
    return double(fog.density) * length * std::exp(-k * (eye.y - double(fog.base))) * one_minus_exp_over_x(k * rise);
}

/// τ along a ray from the eye to infinity in unit direction `dir`: finite only when
/// the density falls along the ray (k·dir.y > 0); otherwise infinite.
inline double height_fog_optical_depth_to_infinity(const FogSettings& fog, const glm::dvec3& eye,
                                                   const glm::dvec3& dir) {
    const double k = fog.falloff;
    if (fog.density == 0.0f) return 0.0;
    if (!(k * dir.y > 0.0)) return std::numeric_limits<double>::infinity();
    return double(fog.density) * std::exp(-k * (eye.y - double(fog.base))) / (k * dir.y);
}

/// The fog distance c of a point: |z_e| (Mesa's default, GL_EYE_PLANE_ABSOLUTE_NV) or
/// the radial distance (forward: the unit viewing direction).
inline double fog_coordinate(const FogSettings& fog, const glm::dvec3& eye, const glm::dvec3& forward,
                             const glm::dvec3& point) {
    return fog.coordinate == FogCoordinate::eye_z ? std::abs(glm::dot(point - eye, forward)) : glm::length(point - eye);
}

/// f at a surface point seen from the eye.
inline double surface_fog_factor(const FogSettings& fog, const glm::dvec3& eye, const glm::dvec3& forward,
                                 const glm::dvec3& point) {
    if (fog.mode == FogMode::none) return 1.0;
    if (fog.mode == FogMode::height) return std::exp(-height_fog_optical_depth(fog, eye, point));
    return fog_factor(fog, fog_coordinate(fog, eye, forward, point));
}

/// f for the background seen along `dir`: the fog at infinite distance.
inline double background_fog_factor(const FogSettings& fog, const glm::dvec3& eye, const glm::dvec3& dir) {
    switch (fog.mode) {
        case FogMode::none:
            return 1.0;
        case FogMode::height:
            return std::exp(-height_fog_optical_depth_to_infinity(fog, eye, dir));
        case FogMode::exp:
        case FogMode::exp2:
            return fog.density > 0.0f ? 0.0 : 1.0;
        case FogMode::linear:
            return fog_factor(fog, std::numeric_limits<double>::max());
    }
    return 1.0;
}

const char* to_string(FogMode mode);

}  // namespace shade
