#include "core/render/raster.h"

#include <algorithm>
#include <cmath>

#include "core/util/parallel.h"

namespace shade {
namespace {}  // namespace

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
    p.standard = true;
    p.guard_x = gx;
    p.guard_y = gy;
    return p;
}

ScreenTriangle expand_triangle(const TriangleRecord& r, const ScreenVertex* vertices) {
    ScreenTriangle t;
    const WeightTriangle w = weight_triangle(r, vertices);
    for (std::size_t i = 0; i < 3; ++i) {
        const ScreenVertex& v = vertices[r.vertices[i]];
        t.x[i] = v.x;
        t.y[i] = v.y;
        t.z[i] = v.z;
        t.inv_w[i] = v.inv_w;
    }
    t.fx = w.fx;
    t.fy = w.fy;
    t.farea2 = w.area2;
    t.attributes = r.vertices;
    t.area2 = (t.x[1] - t.x[0]) * (t.y[2] - t.y[0]) - (t.y[1] - t.y[0]) * (t.x[2] - t.x[0]);
    t.draw = r.draw;
    t.face = r.face;
    t.front_facing = r.front_facing;
    t.min_x = r.min_x, t.min_y = r.min_y, t.max_x = r.max_x, t.max_y = r.max_y;
    return t;
}

bool setup_triangle(const ClipVertex& a, const ClipVertex& b, const ClipVertex& c, int width, int height, CullMode cull,
                    std::uint32_t draw, std::uint32_t face, ScreenTriangle& out) {
    std::array<ScreenVertex, 3> v;
    if (!project_vertex(a.clip, width, height, v[0]) || !project_vertex(b.clip, width, height, v[1]) ||
        !project_vertex(c.clip, width, height, v[2])) {
        return false;
    }
    TriangleRecord r{};
    if (!setup_record({&v[0], &v[1], &v[2]}, {0, 1, 2}, width, height, cull, draw, face, r)) return false;
    out = expand_triangle(r, v.data());
    for (std::uint32_t& i : out.attributes)
        i = std::array<std::uint32_t, 3>{a.attributes, b.attributes, c.attributes}[i];
    return true;
}

TileBins bin_triangles(std::span<const TriangleRecord> triangles, int width, int height, int threads) {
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
            const TriangleRecord& t = triangles[i];
            for (int ty = t.min_y / tile_size; ty <= t.max_y / tile_size; ++ty) {
                for (int tx = t.min_x / tile_size; tx <= t.max_x / tile_size; ++tx) {
                    partial[r][std::size_t(ty) * std::size_t(bins.tiles_x) + std::size_t(tx)].push_back(
                        std::uint32_t(i));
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
            out.emplace_back(std::llround((i + 0.5) / k * double(subpixel_one)),
                             std::llround((j + 0.5) / k * double(subpixel_one)));
        }
    }
    return out;
}

}  // namespace shade
