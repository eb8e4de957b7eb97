#include "core/render/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/lighting/shading.h"
#include "core/render/frame.h"
#include "core/render/raster.h"
#include "core/render/renderer.h"
#include "core/render/shading_simd.h"
#include "core/render/vertex_simd.h"
#include "core/render/visibility.h"
#include "core/util/denormals.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace shade {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

}  // namespace

SurfaceMaterial<float> Renderer::surface_material(const Material& m, const glm::vec3& modulate) {
    SurfaceMaterial<float> s;
    s.ambient = m.ambient * modulate;
    s.diffuse = m.diffuse * modulate;
    s.specular = m.specular;
    s.emission = m.emission;
    s.shininess = m.shininess;
    return s;
}

SurfaceMaterial<float> Renderer::unit_material(const Material& m) {
    SurfaceMaterial<float> s;
    s.ambient = s.diffuse = s.specular = glm::vec3(1.0f);
    s.shininess = m.shininess;
    return s;
}

LightingTerms<float> Renderer::gl_vertex_colour(const LightingTerms<float>& lit) {
    LightingTerms<float> out;
    out.diffuse = glm::clamp(lit.sum(), 0.0f, 1.0f);
    return out;
}

Renderer::Renderer(const Scene& scene, const RenderPlan& plan) : scene_(scene), plan_(plan) {
    frame_.plan = &plan;
    clip_from_world_ = plan.view.clip_from_world;
    frame_.world_from_clip = glm::inverse(clip_from_world_);
    planes_ = make_clip_planes(plan.width, plan.height);
    // Where the pattern's samples lie in a pixel: triangles are bounded by them.
    sample_extent_ = {subpixel_one, -1, subpixel_one, -1};
    for (const glm::i64vec2& o : sample_pattern(plan.samples)) {
        sample_extent_.x_lo = std::min(sample_extent_.x_lo, std::int32_t(o.x)),
        sample_extent_.x_hi = std::max(sample_extent_.x_hi, std::int32_t(o.x));
        sample_extent_.y_lo = std::min(sample_extent_.y_lo, std::int32_t(o.y)),
        sample_extent_.y_hi = std::max(sample_extent_.y_hi, std::int32_t(o.y));
    }
}

RenderResult Renderer::run() {
    const auto start = Clock::now();
    RenderResult result;
    result.beauty = Image(plan_.width, plan_.height, Image::Unwritten{});  // each tile writes its background

    auto t = Clock::now();
    make_draws();
    simd_vertex_lighting_ = simd_lights_vertices(frame_, plan_.aovs);
    blending_ = std::any_of(frame_.draws.begin(), frame_.draws.end(),
                            [](const Draw& d) { return d.material.alpha_mode == AlphaMode::blend; });
    deferred_attributes_ = defers_attributes();
    if (vertex_lit_ && simd_vertex_lighting_) {
        frame_.lit_colours.reserve(vertex_room_);
        frame_.lit_colours.resize(frame_.varyings.size());  // 24 bytes a vertex, left unwritten here
    } else if (vertex_lit_) {
        frame_.lights.reserve(vertex_room_);
        frame_.lights.resize(frame_.varyings.size());
    }
    if (deferred_attributes_) used_vertices_.assign(frame_.varyings.size(), 0);
    for (std::uint32_t di = 0; di < frame_.draws.size(); ++di) {
        const auto n = std::uint32_t(frame_.draws[di].primitive->positions.size());
        for (std::uint32_t b = 0; b < n; b += vertex_chunk)
            vertex_spans_.push_back({di, b, std::min(n, b + vertex_chunk)});
    }
    transform_vertices();
    result.stats.vertex_ms = ms_since(t);

    t = Clock::now();
    compute_draw_depths();
    setup_triangles(result.stats);
    result.stats.setup_ms = ms_since(t);
    if (deferred_attributes_) {
        t = Clock::now();
        attribute_used_vertices();
        result.stats.vertex_ms += ms_since(t);  // the vertex stage's second half, for the vertices set-up kept
    }
    t = Clock::now();
    const TileBins bins = bin_triangles(frame_.triangles, plan_.width, plan_.height, plan_.threads);
    result.stats.binning_ms = ms_since(t);

    has_transparency_ = first_transparent_ < frame_.triangles.size();
    const PixelKernel kernel = select_kernel(frame_, plan_.aovs);
    if (plan_.aovs) result.aovs = std::make_shared<AovImages>(plan_.width, plan_.height);
    result.stats.kernel = kernel.name;
    if (kernel.name.rfind("simd_", 0) == 0) result.stats.simd_target = simd_target();
    rasterise_and_shade(bins, kernel, result);
    result.stats.total_ms = ms_since(start);
    return result;
}

