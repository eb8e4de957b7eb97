// The SIMD pixel path: per tile, every visible sample's triangle is gathered, then for
// all samples at once in SIMD lanes (core/render/shading_simd.h) either the surface
// point (the perspective-correct position and normal, the draw's material) is lit by
// the equation, or (Gouraud and flat) the vertices' or face's lighting is
// interpolated; the samples are then resolved into pixels. It serves frames whose
// draws are all Phong-shaded with constant materials (no texture, vertex colour or
// maps) or all lit per vertex without a texture or maps, in both cases without fog,
// blending or AOVs; every other frame keeps the scalar kernels of
// core/render/kernels.cpp, which stay the reference.
#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config/choices.h"
#include "core/render/frame.h"
#include "core/render/raster.h"
#include "core/render/resolve.h"
#include "core/render/shading_simd.h"

namespace shade {
namespace {

/// The lights and the viewer as the SIMD code takes them (the plan's prepared lights).
SimdLighting simd_lighting(const RenderPlan& plan) {
    SimdLighting s;
    // The scalar equation's order: directional lights, then point lights, then spots.
    for (const auto* group : {&plan.lights_f.directional, &plan.lights_f.point, &plan.lights_f.spot}) {
        s.lights.insert(s.lights.end(), group->begin(), group->end());
    }
    s.global_ambient = plan.params.global_ambient;
    s.eye = plan.params.eye;
    s.view_direction = plan.params.view_direction;
    s.specular = plan.specular;
    s.local_viewer = plan.params.local_viewer;
    s.clamp = plan.gl_compat;
    s.brdf = plan.brdf;
    s.environment = plan.environment.get();
    s.orthographic = plan.view.projection == Projection::orthographic;
    return s;
}

/// A tile's worth of gathered samples, kept per thread between tiles.
struct TileWork {
    SimdSamples samples;
    SimdTriangles triangles;
    SimdColourTriangles colour_triangles;  ///< the vertex-lit path's
    SimdMaterials materials;
    std::vector<std::pair<std::uint32_t, std::int32_t>> material_of_draw;  ///< the tile's draws
    std::vector<std::uint16_t> pixel_of;                                   ///< the tile pixel each point belongs to
    std::vector<float> r, g, b;
    /// The tile's slot of each frame triangle (-1: not yet in the tile), reset after
    /// each tile for the triangles it saw: each triangle is set up once per tile.
    std::vector<std::int32_t> slot_of_triangle;
    std::vector<std::int32_t> seen;
    ResolveBuffers resolve;
};

std::int32_t material_slot(TileWork& work, const Frame& frame, std::uint32_t draw);

/// Adds triangle `owner` to the tile's table: screen_weights' edge functions e_i as
/// planes, times 1/w_i (so that q_i / Σ q are the perspective-correct weights; the
/// area cancels), moved to the tile's corner (x0, y0) so float keeps their precision.
/// Read from the record and its vertices (what expand_triangle would give).
struct WeightPlanes {
    double a[3], b[3], c[3];
};

WeightPlanes weight_planes(const Frame& frame, const TriangleRecord& t, int x0, int y0) {
    const ScreenVertex* v[3] = {&frame.screen[t.vertices[0]], &frame.screen[t.vertices[1]],
                                &frame.screen[t.vertices[2]]};
    const WeightTriangle weights = weight_triangle(t, frame.screen.data());
    const std::array<double, 3>&fx = weights.fx, &fy = weights.fy;
    WeightPlanes p;
    for (int i = 0; i < 3; ++i) {
        const int from = (i + 1) % 3, to = (i + 2) % 3;
        const double dx = fx[to] - fx[from], dy = fy[to] - fy[from];
        p.a[i] = -dy * v[i]->inv_w;
        p.b[i] = dx * v[i]->inv_w;
        p.c[i] = (dy * (fx[from] - x0) - dx * (fy[from] - y0)) * v[i]->inv_w;
    }
    return p;
}

std::int32_t add_triangle(TileWork& work, const Frame& frame, std::int32_t owner, int x0, int y0) {
    const TriangleRecord& t = frame.triangles[std::size_t(owner)];
    const WeightPlanes p = weight_planes(frame, t, x0, y0);
    glm::vec3 world[3], normal[3];
    const bool flip = !t.front_facing && frame.draws[t.draw].two_sided;
    for (int i = 0; i < 3; ++i) {
        const Varyings& vary = frame.varyings[t.vertices[std::size_t(i)]];
        world[i] = vary.world;
        normal[i] = flip ? -vary.normal : vary.normal;
    }
    return work.triangles.push(p.a, p.b, p.c, world, normal, material_slot(work, frame, t.draw));
}

/// The same for a triangle lit per vertex: its vertices' lighting (Gouraud) or its
/// face's (flat, at all three), each the sum of its terms, back or front.
std::int32_t add_vertex_lit_triangle(TileWork& work, const Frame& frame, std::int32_t owner, int x0, int y0) {
    const TriangleRecord& t = frame.triangles[std::size_t(owner)];
    const WeightPlanes p = weight_planes(frame, t, x0, y0);
    const Draw& d = frame.draws[t.draw];
    const bool back = !t.front_facing && d.two_sided;
    glm::vec3 colour[3];
    for (int i = 0; i < 3; ++i) {
        if (d.mode == ShadingMode::flat) {  // GL's: the provoking vertex (t.face), else the face lit at its centroid
            const LitColour& f = frame.plan->flat_source == FlatSource::provoking ? frame.lit_colours[t.face]
                                                                                  : frame.face_colours[t.face];
            colour[i] = back ? f.back : f.front;
        } else {
            const LitColour& l = frame.lit_colours[t.vertices[std::size_t(i)]];
            colour[i] = back ? l.back : l.front;
        }
    }
    return work.colour_triangles.push(p.a, p.b, p.c, colour);
}

std::int32_t material_slot(TileWork& work, const Frame& frame, std::uint32_t draw) {
    for (const auto& [d, slot] : work.material_of_draw) {
        if (d == draw) return slot;
    }
    const Material& m = frame.draws[draw].material;
    const std::int32_t slot =
        work.materials.push(m.ambient, m.diffuse, m.specular, m.emission, m.shininess, pbr_surface(m, MapTexels{}));
    work.material_of_draw.emplace_back(draw, slot);
    return slot;
}

/// VertexLit: the samples' colours are interpolated (Gouraud, flat), else lit (Phong).
template <bool VertexLit>
TileTimes shade_tile_simd(const Frame& frame, const TileVisibility& tile, Image& image, AovImages*) {
    const RenderPlan& plan = *frame.plan;
    thread_local TileWork work;
    work.triangles.clear();
    work.colour_triangles.clear();
    work.materials.clear();
    work.material_of_draw.clear();
    const int width = tile.x1 - tile.x0 + 1, height = tile.y1 - tile.y0 + 1;
    // Sized for every sample of the tile (and the padding), then written by index: the
    // gather is the scalar part of this path, so it does no more than it must.
    const std::size_t most = std::size_t(width * height * tile.samples) + simd_max_lanes;
    SimdSamples& samples = work.samples;
    samples.x.resize(most), samples.y.resize(most), samples.triangle.resize(most);
    work.pixel_of.resize(most);
    float offset_x[256], offset_y[256];
    for (int s = 0; s < tile.samples; ++s) {
        offset_x[s] = tile.samples == 1 ? 0.5f : float(double(tile.sample_offsets[s].x) / double(subpixel_one));
        offset_y[s] = tile.samples == 1 ? 0.5f : float(double(tile.sample_offsets[s].y) / double(subpixel_one));
    }
    if (work.slot_of_triangle.size() != frame.triangles.size())
        work.slot_of_triangle.assign(frame.triangles.size(), -1);
    std::size_t count = 0;
    std::int32_t last_owner = -1, last_slot = -1;  // neighbouring samples mostly see one triangle
    // Plain pointers: `work` is thread_local, and through it every store would
    // re-read the thread's base.
    float* const xs = samples.x.data();
    float* const ys = samples.y.data();
    std::int32_t* const slots = samples.triangle.data();
    std::uint16_t* const pixels = work.pixel_of.data();
    std::int32_t* const slot_of = work.slot_of_triangle.data();
    const auto slot_for = [&](std::int32_t owner) {
        if (owner != last_owner) {
            last_owner = owner;
            std::int32_t& slot = slot_of[std::size_t(owner)];
            if (slot < 0) {
                slot = VertexLit ? add_vertex_lit_triangle(work, frame, owner, tile.x0, tile.y0)
                                 : add_triangle(work, frame, owner, tile.x0, tile.y0);
                work.seen.push_back(owner);
            }
            last_slot = slot;
        }
        return last_slot;
    };
    for (int dy = 0; dy < height; ++dy) {
        const std::int32_t* row = tile.owner + std::size_t(dy * tile_size * tile.samples);
        if (tile.samples == 1) {  // compacted in SIMD lanes; pixel_of is not needed (pixels are written in row order)
            const std::size_t first = count;
            count += collect_visible(row, width, float(dy) + 0.5f, xs + count, ys + count, slots + count);
            for (std::size_t k = first; k < count; ++k) slots[k] = slot_for(slots[k]);
            continue;
        }
        for (int dx = 0; dx < width; ++dx) {
            for (int s = 0; s < tile.samples; ++s) {
                const std::int32_t owner = row[dx * tile.samples + s];
                if (owner < 0) continue;
                xs[count] = float(dx) + offset_x[s];
                ys[count] = float(dy) + offset_y[s];
                slots[count] = slot_for(owner);
                pixels[count] = std::uint16_t(dy * tile_size + dx);
                ++count;
            }
        }
    }
    for (std::int32_t t : work.seen) work.slot_of_triangle[std::size_t(t)] = -1;
    work.seen.clear();
    samples.count = count;
    if (count > 0) {  // a tile with nothing seen goes straight to the resolve, which writes its background
        for (std::size_t k = count; k % simd_max_lanes != 0; ++k) {  // padding: copies of the last sample
            samples.x[k] = samples.x[count - 1], samples.y[k] = samples.y[count - 1],
            samples.triangle[k] = samples.triangle[count - 1];
        }
        const std::size_t padded = (count + simd_max_lanes - 1) / simd_max_lanes * simd_max_lanes;
        work.r.resize(padded), work.g.resize(padded), work.b.resize(padded);
        if constexpr (VertexLit) {
            shade_vertex_lit_samples(samples, work.colour_triangles, plan.gl_compat, work.r.data(), work.g.data(),
                                     work.b.data());
        } else {
            shade_samples(samples, work.triangles, work.materials, simd_lighting(plan), work.r.data(), work.g.data(),
                          work.b.data());
        }
    }

    const auto resolve_start = std::chrono::steady_clock::now();
    const TileBounds bounds{tile.x0, tile.y0, tile.x1, tile.y1};
    if (tile.samples == 1) {
        resolve_one_sample(tile.owner, work.r.data(), work.g.data(), work.b.data(), bounds, plan.background, image);
    } else {
        resolve_samples(work.pixel_of.data(), work.r.data(), work.g.data(), work.b.data(), count, tile.samples, bounds,
                        plan.background, work.resolve, image);
    }
    return {std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - resolve_start).count()};
}

}  // namespace

