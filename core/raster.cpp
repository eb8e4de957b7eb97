#include "core/raster.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace shade {
namespace {

// Snapped coordinates stay within ±2^17 pixels, so edge products stay below 2^51:
// exact in int64 and in the doubles the weights are computed in.
constexpr double max_pixel_coordinate = 131072.0;

/// std::llround (half away from zero) without the libm call: exact here, since
/// |x| ≤ 2^25 leaves x ± 0.5 exactly representable, and truncation then rounds.
std::int64_t round_to_int(double x) { return static_cast<std::int64_t>(x + std::copysign(0.5, x)); }

std::int64_t floor_div(std::int64_t a, std::int64_t b) {
    const std::int64_t q = a / b;
    return (a % b != 0 && (a < 0) != (b < 0)) ? q - 1 : q;
}

}  // namespace

ClipPlanes make_clip_planes(int width, int height) {
    ClipPlanes p;
    const double gx = max_pixel_coordinate / (0.5 * width) - 1.0;
    const double gy = max_pixel_coordinate / (0.5 * height) - 1.0;
    p.planes = {glm::dvec4(0, 0, 1, 1),    // near:  z ≥ −w
                glm::dvec4(0, 0, -1, 1),   // far:   z ≤ w
                glm::dvec4(-1, 0, 0, gx),  // guard band: x ≤ gx·w
                glm::dvec4(1, 0, 0, gx),   //             x ≥ −gx·w
                glm::dvec4(0, -1, 0, gy),  //             y ≤ gy·w
                glm::dvec4(0, 1, 0, gy)};  //             y ≥ −gy·w
    p.count = 6;
    return p;
}

bool setup_triangle(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c, int width, int height,
                    CullMode cull, std::uint32_t draw, std::uint32_t face, ScreenTriangle& out) {
    const ClipVertex* v[3] = {&a, &b, &c};
    double inv_w[3];
    // Snapped positions and the culling decision first: most rejected triangles (back
    // faces, slivers) leave before the rest of the set-up is computed.
    for (int i = 0; i < 3; ++i) {
        const glm::dvec4& p = v[i]->clip;
        if (!std::isfinite(p.x + p.y + p.z + p.w) || !(p.w > 0.0)) return false;  // NaN/Inf input, or not clipped
        inv_w[i] = 1.0 / p.w;
        const double sx = (p.x * inv_w[i] * 0.5 + 0.5) * width;
        const double sy = (0.5 - p.y * inv_w[i] * 0.5) * height;  // y down
        out.fx[std::size_t(i)] = sx;
        out.fy[std::size_t(i)] = sy;
        out.x[std::size_t(i)] = round_to_int(std::clamp(sx, -max_pixel_coordinate, max_pixel_coordinate) * subpixel_one);
        out.y[std::size_t(i)] = round_to_int(std::clamp(sy, -max_pixel_coordinate, max_pixel_coordinate) * subpixel_one);
    }
    std::int64_t area2 = (out.x[1] - out.x[0]) * (out.y[2] - out.y[0]) - (out.y[1] - out.y[0]) * (out.x[2] - out.x[0]);
    if (area2 == 0) return false;
    // y points down on screen, so a triangle counter-clockwise in NDC (a front face)
    // has negative area here.
    out.front_facing = area2 < 0;
    if (cull == CullMode::back && !out.front_facing) return false;
    for (int i = 0; i < 3; ++i) {
        out.z[std::size_t(i)] = std::clamp(v[i]->clip.z * inv_w[i] * 0.5 + 0.5, 0.0, 1.0);
        out.inv_w[std::size_t(i)] = inv_w[i];
        out.attributes[std::size_t(i)] = v[i]->attributes;
    }
    if (area2 < 0) {
        std::swap(out.x[1], out.x[2]);
        std::swap(out.y[1], out.y[2]);
        std::swap(out.fx[1], out.fx[2]);
        std::swap(out.fy[1], out.fy[2]);
        std::swap(out.z[1], out.z[2]);
        std::swap(out.inv_w[1], out.inv_w[2]);
        std::swap(out.attributes[1], out.attributes[2]);
        area2 = -area2;
    }
    out.area2 = area2;
    out.farea2 = (out.fx[1] - out.fx[0]) * (out.fy[2] - out.fy[0]) - (out.fy[1] - out.fy[0]) * (out.fx[2] - out.fx[0]);
    if (!(out.farea2 > 0.0)) {
        // Snapping made a sliver of the opposite orientation (or none) non-degenerate:
        // interpolate on the snapped triangle instead.
        for (int i = 0; i < 3; ++i) {
            out.fx[std::size_t(i)] = double(out.x[std::size_t(i)]) / double(subpixel_one);
            out.fy[std::size_t(i)] = double(out.y[std::size_t(i)]) / double(subpixel_one);
        }
        out.farea2 = double(area2) / double(subpixel_one * subpixel_one);
    }
    out.draw = draw;
    out.face = face;
    const std::int64_t min_x = std::min({out.x[0], out.x[1], out.x[2]});
    const std::int64_t max_x = std::max({out.x[0], out.x[1], out.x[2]});
    const std::int64_t min_y = std::min({out.y[0], out.y[1], out.y[2]});
    const std::int64_t max_y = std::max({out.y[0], out.y[1], out.y[2]});
    out.min_x = int(std::max<std::int64_t>(0, floor_div(min_x, subpixel_one)));
    out.min_y = int(std::max<std::int64_t>(0, floor_div(min_y, subpixel_one)));
    out.max_x = int(std::min<std::int64_t>(width - 1, floor_div(max_x, subpixel_one)));
    out.max_y = int(std::min<std::int64_t>(height - 1, floor_div(max_y, subpixel_one)));
    return out.min_x <= out.max_x && out.min_y <= out.max_y;
}

