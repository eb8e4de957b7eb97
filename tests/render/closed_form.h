// Renders against closed forms: a pixel's ray traced in double to the mesh, with the
// hit's interpolated normal and barycentrics, so a test can evaluate its own float64
// formula where the shading mode says and compare it with the rendered pixel
// (tests/render/render_test.cpp, tests/render/gltf_brdf_test.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>

#include <gtest/gtest.h>

#include "core/config/config.h"
#include "core/render/plan.h"
#include "core/render/render.h"
#include "core/scene/scene.h"

namespace shade::test {

using D3 = glm::dvec3;

struct Hit {
    D3 position, normal;
    std::size_t triangle;  ///< first index of the triangle in the index list
    D3 weights;            ///< barycentric weights of its three vertices
};

/// Ray against every triangle (Möller–Trumbore in double); the nearest hit.
inline std::optional<Hit> trace(const Primitive& p, const D3& origin, const D3& dir) {
    double best = std::numeric_limits<double>::infinity();
    std::optional<Hit> hit;
    for (std::size_t t = 0; t < p.indices.size(); t += 3) {
        const D3 v0(p.positions[p.indices[t]]), v1(p.positions[p.indices[t + 1]]), v2(p.positions[p.indices[t + 2]]);
        const D3 e1 = v1 - v0, e2 = v2 - v0;
        const D3 q = glm::cross(dir, e2);
        const double det = glm::dot(e1, q);
        if (std::abs(det) < 1e-18) continue;
        const D3 s = origin - v0;
        const double u = glm::dot(s, q) / det;
        const D3 r = glm::cross(s, e1);
        const double v = glm::dot(dir, r) / det;
        const double dist = glm::dot(e2, r) / det;
        if (u < 0 || v < 0 || u + v > 1 || dist <= 0 || dist >= best) continue;
        best = dist;
        const D3 w(1 - u - v, u, v);
        const D3 n = w.x * D3(p.normals[p.indices[t]]) + w.y * D3(p.normals[p.indices[t + 1]]) +
                     w.z * D3(p.normals[p.indices[t + 2]]);
        hit = Hit{origin + dist * dir, glm::normalize(n), t, w};
    }
    return hit;
}

/// For each sampled pixel whose ray hits the mesh away from the silhouette (and,
/// if given, where `skip` says nothing), compares the pixel with `expected(hit)`.
struct Comparison {
    int checked = 0;
    double worst = 0.0;
};

inline Comparison compare_pixels(const Scene& scene, const Config& config, const RenderResult& result,
                                 const RenderPlan& plan, const std::function<D3(const Hit&)>& expected,
                                 double tolerance) {
    const glm::dmat4 world_from_clip = glm::inverse(glm::dmat4(plan.view.clip_from_world));
    Comparison out;
    for (int y = 3; y < config.height; y += 5) {
        for (int x = 3; x < config.width; x += 5) {
            const double ndc_x = (x + 0.5) / config.width * 2.0 - 1.0;
            const double ndc_y = 1.0 - (y + 0.5) / config.height * 2.0;
            const glm::dvec4 near = world_from_clip * glm::dvec4(ndc_x, ndc_y, -1.0, 1.0);
            const glm::dvec4 far = world_from_clip * glm::dvec4(ndc_x, ndc_y, 1.0, 1.0);
            const D3 origin = D3(near) / near.w;
            const D3 dir = glm::normalize(D3(far) / far.w - origin);
            const auto hit = trace(scene.primitives[0], origin, dir);
            const glm::vec4 pixel = result.beauty.at(x, y);
            if (!hit) continue;
            // Away from the silhouette and triangle edges, where the ray and the
            // snapped rasteriser may disagree on which triangle the pixel sees.
            if (glm::dot(hit->normal, -dir) < 0.15) continue;
            if (std::min({hit->weights.x, hit->weights.y, hit->weights.z}) < 0.01) continue;
            const D3 want = expected(*hit);
            for (int c = 0; c < 3; ++c) {
                out.worst = std::max(out.worst, std::abs(double(pixel[c]) - want[c]));
                EXPECT_NEAR(pixel[c], want[c], tolerance) << "pixel " << x << "," << y << " channel " << c;
            }
            ++out.checked;
        }
    }
    return out;
}

}  // namespace shade::test