bool simd_lights_vertices(const Frame& frame, bool aovs) {
    const std::optional<PixelKernel> kernel = simd_kernel(frame, aovs);
    return kernel && kernel->shade == &shade_tile_simd<true>;
}

void light_vertices_simd(const RenderPlan& plan, const Draw& d, const Varyings* vertices, std::size_t count,
                         LitColour* out) {
    thread_local SimdPoints points;
    thread_local SimdMaterials materials;
    thread_local std::vector<float> r, g, b;
    if (count == 0) return;
    points.clear();
    materials.clear();
    const Material& m = d.material;
    const bool coloured = !d.primitive->colors.empty();  // GL's colour material: one material a vertex
    const auto material_for = [&](const glm::vec3& colour) {
        return materials.push(m.ambient * colour, m.diffuse * colour, m.specular, m.emission, m.shininess);
    };
    const std::int32_t shared = coloured ? 0 : material_for(glm::vec3(1.0f));
    // Written by index into arrays sized once (a push a field was a third of this stage).
    const std::size_t padded = (count + simd_max_lanes - 1) / simd_max_lanes * simd_max_lanes;
    for (auto* field : {&points.px, &points.py, &points.pz, &points.nx, &points.ny, &points.nz}) field->resize(padded);
    points.material.resize(padded);
    for (std::size_t i = 0; i < padded; ++i) {
        const Varyings& v = vertices[std::min(i, count - 1)];  // the padding: copies of the last vertex
        points.px[i] = v.world.x, points.py[i] = v.world.y, points.pz[i] = v.world.z;
        points.nx[i] = v.normal.x, points.ny[i] = v.normal.y, points.nz[i] = v.normal.z;
        points.material[i] = coloured && i < count ? material_for(glm::vec3(v.color)) : shared;
    }
    points.count = count;
    r.resize(points.px.size()), g.resize(points.px.size()), b.resize(points.px.size());
    const SimdLighting lighting = simd_lighting(plan);
    const auto store = [&](glm::vec3 LitColour::*side) {
        shade_points(points, materials, lighting, r.data(), g.data(), b.data());
        for (std::size_t i = 0; i < count; ++i) {
            const glm::vec3 c(r[i], g[i], b[i]);
            out[i].*side = plan.gl_compat ? glm::max(c, glm::vec3(0.0f)) : c;  // the clamp's lower half
        }
    };
    store(&LitColour::front);
    if (!d.two_sided) {
        for (std::size_t i = 0; i < count; ++i) out[i].back = out[i].front;  // never read: written, not left unset
        return;
    }
    for (std::size_t i = 0; i < points.nx.size(); ++i)
        points.nx[i] = -points.nx[i], points.ny[i] = -points.ny[i], points.nz[i] = -points.nz[i];
    store(&LitColour::back);
}