void Renderer::make_draws() {
    // The vertex arrays hold every draw's vertices and, past them, room for the ones a
    // few thousand clipped triangles add (set-up appends them; more and it reallocates):
    // reserved once, so that neither the next draw nor a frame clipping at the near plane
    // copies them. Capacity is never written, so it costs no pages; an eighth more room
    // (for any clipping) moved the next frame's image onto fresh pages in some processes
    // (its resolve 0.8 -> 41 ms in 3 of 36 runs of shade_bench --frame 708 1).
    std::size_t vertices = 0;
    scene_.for_each_draw([&](const Instance&, const Primitive& prim) { vertices += prim.positions.size(); });
    vertex_room_ = vertices + 8192;
    frame_.varyings.reserve(vertex_room_), frame_.screen.reserve(vertex_room_), outcodes_.reserve(vertex_room_);
    scene_.for_each_draw([&](const Instance& inst, const Primitive& prim) {
        Draw d;
        d.primitive = &prim;
        d.material = d.primitive->material >= 0 ? scene_.materials[std::size_t(d.primitive->material)] : Material{};
        d.mode = d.material.shading.value_or(plan_.shading);
        if (plan_.gl_compat) d.material.shininess = std::min(d.material.shininess, gl_max_exponent);
        const auto& base_uv = d.material.base_color_texcoord == 1 ? d.primitive->texcoords1 : d.primitive->texcoords;
        if (d.material.base_color_texture >= 0 && !base_uv.empty()) {
            d.texture = &scene_.textures[std::size_t(d.material.base_color_texture)];
        }
        // gl_compat: fixed-function GL has the base texture only (the plan warns).
        if (!plan_.gl_compat && d.material.needs_maps()) set_maps(d);
        d.two_sided = lit_two_sided(plan_.two_sided, d.material.double_sided);
        d.world_from_object = inst.world_from_object;
        const glm::mat3 m3(inst.world_from_object);
        d.mirrored = glm::determinant(m3) < 0.0f;
        d.normal_matrix = glm::transpose(glm::inverse(m3));
        d.first_vertex = std::uint32_t(frame_.varyings.size());
        frame_.varyings.resize(frame_.varyings.size() + d.primitive->positions.size());
        frame_.screen.resize(frame_.varyings.size());
        outcodes_.resize(frame_.varyings.size());
        vertex_lit_ |= lit_per_vertex(d);
        frame_.draws.push_back(d);
    });
    if (mapped_) frame_.maps.reserve(vertex_room_), frame_.maps.resize(frame_.varyings.size());
}

void Renderer::set_maps(Draw& d) {
    const GltfMaterialInputs& in = *d.material.gltf;
    for (int s = 0; s < map_slot_count; ++s) {
        const TextureSlot& slot = in.maps[std::size_t(s)];
        const auto& uv = slot.texcoord == 1 ? d.primitive->texcoords1 : d.primitive->texcoords;
        if (slot.used() && !uv.empty()) d.maps[std::size_t(s)] = &scene_.textures[std::size_t(slot.texture)];
    }
    d.mapped = true;
    d.normal_mapped =
        d.maps[std::size_t(MapSlot::normal)] && d.mode == ShadingMode::phong && !d.primitive->tangents.empty();
    mapped_ = true;
}

LightingTerms<float> Renderer::light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const {
    if (plan_.environment) {
        return evaluate_lighting(p, n, m, plan_.lights_f, plan_.params,
                                 DynamicLighting{plan_.params.specular, plan_.params.local_viewer},
                                 plan_.environment->irradiance_over_pi(n));
    }
    return evaluate_lighting(p, n, m, plan_.lights_f, plan_.params);
}

LightingTerms<float> Renderer::vertex_light(const glm::vec3& p, const glm::vec3& n,
                                            const SurfaceMaterial<float>& m) const {
    const LightingTerms<float> lit = light(p, n, m);
    return plan_.gl_compat ? gl_vertex_colour(lit) : lit;
}

void Renderer::compute_draw_depths() {
    draw_depth_.assign(frame_.draws.size(), 0.0f);
    // Only the object sort of BLEND triangles reads them (and only without blending
    // are the varyings deferred).
    if (!blending_ || plan_.transparency_sort != TransparencySort::object) return;
    for (std::size_t di = 0; di < frame_.draws.size(); ++di) {
        const Draw& d = frame_.draws[di];
        Bounds b;
        for (std::size_t i = 0; i < d.primitive->positions.size(); ++i)
            b.extend(frame_.varyings[d.first_vertex + i].world);
        draw_depth_[di] = b.empty() ? 0.0f : glm::dot(b.center() - plan_.view.eye, plan_.view.forward);
    }
}

