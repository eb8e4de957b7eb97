// The SIMD pixel path for per-pixel lighting: per tile, every visible sample's
// surface point is gathered (the perspective-correct position and normal, the draw's
// material), the equation is evaluated for all of them at once in SIMD lanes
// (core/shade_simd.h), and the samples are resolved into pixels. It serves frames
// whose draws are all Phong-shaded with constant materials (no texture, vertex
// colour or maps), without fog, blending or AOVs; every other frame
// keeps the scalar kernels of core/render_kernels.cpp, which stay the reference.
#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/frame.h"
#include "core/raster.h"
#include "core/shade_simd.h"

namespace shade {
namespace {

/// The lights and the viewer as the SIMD code takes them (the plan's prepared lights).
SimdLighting simd_lighting(const RenderPlan& plan) {
    SimdLighting s;
    auto add = [&](const PreparedLight<float>& l) {
        SimdLight out;
        out.type = l.type;
        out.position = l.position;
        out.to_light = l.to_light;
        out.fixed_half = l.fixed_half;
        out.ambient = l.ambient, out.diffuse = l.diffuse, out.specular = l.specular;
        out.falloff = l.falloff;
        out.constant = l.constant, out.linear = l.linear, out.quadratic = l.quadratic, out.range = l.range;
        out.spot_direction = l.spot_direction;
        out.spot_shape = l.spot_shape;
        out.has_cone = l.has_cone;
        out.spot_exponent = l.spot_exponent;
        out.cos_cutoff = l.cos_cutoff, out.cos_inner = l.cos_inner, out.cos_outer = l.cos_outer;
        s.lights.push_back(out);
    };
    // The scalar equation's order: directional lights, then point lights, then spots.
    for (const auto& l : plan.lights_f.directional) add(l);
    for (const auto& l : plan.lights_f.point) add(l);
    for (const auto& l : plan.lights_f.spot) add(l);
    s.global_ambient = plan.params.global_ambient;
    s.eye = plan.params.eye;
    s.view_direction = plan.params.view_direction;
    s.specular = plan.features.specular ? plan.params.specular : SpecularModel::none;
    s.local_viewer = plan.params.local_viewer;
    s.clamp = plan.gl_compat;
    return s;
}

/// A tile's worth of gathered samples, kept per thread between tiles.
struct TileWork {
    SimdPoints points;
    SimdMaterials materials;
    std::vector<std::pair<std::uint32_t, std::int32_t>> material_of_draw;  ///< the tile's draws
    std::vector<std::uint16_t> pixel_of;  ///< the tile pixel each point belongs to
    std::vector<float> r, g, b;
    std::vector<glm::vec3> sum;
    std::vector<std::uint16_t> covered;
};

/// One triangle as the gather reads it: the perspective-correct weights at (px, py) are
/// q_i / Σ q_j with q_i = a_i·px + b_i·py + c_i (the edge functions times 1/w; the
/// area cancels), so a sample costs six multiply-adds and a division, not a call.
struct GatherTriangle {
    std::int32_t owner = -1;
    double a[3]{}, b[3]{}, c[3]{};
    glm::vec3 world[3]{glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)}, normal[3]{glm::vec3(0.0f), glm::vec3(0.0f), glm::vec3(0.0f)};
    bool flip = false;
    std::int32_t material = 0;

