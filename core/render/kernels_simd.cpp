// The SIMD pixel path: per tile, every visible sample's triangle is gathered, then for
// all samples at once in SIMD lanes (core/render/shading_simd.h) either the surface
// point (the perspective-correct position and normal, the draw's material) is lit by
// the equation, or (Gouraud and flat) the vertices' or face's lighting is
// interpolated; the samples are then resolved into pixels. It serves frames whose
// draws are all Phong-shaded without vertex colours, their materials constant or made
// per point from a base texture or metallic-roughness maps (core/render/surface_simd.h),
// or all lit per vertex without a texture or maps, in both cases without fog, blending
// or AOVs; every other frame keeps the scalar kernels of core/render/kernels.cpp, which
// stay the reference.
#include <algorithm>
#include <cassert>
#include <chrono>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/config/choices.h"
#include "core/render/frame.h"
#include "core/render/planes_simd.h"
#include "core/render/raster.h"
#include "core/render/resolve.h"
#include "core/render/shading_simd.h"
#include "core/render/surface_simd.h"

namespace shade {
namespace {

static_assert(SampleEntries::tile_width == tile_size);

/// The lights and the viewer as the SIMD code takes them (the plan's prepared lights).
SimdLighting simd_lighting(const RenderPlan& plan) {
    SimdLighting s;
    // The scalar equation's order: directional lights, then point lights, then spots.
    for (const auto* group : {&plan.lights_f.directional, &plan.lights_f.point, &plan.lights_f.spot}) {
        s.lights.insert(s.lights.end(), group->begin(), group->end());
    }
    const auto finite = [](const glm::vec3& c) {
        return std::isfinite(c.x) && std::isfinite(c.y) && std::isfinite(c.z);
    };
    for (const SimdLight& light : s.lights)
        s.finite_colours = s.finite_colours && finite(light.ambient) && finite(light.diffuse) && finite(light.specular);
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
    /// The tile's draws and their slots: in `materials`, or (the surface path) in `surface_draws`.
    std::vector<std::pair<std::uint32_t, std::int32_t>> material_of_draw;
    // The surface path's: each triangle's uv sets and tangents, the draws' materials,
    // and each sample's point and material.
    SimdSurfaceTriangles surface_triangles;
    std::vector<SimdSurfaceDraw> surface_draws;
    SimdPoints points;
    SimdMaterials point_materials;
    std::vector<std::int32_t> pixel_of;  ///< the tile pixel each point belongs to
    SampleEntries entries;               ///< the frame's sample pattern along a tile row
    std::vector<float> r, g, b;
    /// The tile's slot of each frame triangle (-1: not yet in the tile), reset after
    /// each tile for the triangles it saw: each triangle is set up once per tile.
    std::vector<std::int32_t> slot_of_triangle;
    std::vector<std::int32_t> seen;
    /// The seen triangles' corners as their weight planes read them (add_planes).
    std::vector<double> corner_fx[3], corner_fy[3], corner_inv_w[3];
};

std::int32_t material_slot(TileWork& work, const Frame& frame, std::uint32_t draw);

/// The weight planes of the tile's triangles (in `work.seen`'s order, their slots):
/// screen_weights' edge functions e_i as planes, times 1/w_i (so that q_i / Σ q are the
/// perspective-correct weights; the area cancels), moved to the tile's corner so float
/// keeps their precision; each corner where weight_position puts it. In SIMD lanes
/// (core/render/planes_simd.h).
void add_planes(TileWork& work, const Frame& frame, const TileVisibility& tile, std::vector<float> (&a)[3],
                std::vector<float> (&b)[3], std::vector<float> (&c)[3]) {
    const std::size_t n = work.seen.size();
    for (int k = 0; k < 3; ++k) {
        for (auto* corner : {&work.corner_fx[k], &work.corner_fy[k], &work.corner_inv_w[k]})
            corner->resize(n + simd_max_lanes);  // the lanes read whole vectors
    }
    const ScreenVertex* const screen = frame.screen.data();
    for (std::size_t i = 0; i < n; ++i) {
        const TriangleRecord& t = frame.triangles[std::size_t(work.seen[i])];
        for (int k = 0; k < 3; ++k) {
            const ScreenVertex& v = screen[t.vertices[std::size_t(k)]];
            const glm::dvec2 at = weight_position(t, v);
            work.corner_fx[k][i] = at.x, work.corner_fy[k][i] = at.y;
            work.corner_inv_w[k][i] = v.inv_w;
        }
    }
    const PlaneCorners corners{{work.corner_fx[0].data(), work.corner_fx[1].data(), work.corner_fx[2].data()},
                               {work.corner_fy[0].data(), work.corner_fy[1].data(), work.corner_fy[2].data()},
                               {work.corner_inv_w[0].data(), work.corner_inv_w[1].data(), work.corner_inv_w[2].data()}};
    triangle_planes(corners, n, tile.x0, tile.y0, {a[0].data(), a[1].data(), a[2].data()},
                    {b[0].data(), b[1].data(), b[2].data()}, {c[0].data(), c[1].data(), c[2].data()});
}

/// Adds a triangle lit per vertex to the tile's table: its vertices' lighting (Gouraud) or
/// its face's (flat, at all three), each the sum of its terms, back or front; its weight
/// planes come after (add_planes).
std::int32_t add_vertex_lit_triangle(TileWork& work, const Frame& frame, std::int32_t owner) {
    const TriangleRecord& t = frame.triangles[std::size_t(owner)];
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
    return work.colour_triangles.push(colour);
}

/// Which map slots the lanes read, and the channels of each (the lanes compute no alpha).
constexpr std::pair<MapSlot, unsigned> surface_slots[surface_slot_count] = {
    {MapSlot::base_color, slot_channels(MapSlot::base_color, false)},
    {MapSlot::metallic_roughness, slot_channels(MapSlot::metallic_roughness, false)},
    {MapSlot::normal, slot_channels(MapSlot::normal, false)},
    {MapSlot::occlusion, slot_channels(MapSlot::occlusion, false)},
    {MapSlot::emissive, slot_channels(MapSlot::emissive, false)}};

/// Whether the surface path shades a draw as the scalar kernels do: per pixel, no vertex
/// colours, and a lone base texture or metallic-roughness maps (no parameter fixed by the
/// config, no KHR_materials_specular map), each texture one the lanes sample.
bool surface_lanes_shade(const Draw& d) {
    if (d.mode != ShadingMode::phong || !d.primitive->colors.empty()) return false;
    const Material& m = d.material;
    if (!d.mapped) return !d.texture || (m.gltf && lanes_sample(*d.texture));
    if (!m.gltf || m.gltf->workflow != Workflow::metallic_roughness || m.fixed.any()) return false;
    for (const MapSlot other : {MapSlot::specular_glossiness, MapSlot::specular, MapSlot::specular_color}) {
        if (m.has_map(other)) return false;
    }
    for (const auto& [slot, channels] : surface_slots) {
        const Texture* t = d.maps[std::size_t(slot)];
        if (t && (slot != MapSlot::normal || d.normal_mapped) && !lanes_sample(*t)) return false;
    }
    return true;
}

SimdSurfaceDraw surface_draw(const Draw& d, Brdf brdf) {
    SimdSurfaceDraw s;
    const Material& m = d.material;
    s.classic = static_cast<const ClassicMaterial&>(m);
    s.pbr = pbr_surface(m, MapTexels{});
    if (brdf == Brdf::gltf) s.classic.emission = s.pbr.emission;  // the scalar glTF path's
    if (!d.mapped) {
        if (d.texture) {
            s.kind = SurfaceKind::base_texture;
            s.lookups.push_back(
                lookup_of(*d.texture, 0, nullptr, surface_slots[surface_base].second));  // Varyings::uv, set 0 here
            s.lookup_of_slot[surface_base] = 0;
            group_footprints(s);
        }
        return s;
    }
    s.kind = SurfaceKind::metallic_roughness;
    s.inputs = *m.gltf;
    s.f0_classic = glm::min(0.04f * s.inputs.specular_color, glm::vec3(1.0f)) * s.inputs.specular_weight;
    s.normal_mapped = d.normal_mapped;
    const Texture* looked_up[surface_slot_count] = {};
    for (int k = 0; k < surface_slot_count; ++k) {
        const auto& [slot, channels] = surface_slots[k];
        const Texture* t = d.maps[std::size_t(slot)];
        if (!t || (slot == MapSlot::normal && !d.normal_mapped)) continue;
        const TextureSlot& in = s.inputs.maps[std::size_t(slot)];
        // Slots on one texture through one uv set and transform (an ORM texture's
        // occlusion and metallic-roughness) share one lookup.
        int shared = -1;
        for (std::size_t j = 0; j < s.lookups.size() && shared < 0; ++j) {
            const SimdLookup& l = s.lookups[j];
            if (looked_up[j] == t && l.texcoord == in.texcoord && l.transformed == in.transformed &&
                (!in.transformed || l.transform == in.uv_transform))
                shared = int(j);
        }
        if (shared >= 0) {
            s.lookups[std::size_t(shared)].channels |= channels;
        } else {
            shared = int(s.lookups.size());
            looked_up[shared] = t;
            s.lookups.push_back(lookup_of(*t, in.texcoord, &in, channels));
        }
        s.lookup_of_slot[k] = shared;
    }
    group_footprints(s);
    return s;
}

std::int32_t surface_draw_slot(TileWork& work, const Frame& frame, std::uint32_t draw) {
    for (const auto& [d, slot] : work.material_of_draw) {
        if (d == draw) return slot;
    }
    const auto slot = std::int32_t(work.surface_draws.size());
    work.surface_draws.push_back(surface_draw(frame.draws[draw], frame.plan->brdf));
    work.material_of_draw.emplace_back(draw, slot);
    return slot;
}

/// A triangle of the surface path: its positions and (unflipped: the normal map works on
/// the front's frame) normals, and its uv sets and tangents; its weight planes come after.
std::int32_t add_surface_triangle(TileWork& work, const Frame& frame, std::int32_t owner) {
    const TriangleRecord& t = frame.triangles[std::size_t(owner)];
    const Draw& d = frame.draws[t.draw];
    glm::vec3 world[3], normal[3];
    glm::vec2 uv[2][3] = {};
    glm::vec4 tangent[3] = {};
    for (int i = 0; i < 3; ++i) {
        const std::uint32_t v = t.vertices[std::size_t(i)];
        world[i] = frame.varyings[v].world;
        normal[i] = frame.varyings[v].normal;
        if (d.mapped) {
            const MapVaryings& m = frame.maps[v];
            uv[0][i] = m.uv[0], uv[1][i] = m.uv[1], tangent[i] = m.tangent;
        } else {
            uv[0][i] = frame.varyings[v].uv;
        }
    }
    const std::int32_t slot = surface_draw_slot(work, frame, t.draw);
    work.triangles.push(world, normal, 0);
    return work.surface_triangles.push(uv, tangent, !t.front_facing && d.two_sided, slot);
}

/// A triangle of a frame shaded flat throughout: its face's colour (GL's provoking vertex,
/// or the face lit at its centroid), back or front.
std::int32_t add_flat_triangle(TileWork& work, const Frame& frame, std::int32_t owner) {
    const TriangleRecord& t = frame.triangles[std::size_t(owner)];
    const bool back = !t.front_facing && frame.draws[t.draw].two_sided;
    const LitColour& f =
        frame.plan->flat_source == FlatSource::provoking ? frame.lit_colours[t.face] : frame.face_colours[t.face];
    return work.colour_triangles.push_flat(back ? f.back : f.front);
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

/// How the samples' colours are made: lit at a surface point of constant material,
/// interpolated from the vertices' or faces' lighting (Gouraud, or flat beside it), each
/// its flat triangle's (a frame flat throughout), or lit at a surface point whose
/// material (and normal) the maps give.
enum class TilePath { lit, vertex_lit, flat, surface };

/// The lit path's table: each of the tile's triangles' corners (their world positions and
/// normals, negated where a two-sided triangle shows its back) and material, the rows sized
/// once and written by index, the material looked up when the draw changes.
void add_lit_triangles(TileWork& work, const Frame& frame) {
    SimdTriangles& table = work.triangles;
    const std::size_t n = work.seen.size();
    table.set_count(n);
    float* world[3][3];
    float* normal[3][3];
    for (int k = 0; k < 3; ++k) {
        for (int j = 0; j < 3; ++j) world[k][j] = table.world[k][j].data(), normal[k][j] = table.normal[k][j].data();
    }
    std::int32_t* const material = table.material.data();
    std::uint32_t draw = UINT32_MAX;
    std::int32_t slot = 0;
    bool two_sided = false;
    for (std::size_t i = 0; i < n; ++i) {
        const TriangleRecord& t = frame.triangles[std::size_t(work.seen[i])];
        if (t.draw != draw) {
            draw = t.draw;
            slot = material_slot(work, frame, draw);
            two_sided = frame.draws[draw].two_sided;
        }
        const bool flip = !t.front_facing && two_sided;
        for (int k = 0; k < 3; ++k) {
            const Varyings& v = frame.varyings[t.vertices[std::size_t(k)]];
            for (int j = 0; j < 3; ++j)
                world[k][j][i] = v.world[j], normal[k][j][i] = flip ? -v.normal[j] : v.normal[j];
        }
        material[i] = slot;
    }
}

/// The tile's table of triangles, in the slots number_samples gave them (the order the
/// samples first see them), all of the tile's in one loop, then their weight planes.
template <TilePath Path>
void add_seen_triangles(TileWork& work, const Frame& frame, const TileVisibility& tile) {
    if constexpr (Path == TilePath::lit) {
        add_lit_triangles(work, frame);
        add_planes(work, frame, tile, work.triangles.a, work.triangles.b, work.triangles.c);
        return;
    }
    for (std::size_t slot = 0; slot < work.seen.size(); ++slot) {
        const std::int32_t owner = work.seen[slot];
        [[maybe_unused]] const std::int32_t added = Path == TilePath::vertex_lit
                                                        ? add_vertex_lit_triangle(work, frame, owner)
                                                    : Path == TilePath::flat ? add_flat_triangle(work, frame, owner)
                                                                             : add_surface_triangle(work, frame, owner);
        assert(added == std::int32_t(slot));
    }
    if constexpr (Path == TilePath::vertex_lit) {
        add_planes(work, frame, tile, work.colour_triangles.a, work.colour_triangles.b, work.colour_triangles.c);
    } else if constexpr (Path != TilePath::flat) {
        add_planes(work, frame, tile, work.triangles.a, work.triangles.b, work.triangles.c);
    }
}

template <TilePath Path>
TileTimes shade_tile_simd(const Frame& frame, const TileVisibility& tile, Image& image, AovImages*) {
    const RenderPlan& plan = *frame.plan;
    thread_local TileWork work;
    constexpr bool VertexLit = Path == TilePath::vertex_lit || Path == TilePath::flat;
    work.triangles.clear();
    work.colour_triangles.clear();
    work.materials.clear();
    work.material_of_draw.clear();
    work.surface_triangles.clear();
    work.surface_draws.clear();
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
    // Plain pointers: `work` is thread_local, and through it every store would
    // re-read the thread's base.
    float* const xs = samples.x.data();
    float* const ys = samples.y.data();
    std::int32_t* const slots = samples.triangle.data();
    std::int32_t* const pixels = work.pixel_of.data();
    if (tile.samples > 1) work.entries.prepare(tile.samples, offset_x, offset_y);
    for (int dy = 0; dy < height; ++dy) {
        const std::int32_t* row = tile.owner + std::size_t(dy * tile_size * tile.samples);
        const std::size_t first = count;
        if (tile.samples == 1) {  // compacted in SIMD lanes; pixel_of is not needed (pixels are written in row order)
            count += collect_visible(row, width, float(dy) + 0.5f, xs + count, ys + count, slots + count);
        } else {  // compacted in SIMD lanes too, pixel by pixel
            count += collect_visible_samples(row, std::size_t(width * tile.samples), work.entries, float(dy),
                                             dy * tile_size, xs + count, ys + count, slots + count, pixels + count);
        }
        number_samples(slots + first, count - first, work.slot_of_triangle.data(), work.seen);
    }
    add_seen_triangles<Path>(work, frame, tile);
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
        if constexpr (Path == TilePath::flat) {
            shade_flat_samples(samples, work.colour_triangles, plan.gl_compat, work.r.data(), work.g.data(),
                               work.b.data());
        } else if constexpr (VertexLit) {
            shade_vertex_lit_samples(samples, work.colour_triangles, plan.gl_compat, work.r.data(), work.g.data(),
                                     work.b.data());
        } else if constexpr (Path == TilePath::surface) {
            SurfaceNeeds needs;
            for (const SimdSurfaceDraw& d : work.surface_draws) {
                needs.tangents |= d.normal_mapped;
                for (const SimdLookup& l : d.lookups) needs.second_uv |= l.texcoord == 1;
            }
            surface_points(samples, work.triangles, work.surface_triangles, work.surface_draws, needs, plan.brdf,
                           work.points, work.point_materials);
            shade_points(work.points, work.point_materials, simd_lighting(plan), work.r.data(), work.g.data(),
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
                        plan.background, image);
    }
    return {std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - resolve_start).count()};
}

}  // namespace

bool simd_lights_vertices(const Frame& frame, bool aovs) {
    const std::optional<PixelKernel> kernel = simd_kernel(frame, aovs);
    return kernel && (kernel->shade == &shade_tile_simd<TilePath::vertex_lit> ||
                      kernel->shade == &shade_tile_simd<TilePath::flat>);
}

void light_vertices_simd(const RenderPlan& plan, const Draw& d, const Varyings* vertices, std::size_t count,
                         LitColour* out, const std::uint32_t* indices) {
    thread_local SimdPoints thread_points;
    thread_local SimdMaterials thread_materials;
    thread_local std::vector<float> thread_r, thread_g, thread_b;
    if (count == 0) return;
    // Plain references: each use of a thread_local goes through its wrapper otherwise.
    SimdPoints& points = thread_points;
    SimdMaterials& materials = thread_materials;
    std::vector<float>&r = thread_r, &g = thread_g, &b = thread_b;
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
        const std::size_t k = std::min(i, count - 1);  // the padding: copies of the last vertex
        const Varyings& v = vertices[indices ? indices[k] : k];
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
            out[indices ? indices[i] : i].*side =
                plan.gl_compat ? glm::max(c, glm::vec3(0.0f)) : c;  // the clamp's lower half
        }
    };
    store(&LitColour::front);
    if (!d.two_sided) {
        for (std::size_t i = 0; i < count; ++i) {  // never read: written, not left unset
            LitColour& o = out[indices ? indices[i] : i];
            o.back = o.front;
        }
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
    bool phong = false, vertex_lit = false, flat = false, gouraud = false, surface = false;
    for (const Draw& d : frame.draws) {
        if (d.texture || d.mapped) {
            if (!surface_lanes_shade(d)) return std::nullopt;
            surface = phong = true;
            continue;
        }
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
        if (flat && !gouraud) return PixelKernel{&shade_tile_simd<TilePath::flat>, "simd_flat", true};
        return PixelKernel{&shade_tile_simd<TilePath::vertex_lit>, flat ? "simd_vertex_lit" : "simd_gouraud", true};
    }
    const std::string environment = plan.environment ? "_env" : "";
    const auto shade = surface ? &shade_tile_simd<TilePath::surface> : &shade_tile_simd<TilePath::lit>;
    const std::string maps = surface ? "maps_" : "";
    if (plan.brdf == Brdf::gltf) return PixelKernel{shade, "simd_" + maps + "gltf" + environment, true};
    return PixelKernel{
        shade, "simd_" + maps + "phong_" + kernel_lighting_name(plan.specular, plan.params.local_viewer) + environment,
        true};
}

}  // namespace shade