void Renderer::order_transparent_last() {
    if (!blending_) {
        first_transparent_ = std::uint32_t(frame_.triangles.size());
        return;  // all opaque: submission order stands
    }
    std::vector<std::uint32_t> order(frame_.triangles.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    auto transparent = [&](std::uint32_t i) {
        return frame_.draws[frame_.triangles[i].draw].material.alpha_mode == AlphaMode::blend;
    };
    const auto split =
        std::stable_partition(order.begin(), order.end(), [&](std::uint32_t i) { return !transparent(i); });
    first_transparent_ = std::uint32_t(split - order.begin());
    if (plan_.transparency_sort == TransparencySort::object || plan_.transparency_sort == TransparencySort::triangle) {
        std::stable_sort(split, order.end(),
                         [&](std::uint32_t a, std::uint32_t b) { return sort_keys_[a] > sort_keys_[b]; });
    }
    UninitializedVector<TriangleRecord> sorted;
    sorted.reserve(order.size());
    for (std::uint32_t i : order) sorted.push_back(frame_.triangles[i]);
    frame_.triangles.swap(sorted);
}

void Renderer::rasterise_and_shade(const TileBins& bins, const PixelKernel& kernel, RenderResult& result) {
    const std::size_t tile_count = bins.triangles.size();
    const int samples = plan_.samples;
    const std::vector<glm::i64vec2> offsets = sample_pattern(samples);
    std::vector<std::uint64_t> fragments(tile_count, 0), shaded(tile_count, 0);
    std::vector<double> raster_ms(tile_count, 0.0), shade_ms(tile_count, 0.0), resolve_ms(tile_count, 0.0);
    std::vector<NonFiniteCount> non_finite(tile_count);
    Image& image = result.beauty;
    if (plan_.progress) {
        plan_.progress->tiles_done = 0;
        plan_.progress->tiles_total = tile_count;
    }
    // Threads claim runs of consecutive tiles in row order, not single tiles: the
    // triangles a tile shares with its neighbour then stay in one core's cache
    // (single-tile claims alternated tiles between the cores, and shading took a
    // third more CPU time with two threads than with one). About eight runs per
    // thread, at most a row, keep the load balanced.
    const std::size_t run = std::clamp<std::size_t>(tile_count / (std::size_t(std::max(plan_.threads, 1)) * 8), 1,
                                                    std::size_t(bins.tiles_x));
    parallel_for((tile_count + run - 1) / run, plan_.threads, [&](std::size_t run_index) {
        for (std::size_t tile = run_index * run; tile < std::min(tile_count, (run_index + 1) * run); ++tile) {
            if (plan_.progress && plan_.progress->cancelled.load(std::memory_order_relaxed)) return;
            const int tx = int(tile % std::size_t(bins.tiles_x)), ty = int(tile / std::size_t(bins.tiles_x));
            TileVisibility vis;
            vis.x0 = tx * tile_size;
            vis.y0 = ty * tile_size;
            vis.x1 = std::min(vis.x0 + tile_size, plan_.width) - 1;
            vis.y1 = std::min(vis.y0 + tile_size, plan_.height) - 1;
            vis.samples = samples;
            vis.sample_offsets = offsets.data();
            thread_local TileBuffers buffers;
            auto t0 = Clock::now();
            if (!kernel.writes_every_pixel) {  // the kernel writes covered pixels only: the rest hold the background
                for (int y = vis.y0; y <= vis.y1; ++y)
                    std::fill_n(&image.at(vis.x0, y), vis.x1 - vis.x0 + 1, plan_.background);
            }
            const std::uint64_t covered = tile_visibility(frame_, {&bins.triangles[tile], first_transparent_},
                                                          has_transparency_, plan_.transparency_sort, vis, buffers);
            auto t1 = Clock::now();
            resolve_ms[tile] = kernel.shade(frame_, vis, image, result.aovs.get()).resolve_ms;
            // Nothing non-finite leaves the renderer unannounced: each tile is checked
            // while it is in cache (the depth AOV keeps +inf where no surface is seen).
            NonFiniteCount bad = replace_non_finite(image, vis.x0, vis.y0, vis.x1, vis.y1);
            if (AovImages* a = result.aovs.get()) {
                for (Image* aov : {&a->ambient, &a->diffuse, &a->specular, &a->emission, &a->fog})
                    bad += replace_non_finite(*aov, vis.x0, vis.y0, vis.x1, vis.y1);
                bad += replace_non_finite(a->normal, vis.x0, vis.y0, vis.x1, vis.y1, a->fog_factor.data());
            }
            non_finite[tile] = bad;
            std::uint64_t visible = 0;
            for (std::int32_t o : buffers.owner) visible += o >= 0;
            fragments[tile] = covered;
            shaded[tile] = visible;
            raster_ms[tile] = std::chrono::duration<double, std::milli>(t1 - t0).count();
            shade_ms[tile] = ms_since(t1);
            if (plan_.progress) ++plan_.progress->tiles_done;
        }
    });
    if (plan_.progress && plan_.progress->cancelled) throw RuntimeFailure("render", "cancelled");
    for (std::size_t i = 0; i < tile_count; ++i) {
        result.stats.fragments += fragments[i];
        result.stats.samples_shaded += shaded[i];
        result.stats.raster_ms += raster_ms[i];
        result.stats.shade_ms += shade_ms[i];
        result.stats.resolve_ms += resolve_ms[i];
        result.stats.non_finite += non_finite[i];
    }
}

std::uint64_t texture_memory(const Scene& scene, const RenderPlan& plan) {
    std::uint64_t bytes = 0;
    for (const Texture& t : scene.textures) bytes += t.memory_bytes();
    for (const Scene::PendingTexture& p : scene.pending_textures) {
        if (std::size_t(p.texture) < plan.textures_read.size() && plan.textures_read[std::size_t(p.texture)])
            bytes += decoded_texture_bytes(p);
    }
    return bytes;
}

std::uint64_t estimate_memory(const Scene& scene, const RenderPlan& plan) {
    const std::uint64_t pixels = std::uint64_t(plan.width) * std::uint64_t(plan.height);
    const std::uint64_t vertices = scene.instanced_vertex_count(), triangles = scene.instanced_triangle_count();
    std::uint64_t bytes = pixels * sizeof(glm::vec4);  // the framebuffer
    if (plan.aovs) bytes += pixels * (6 * sizeof(glm::vec4) + 3 * sizeof(float));
    bytes += vertices * (sizeof(Varyings) + sizeof(VertexLight) + sizeof(MapVaryings) + sizeof(ScreenVertex) + 1) * 3 /
             2;  // vertices (lit or not), and clipping's new ones
    bytes += triangles * (sizeof(TriangleRecord) + sizeof(Face) + 2 * sizeof(float) + 4 * sizeof(std::uint32_t));
    bytes += std::uint64_t(plan.threads) * tile_size * tile_size * std::uint64_t(plan.samples) *
             (sizeof(double) + sizeof(std::int32_t));
    bytes += pixels * (4 * sizeof(float) + 4 * sizeof(float) + 3 * sizeof(float));  // EXR and display conversions
    return bytes + texture_memory(scene, plan);
}

namespace {

/// environment.background: the environment seen through each pixel, under the render
/// (left clear there by the plan): colour += (1 − alpha) · L, alpha = 1.
void draw_environment_background(const RenderPlan& plan, Image& image) {
    const glm::dmat4 world_from_clip = glm::inverse(plan.view.clip_from_world);
    const glm::dvec3 eye(plan.view.eye);
    const int k = std::max(1, int(std::lround(std::sqrt(double(plan.samples)))));
    parallel_for(std::size_t(image.height), plan.threads, [&](std::size_t row) {
        const int y = int(row);
        for (int x = 0; x < image.width; ++x) {
            glm::vec4& pixel = image.at(x, y);
            if (pixel.a >= 1.0f) continue;
            // Over a k×k grid in the pixel, as the surfaces' samples resolve: a sharp
            // environment antialiased alike.
            glm::vec3 radiance(0.0f);
            for (int j = 0; j < k; ++j) {
                for (int i = 0; i < k; ++i) {
                    glm::dvec3 ray(plan.view.forward);
                    if (plan.view.projection == Projection::perspective) {
                        const glm::dvec2 ndc((x + (i + 0.5) / k) / image.width * 2.0 - 1.0,
                                             1.0 - (y + (j + 0.5) / k) / image.height * 2.0);
                        const glm::dvec4 near = world_from_clip * glm::dvec4(ndc, -1.0, 1.0);
                        ray = glm::normalize(glm::dvec3(near) / near.w - eye);
                    }
                    radiance += plan.environment->radiance(glm::vec3(ray));
                }
            }
            radiance /= float(k * k);
            pixel += glm::vec4((1.0f - pixel.a) * radiance, 1.0f - pixel.a);
        }
    });
}

}  // namespace

RenderResult render(const Scene& scene, const RenderPlan& plan) {
    try {
        RenderResult result = [&] {
            const DenormalsFlushed flushed(plan.precision == Precision::single);
            return Renderer(scene, plan).run();
        }();
        if (plan.environment && plan.environment_background) draw_environment_background(plan, result.beauty);
        return result;
    } catch (const std::bad_alloc&) {
        throw RuntimeFailure(
            "render", "out of memory rendering " + std::to_string(plan.width) + "×" + std::to_string(plan.height));
    }
}

}  // namespace shade