TileBins bin_triangles(const std::vector<ScreenTriangle>& triangles, int width, int height, int threads) {
    TileBins bins;
    bins.tiles_x = (width + tile_size - 1) / tile_size;
    bins.tiles_y = (height + tile_size - 1) / tile_size;
    const std::size_t tiles = std::size_t(bins.tiles_x) * std::size_t(bins.tiles_y);
    // Consecutive runs of triangles are binned apart, then each tile's lists are joined
    // in run order: submission order within every tile, as blending needs.
    const std::size_t runs = triangles.size() < 65536 ? 1 : std::size_t(std::max(threads, 1));
    std::vector<std::vector<std::vector<std::uint32_t>>> partial(runs, std::vector<std::vector<std::uint32_t>>(tiles));
    parallel_for(runs, threads, [&](std::size_t r) {
        const std::size_t begin = triangles.size() * r / runs, end = triangles.size() * (r + 1) / runs;
        for (std::size_t i = begin; i < end; ++i) {
            const ScreenTriangle& t = triangles[i];
            for (int ty = t.min_y / tile_size; ty <= t.max_y / tile_size; ++ty) {
                for (int tx = t.min_x / tile_size; tx <= t.max_x / tile_size; ++tx) {
                    partial[r][std::size_t(ty) * std::size_t(bins.tiles_x) + std::size_t(tx)].push_back(std::uint32_t(i));
                }
            }
        }
    });
    if (runs == 1) {
        bins.triangles = std::move(partial[0]);
        return bins;
    }
    bins.triangles.resize(tiles);
    parallel_for(tiles, threads, [&](std::size_t k) {
        std::size_t n = 0;
        for (const auto& p : partial) n += p[k].size();
        bins.triangles[k].reserve(n);
        for (const auto& p : partial) bins.triangles[k].insert(bins.triangles[k].end(), p[k].begin(), p[k].end());
    });
    return bins;
}

glm::dvec3 screen_weights(const ScreenTriangle& t, double px, double py) {
    double e[3];
    for (int i = 0; i < 3; ++i) {
        const std::size_t a = std::size_t((i + 1) % 3), b = std::size_t((i + 2) % 3);
        e[i] = (t.fx[b] - t.fx[a]) * (py - t.fy[a]) - (t.fy[b] - t.fy[a]) * (px - t.fx[a]);
    }
    const double inv = 1.0 / t.farea2;
    return {e[0] * inv, e[1] * inv, e[2] * inv};
}

std::vector<glm::i64vec2> sample_pattern(int samples) {
    std::vector<glm::i64vec2> out;
    if (samples == 4) {
        for (const auto& [x, y] : {std::pair{3, 1}, std::pair{7, 3}, std::pair{1, 5}, std::pair{5, 7}}) {
            out.emplace_back(std::int64_t(x) * subpixel_one / 8, std::int64_t(y) * subpixel_one / 8);
        }
        return out;
    }
    int k = 1;
    while (k * k < samples) ++k;
    for (int j = 0; j < k; ++j) {
        for (int i = 0; i < k; ++i) {
            out.emplace_back(std::llround((i + 0.5) / k * double(subpixel_one)), std::llround((j + 0.5) / k * double(subpixel_one)));
        }
    }
    return out;
}

}  // namespace shade
