#include "core/render/visibility.h"

#include <algorithm>
#include <limits>

#include "core/render/coverage_simd.h"
#include "core/render/raster.h"

namespace shade {
namespace {

/// Calls visit(sample x, sample y, buffer index, window depth) for every sample of the
/// tile that `t` covers; returns how many.
template <typename Visit>
std::uint64_t cover_samples(const ScreenTriangle& t, const TileVisibility& vis, Visit&& visit) {
    std::uint64_t covered = 0;
    for (int s = 0; s < vis.samples; ++s) {
        const glm::i64vec2 o = vis.sample_offsets[s];
        const double ox = double(o.x) / double(subpixel_one), oy = double(o.y) / double(subpixel_one);
        cover_tile(
            t, vis.x0, vis.y0, vis.x1, vis.y1,
            [&](int x, int y) {
                ++covered;
                const double sx = x + ox, sy = y + oy;
                const std::size_t k = std::size_t(((y - vis.y0) * tile_size + (x - vis.x0)) * vis.samples + s);
                visit(sx, sy, k, window_depth(t, screen_weights(t, sx, sy)));
            },
            o.x, o.y);
    }
    return covered;
}

}  // namespace

void group_fragments(std::size_t samples, TransparencySort sort, TileBuffers& b) {
    b.starts.assign(samples + 1, 0);
    for (const auto& f : b.found) ++b.starts[f.first + 1];
    for (std::size_t k = 0; k < samples; ++k) b.starts[k + 1] += b.starts[k];
    b.fragments.resize(b.found.size());
    std::vector<std::uint32_t> fill(b.starts.begin(), b.starts.end() - 1);
    for (const auto& f : b.found) b.fragments[fill[f.first]++] = f.second;
    if (sort != TransparencySort::exact) return;
    for (std::size_t k = 0; k < samples; ++k) {
        std::stable_sort(b.fragments.begin() + std::ptrdiff_t(b.starts[k]),
                         b.fragments.begin() + std::ptrdiff_t(b.starts[k + 1]),
                         [](const Fragment& x, const Fragment& y) { return x.depth > y.depth; });
    }
}

std::uint64_t tile_visibility(const Frame& frame, const TileTriangles& triangles, bool transparency,
                              TransparencySort sort, TileVisibility& vis, TileBuffers& b) {
    const std::size_t n = std::size_t(tile_size * tile_size * vis.samples);
    b.depth.assign(n + coverage_padding, std::numeric_limits<double>::infinity());
    b.owner.assign(n + coverage_padding, -1);
    // The SIMD loop where it takes the sample count, unless the scalar kernel was asked for.
    const bool simd = frame.plan->kernel != KernelChoice::scalar && cover_opaque_simd_takes(vis.samples);
    const auto is_masked = [&](std::uint32_t ti) {
        return frame.draws[frame.triangles[ti].draw].material.alpha_mode == AlphaMode::mask;
    };
    std::uint64_t covered = 0;
    const std::vector<std::uint32_t>& list = *triangles.list;
    std::size_t next = 0;
    // Opaque and MASK surfaces: depth test and depth write.
    for (; next < list.size() && list[next] < triangles.first_transparent; ++next) {
        if (simd && !is_masked(list[next])) {
            std::size_t end = next + 1;
            while (end < list.size() && list[end] < triangles.first_transparent && !is_masked(list[end])) ++end;
            covered += cover_opaque_simd(
                {frame.triangles.data(), frame.screen.data(), list.data() + next, end - next, frame.varyings.data(),
                 sizeof(Varyings)},
                {vis.x0, vis.y0, vis.x1, vis.y1, b.depth.data(), b.owner.data(), vis.samples, vis.sample_offsets});
            next = end - 1;
            continue;
        }
        const std::uint32_t ti = list[next];
        const ScreenTriangle t = frame.triangle(ti);
        const Material& material = frame.draws[t.draw].material;
        const bool masked = material.alpha_mode == AlphaMode::mask;
        covered += cover_samples(t, vis, [&](double sx, double sy, std::size_t k, double z) {
            if (!(z < b.depth[k])) return;  // strict: the first triangle at a depth keeps the sample
            // glTF MASK: the alpha test decides coverage, and kept samples write depth.
            if (masked && surface_alpha(frame, t, sx, sy) < material.alpha_cutoff) return;
            b.depth[k] = z;
            b.owner[k] = std::int32_t(ti);
        });
    }
    // BLEND surfaces: depth test against the opaque depth, no depth write; every
    // surviving fragment is kept for blending, in list (blending) order.
    b.found.clear();
    for (; next < list.size(); ++next) {
        const std::uint32_t ti = list[next];
        covered += cover_samples(frame.triangle(ti), vis, [&](double, double, std::size_t k, double z) {
            if (z < b.depth[k]) b.found.push_back({std::uint32_t(k), Fragment{ti, z}});
        });
    }
    vis.owner = b.owner.data();
    if (transparency) {
        group_fragments(n, sort, b);
        vis.fragments = b.fragments.data();
        vis.fragment_start = b.starts.data();
    }
    return covered;
}

}  // namespace shade