    glm::vec3 weights(double px, double py) const {
        const double q0 = (a[0] * px + b[0] * py + c[0]), q1 = (a[1] * px + b[1] * py + c[1]), q2 = (a[2] * px + b[2] * py + c[2]);
        const double inv = 1.0 / (q0 + q1 + q2);
        return glm::vec3(float(q0 * inv), float(q1 * inv), float(q2 * inv));
    }
};

std::int32_t material_slot(TileWork& work, const Frame& frame, std::uint32_t draw);

void prepare(GatherTriangle& g, TileWork& work, const Frame& frame, std::int32_t owner) {
    const ScreenTriangle& t = frame.triangles[std::size_t(owner)];
    g.owner = owner;
    for (int i = 0; i < 3; ++i) {
        // screen_weights' edge function e_i, expanded into a plane and scaled by 1/w_i.
        const std::size_t from = std::size_t((i + 1) % 3), to = std::size_t((i + 2) % 3);
        const double dx = t.fx[to] - t.fx[from], dy = t.fy[to] - t.fy[from];
        g.a[i] = -dy * t.inv_w[std::size_t(i)];
        g.b[i] = dx * t.inv_w[std::size_t(i)];
        g.c[i] = (dy * t.fx[from] - dx * t.fy[from]) * t.inv_w[std::size_t(i)];
        const Varyings& v = frame.varyings[t.attributes[std::size_t(i)]];
        g.world[i] = v.world;
        g.normal[i] = v.normal;
    }
    g.flip = !t.front_facing && frame.draws[t.draw].two_sided;
    g.material = material_slot(work, frame, t.draw);
}

std::int32_t material_slot(TileWork& work, const Frame& frame, std::uint32_t draw) {
    for (const auto& [d, slot] : work.material_of_draw) {
        if (d == draw) return slot;
    }
    const Material& m = frame.draws[draw].material;
    const std::int32_t slot = work.materials.push(m.ambient, m.diffuse, m.specular, m.emission, m.shininess);
    work.material_of_draw.emplace_back(draw, slot);
    return slot;
}

void shade_tile_simd(const Frame& frame, const TileVisibility& tile, Image& image, AovImages*) {
    const RenderPlan& plan = *frame.plan;
    thread_local TileWork work;
    work.points.clear();
    work.materials.clear();
    work.material_of_draw.clear();
    work.pixel_of.clear();
    const int width = tile.x1 - tile.x0 + 1;
    GatherTriangle g;  // the last triangle seen: neighbouring samples mostly share it
    for (int y = tile.y0; y <= tile.y1; ++y) {
        for (int x = tile.x0; x <= tile.x1; ++x) {
            const std::size_t first = std::size_t(((y - tile.y0) * tile_size + (x - tile.x0)) * tile.samples);
            for (int s = 0; s < tile.samples; ++s) {
                const std::int32_t owner = tile.owner[first + std::size_t(s)];
                if (owner < 0) continue;
                const double sx = tile.samples == 1 ? x + 0.5 : x + double(tile.sample_offsets[s].x) / double(subpixel_one);
                const double sy = tile.samples == 1 ? y + 0.5 : y + double(tile.sample_offsets[s].y) / double(subpixel_one);
                if (owner != g.owner) prepare(g, work, frame, owner);
                const glm::vec3 w = g.weights(sx, sy);
                const glm::vec3 p = w.x * g.world[0] + w.y * g.world[1] + w.z * g.world[2];
                glm::vec3 n = w.x * g.normal[0] + w.y * g.normal[1] + w.z * g.normal[2];
                if (g.flip) n = -n;
                work.points.push(p, n, g.material);
                work.pixel_of.push_back(std::uint16_t((y - tile.y0) * width + (x - tile.x0)));
            }
        }
    }
    if (work.points.px.empty()) return;
    work.points.pad();
    const std::size_t padded = work.points.px.size();
    work.r.resize(padded), work.g.resize(padded), work.b.resize(padded);
    shade_points(work.points, work.materials, simd_lighting(plan), work.r.data(), work.g.data(), work.b.data());

    // The resolve, in linear light: covered samples, and the background for the rest.
    const std::size_t pixels = std::size_t(width) * std::size_t(tile.y1 - tile.y0 + 1);
    work.sum.assign(pixels, glm::vec3(0.0f));
    work.covered.assign(pixels, 0);
    for (std::size_t k = 0; k < work.points.count; ++k) {
        work.sum[work.pixel_of[k]] += glm::vec3(work.r[k], work.g[k], work.b[k]);
        ++work.covered[work.pixel_of[k]];
    }
    const float inv_samples = 1.0f / float(tile.samples);
    for (std::size_t i = 0; i < pixels; ++i) {
        if (work.covered[i] == 0) continue;  // the image already holds the background
        const float uncovered = float(tile.samples - work.covered[i]);
        const glm::vec3 rgb = (work.sum[i] + uncovered * glm::vec3(plan.background)) * inv_samples;
        const float alpha = (float(work.covered[i]) + uncovered * plan.background.a) * inv_samples;
        image.at(tile.x0 + int(i % std::size_t(width)), tile.y0 + int(i / std::size_t(width))) = glm::vec4(rgb, alpha);
    }
}

}  // namespace

std::optional<PixelKernel> simd_kernel(const Frame& frame, bool aovs) {
    const RenderPlan& plan = *frame.plan;
    if (plan.kernel != KernelChoice::automatic || plan.precision != Precision::single || aovs || plan.features.transparency ||
        plan.fog.mode != FogMode::none) {
        return std::nullopt;
    }
    for (const Draw& d : frame.draws) {
        if (d.mode != ShadingMode::phong || d.texture || d.mapped || !d.primitive->colors.empty()) return std::nullopt;
    }
    constexpr const char* model_names[] = {"phong", "blinn", "blinn_matched", "blinn_normalized", "nospec"};
    const SpecularModel model = plan.features.specular ? plan.params.specular : SpecularModel::none;
    std::string name = std::string("simd_phong_") + model_names[int(model)];
    if (model != SpecularModel::none) name += plan.params.local_viewer ? "_local" : "_infinite";
    return PixelKernel{&shade_tile_simd, name};
}

}  // namespace shade