std::optional<PixelKernel> simd_kernel(const Frame& frame, bool aovs) {
    const RenderPlan& plan = *frame.plan;
    if (plan.kernel != KernelChoice::automatic || plan.precision != Precision::single || aovs ||
        plan.features.transparency || plan.fog.mode != FogMode::none) {
        return std::nullopt;
    }
    // Every draw per pixel, or every draw per vertex (flat and Gouraud may mix: a flat
    // triangle is one colour three times); vertex colours are inside the vertex-lit
    // modes' lighting, and a texture or map is read per pixel by the scalar kernels.
    bool phong = false, vertex_lit = false, flat = false, gouraud = false;
    for (const Draw& d : frame.draws) {
        if (d.texture || d.mapped) return std::nullopt;
        if (d.mode == ShadingMode::phong) {
            if (!d.primitive->colors.empty()) return std::nullopt;
            phong = true;
        } else {
            vertex_lit = true;
            (d.mode == ShadingMode::flat ? flat : gouraud) = true;
        }
    }
    if (phong && vertex_lit) return std::nullopt;
    if (vertex_lit) {
        return PixelKernel{&shade_tile_simd<true>,
                           gouraud && flat ? "simd_vertex_lit"
                           : flat          ? "simd_flat"
                                           : "simd_gouraud",
                           true};
    }
    const std::string environment = plan.environment ? "_env" : "";
    if (plan.brdf == Brdf::gltf) return PixelKernel{&shade_tile_simd<false>, "simd_gltf" + environment, true};
    return PixelKernel{&shade_tile_simd<false>,
                       "simd_phong_" + kernel_lighting_name(plan.specular, plan.params.local_viewer) + environment,
                       true};
}

}  // namespace shade
