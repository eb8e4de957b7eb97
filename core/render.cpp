#include "core/render.h"

#include <chrono>
#include <cmath>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/parallel.h"
#include "core/raster.h"
#include "core/shading.h"

namespace shade {
namespace {

using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

/// What one vertex carries to the pixels. Gouraud's lit colour is split into the
/// part a texture modulates (ambient + diffuse) and the part it does not
/// (emission + specular), as GL's separate specular colour does.
struct Varyings {
    glm::vec3 world{0.0f};
    glm::vec3 normal{0.0f};
    glm::vec2 uv{0.0f};
    glm::vec4 color{1.0f};
    glm::vec3 lit_modulated{0.0f}, lit_added{0.0f};    ///< Gouraud, front side
    glm::vec3 back_modulated{0.0f}, back_added{0.0f};  ///< Gouraud, back side (two-sided)
};

Varyings lerp(const Varyings& a, const Varyings& b, float t) {
    Varyings r;
    r.world = glm::mix(a.world, b.world, t);
    r.normal = glm::mix(a.normal, b.normal, t);
    r.uv = glm::mix(a.uv, b.uv, t);
    r.color = glm::mix(a.color, b.color, t);
    r.lit_modulated = glm::mix(a.lit_modulated, b.lit_modulated, t);
    r.lit_added = glm::mix(a.lit_added, b.lit_added, t);
    r.back_modulated = glm::mix(a.back_modulated, b.back_modulated, t);
    r.back_added = glm::mix(a.back_added, b.back_added, t);
    return r;
}

/// One primitive of one instance: what its pixels need to know.
struct Draw {
    const Primitive* primitive = nullptr;
    Material material;
    const Texture* texture = nullptr;
    bool two_sided = false;  ///< back faces lit with the negated normal
    bool mirrored = false;   ///< negative determinant: the winding flips
    glm::mat4 world_from_object{1.0f};
    glm::mat3 normal_matrix{1.0f};
    std::uint32_t first_vertex = 0;
};

/// Flat shading's per-triangle values.
struct Face {
    glm::vec3 normal{0.0f};
    glm::vec3 lit_modulated{0.0f}, lit_added{0.0f};
    glm::vec3 back_modulated{0.0f}, back_added{0.0f};
    glm::vec4 color{1.0f};
};

SurfaceMaterial<float> surface_material(const Material& m, const glm::vec3& modulate) {
    SurfaceMaterial<float> s;
    s.ambient = m.ambient * modulate;
    s.diffuse = m.diffuse * modulate;
    s.specular = m.specular;
    s.emission = m.emission;
    s.shininess = m.shininess;
    return s;
}

glm::vec3 safe_normalize(const glm::vec3& v) {
    const float len = glm::length(v);
    return len > 0.0f && std::isfinite(len) ? v / len : glm::vec3(0.0f);
}

class Renderer {
public:
    Renderer(const Scene& scene, const RenderPlan& plan) : scene_(scene), plan_(plan) {}

    RenderResult run() {
        const auto start = Clock::now();
        RenderResult result;
        result.stats.kernel = std::string("generic/") + to_string(plan_.shading);
        result.beauty = Image(plan_.width, plan_.height, plan_.background);

        auto t = Clock::now();
        make_draws();
        transform_vertices();
        result.stats.vertex_ms = ms_since(t);

        t = Clock::now();
        setup_triangles(result.stats);
        const TileBins bins = bin_triangles(triangles_, plan_.width, plan_.height);
        result.stats.setup_ms = ms_since(t);

        t = Clock::now();
        rasterise_and_shade(bins, result);
        result.stats.total_ms = ms_since(start);
        return result;
    }

private:
    void make_draws() {
        for (const Instance& inst : scene_.instances) {
            for (int p : scene_.meshes[std::size_t(inst.mesh)].primitives) {
                Draw d;
                d.primitive = &scene_.primitives[std::size_t(p)];
                d.material = d.primitive->material >= 0 ? scene_.materials[std::size_t(d.primitive->material)] : Material{};
                if (d.material.base_color_texture >= 0 && !d.primitive->texcoords.empty()) {
                    d.texture = &scene_.textures[std::size_t(d.material.base_color_texture)];
                }
                // glTF: double-sided materials are not culled and are lit on both sides.
                d.two_sided = plan_.two_sided || d.material.double_sided;
                d.world_from_object = inst.world_from_object;
                const glm::mat3 m3(inst.world_from_object);
                d.mirrored = glm::determinant(m3) < 0.0f;
                d.normal_matrix = glm::transpose(glm::inverse(m3));
                d.first_vertex = std::uint32_t(varyings_.size());
                varyings_.resize(varyings_.size() + d.primitive->positions.size());
                clip_.resize(varyings_.size());
                draws_.push_back(d);
            }
        }
    }

    LightingTerms<float> light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const {
        return evaluate_lighting(p, n, m, plan_.prepared_lights.data(), plan_.prepared_lights.size(), plan_.params);
    }

    void transform_vertices() {
        const bool gouraud = plan_.shading == ShadingMode::gouraud;
        parallel_for(draws_.size(), plan_.threads, [&](std::size_t di) {
            const Draw& d = draws_[di];
            const Primitive& prim = *d.primitive;
            for (std::size_t i = 0; i < prim.positions.size(); ++i) {
                Varyings& v = varyings_[d.first_vertex + i];
                const glm::vec4 world = d.world_from_object * glm::vec4(prim.positions[i], 1.0f);
                v.world = glm::vec3(world);
                v.normal = safe_normalize(d.normal_matrix * prim.normals[i]);
                if (!prim.texcoords.empty()) v.uv = prim.texcoords[i];
                if (!prim.colors.empty()) v.color = prim.colors[i];
                clip_[d.first_vertex + i] = plan_.view.clip_from_world * world;
                if (gouraud) {
                    const SurfaceMaterial<float> m = surface_material(d.material, glm::vec3(v.color));
                    const LightingTerms<float> front = light(v.world, v.normal, m);
                    v.lit_modulated = front.ambient + front.diffuse;
                    v.lit_added = front.emission + front.specular;
                    if (d.two_sided) {
                        const LightingTerms<float> back = light(v.world, -v.normal, m);
                        v.back_modulated = back.ambient + back.diffuse;
                        v.back_added = back.emission + back.specular;
                    }
                }
            }
        });
    }

    Face make_face(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& c) const {
        Face f;
        f.normal = safe_normalize(glm::cross(b.world - a.world, c.world - a.world));
        if (d.mirrored) f.normal = -f.normal;
        f.color = (a.color + b.color + c.color) / 3.0f;
        const glm::vec3 centroid = (a.world + b.world + c.world) / 3.0f;
        const SurfaceMaterial<float> m = surface_material(d.material, glm::vec3(f.color));
        const LightingTerms<float> front = light(centroid, f.normal, m);
        f.lit_modulated = front.ambient + front.diffuse;
        f.lit_added = front.emission + front.specular;
        if (d.two_sided) {
            const LightingTerms<float> back = light(centroid, -f.normal, m);
            f.back_modulated = back.ambient + back.diffuse;
            f.back_added = back.emission + back.specular;
        }
        return f;
    }

    void setup_triangles(RenderStats& stats) {
        const ClipPlanes planes = make_clip_planes(plan_.width, plan_.height);
        const bool flat = plan_.shading == ShadingMode::flat;
        for (std::uint32_t di = 0; di < draws_.size(); ++di) {
            const Draw& d = draws_[di];
            const Primitive& prim = *d.primitive;
            const CullMode cull = d.material.double_sided ? CullMode::none : CullMode::back;
            for (std::size_t t = 0; t + 2 < prim.indices.size(); t += 3) {
                ++stats.triangles_in;
                std::uint32_t i0 = d.first_vertex + prim.indices[t];
                std::uint32_t i1 = d.first_vertex + prim.indices[t + 1];
                std::uint32_t i2 = d.first_vertex + prim.indices[t + 2];
                if (d.mirrored) std::swap(i1, i2);  // a mirroring transform flips the winding
                const std::uint32_t face = std::uint32_t(faces_.size());
                if (flat) faces_.push_back(make_face(d, varyings_[i0], varyings_[i1], varyings_[i2]));
                const std::array<ClipVertex, 3> tri{ClipVertex{clip_[i0], i0}, ClipVertex{clip_[i1], i1}, ClipVertex{clip_[i2], i2}};
                const bool inside = all_inside(tri, planes);
                std::vector<ClipVertex> poly;
                if (inside) {
                    poly.assign(tri.begin(), tri.end());
                } else {
                    ++stats.triangles_clipped;
                    poly = clip_triangle(tri, planes, [&](const ClipVertex& a, const ClipVertex& b, float s) {
                        varyings_.push_back(lerp(varyings_[a.attributes], varyings_[b.attributes], s));
                        return ClipVertex{glm::mix(a.clip, b.clip, s), std::uint32_t(varyings_.size() - 1)};
                    });
                }
                bool drawn = false;
                for (std::size_t k = 1; k + 1 < poly.size(); ++k) {  // fan of the clipped polygon
                    ScreenTriangle st;
                    if (setup_triangle(poly[0], poly[k], poly[k + 1], plan_.width, plan_.height, cull, di, face, st)) {
                        triangles_.push_back(st);
                        drawn = true;
                    }
                }
                if (!drawn) ++stats.triangles_culled;
            }
        }
        stats.triangles_rasterised = triangles_.size();
    }

    static bool all_inside(const std::array<ClipVertex, 3>& tri, const ClipPlanes& planes) {
        for (int p = 0; p < planes.count; ++p) {
            for (const ClipVertex& v : tri) {
                if (glm::dot(planes.planes[std::size_t(p)], v.clip) < 0.0f) return false;
            }
        }
        return true;
    }

    template <typename T>
    static T interpolate(const glm::vec3& w, const T& a, const T& b, const T& c) {
        return w.x * a + w.y * b + w.z * c;
    }

    glm::vec4 shade_pixel(const ScreenTriangle& t, int x, int y) const {
        const Draw& d = draws_[t.draw];
        const Varyings& a = varyings_[t.attributes[0]];
        const Varyings& b = varyings_[t.attributes[1]];
        const Varyings& c = varyings_[t.attributes[2]];
        const double px = x + 0.5, py = y + 0.5;
        const glm::vec3 w = perspective_weights(t, screen_weights(t, px, py));
        const bool back = !t.front_facing && d.two_sided;

        const glm::vec4 vertex_colour = interpolate(w, a.color, b.color, c.color);
        glm::vec4 texel(1.0f);
        if (d.texture) {
            const glm::vec2 uv = interpolate(w, a.uv, b.uv, c.uv);
            // The uv one pixel right and one down, on the triangle's plane, give the
            // screen-space derivatives that choose the mip level.
            const glm::vec3 wx = perspective_weights(t, screen_weights(t, px + 1.0, py));
            const glm::vec3 wy = perspective_weights(t, screen_weights(t, px, py + 1.0));
            const glm::vec2 uv_x = interpolate(wx, a.uv, b.uv, c.uv);
            const glm::vec2 uv_y = interpolate(wy, a.uv, b.uv, c.uv);
            texel = d.texture->sample(uv, uv_x - uv, uv_y - uv);
        }

        // Vertex colours are already inside the per-vertex and per-face lighting;
        // there only the texture is left to modulate ambient + diffuse.
        glm::vec3 colour;
        switch (plan_.shading) {
            case ShadingMode::gouraud: {
                const glm::vec3 mod = back ? interpolate(w, a.back_modulated, b.back_modulated, c.back_modulated)
                                           : interpolate(w, a.lit_modulated, b.lit_modulated, c.lit_modulated);
                const glm::vec3 add = back ? interpolate(w, a.back_added, b.back_added, c.back_added)
                                           : interpolate(w, a.lit_added, b.lit_added, c.lit_added);
                colour = mod * glm::vec3(texel) + add;
                break;
            }
            case ShadingMode::flat: {
                const Face& f = faces_[t.face];
                colour = (back ? f.back_modulated : f.lit_modulated) * glm::vec3(texel) + (back ? f.back_added : f.lit_added);
                break;
            }
            case ShadingMode::phong:
            default: {
                const glm::vec3 p = interpolate(w, a.world, b.world, c.world);
                glm::vec3 n = safe_normalize(interpolate(w, a.normal, b.normal, c.normal));
                if (back) n = -n;
                const SurfaceMaterial<float> m = surface_material(d.material, glm::vec3(vertex_colour * texel));
                colour = light(p, n, m).sum();
                break;
            }
        }
        return glm::vec4(colour, 1.0f);
    }

    void rasterise_and_shade(const TileBins& bins, RenderResult& result) {
        const std::size_t tile_count = bins.triangles.size();
        std::vector<std::uint64_t> fragments(tile_count, 0), shaded(tile_count, 0);
        std::vector<double> raster_ms(tile_count, 0.0), shade_ms(tile_count, 0.0);
        Image& image = result.beauty;
        parallel_for(tile_count, plan_.threads, [&](std::size_t tile) {
            const int tx = int(tile % std::size_t(bins.tiles_x)), ty = int(tile / std::size_t(bins.tiles_x));
            const int x0 = tx * tile_size, y0 = ty * tile_size;
            const int x1 = std::min(x0 + tile_size, plan_.width) - 1, y1 = std::min(y0 + tile_size, plan_.height) - 1;
            auto t0 = Clock::now();
            float depth[tile_size * tile_size];
            std::int32_t owner[tile_size * tile_size];
            std::fill(std::begin(depth), std::end(depth), std::numeric_limits<float>::infinity());
            std::fill(std::begin(owner), std::end(owner), -1);
            std::uint64_t covered = 0;
            for (std::uint32_t ti : bins.triangles[tile]) {
                const ScreenTriangle& t = triangles_[ti];
                cover_tile(t, x0, y0, x1, y1, [&](int x, int y) {
                    ++covered;
                    const float z = window_depth(t, screen_weights(t, x + 0.5, y + 0.5));
                    const int k = (y - y0) * tile_size + (x - x0);
                    if (z < depth[k]) {  // strict: the first triangle at a depth keeps the pixel
                        depth[k] = z;
                        owner[k] = std::int32_t(ti);
                    }
                });
            }
            auto t1 = Clock::now();
            std::uint64_t count = 0;
            for (int y = y0; y <= y1; ++y) {
                for (int x = x0; x <= x1; ++x) {
                    const std::int32_t o = owner[(y - y0) * tile_size + (x - x0)];
                    if (o < 0) continue;
                    image.at(x, y) = shade_pixel(triangles_[std::size_t(o)], x, y);
                    ++count;
                }
            }
            fragments[tile] = covered;
            shaded[tile] = count;
            raster_ms[tile] = std::chrono::duration<double, std::milli>(t1 - t0).count();
            shade_ms[tile] = ms_since(t1);
        });
        for (std::size_t i = 0; i < tile_count; ++i) {
            result.stats.fragments += fragments[i];
            result.stats.pixels_shaded += shaded[i];
            result.stats.raster_ms += raster_ms[i];
            result.stats.shade_ms += shade_ms[i];
        }
    }

    const Scene& scene_;
    const RenderPlan& plan_;
    std::vector<Draw> draws_;
    std::vector<Varyings> varyings_;
    std::vector<glm::vec4> clip_;
    std::vector<Face> faces_;
    std::vector<ScreenTriangle> triangles_;
};

}  // namespace

RenderResult render(const Scene& scene, const RenderPlan& plan) {
    try {
        return Renderer(scene, plan).run();
    } catch (const std::bad_alloc&) {
        throw RuntimeFailure("render", "out of memory rendering " + std::to_string(plan.width) + "×" +
                                           std::to_string(plan.height));
    }
}

nlohmann::json stats_json(const RenderPlan& plan, const RenderStats& s) {
    nlohmann::json lights = nlohmann::json::array();
    for (const Light& l : plan.lights) lights.push_back({{"name", l.name}, {"type", to_string(l.type)}});
    return {
        {"image", {{"width", plan.width}, {"height", plan.height}}},
        {"camera", plan.view.source},
        {"shading", to_string(plan.shading)},
        {"specular", to_string(plan.params.specular)},
        {"lights", lights},
        {"light_source", plan.light_source},
        {"features", features_json(plan.features)},
        {"kernel", s.kernel},
        {"threads", plan.threads},
        {"triangles", {{"in", s.triangles_in}, {"culled", s.triangles_culled}, {"clipped", s.triangles_clipped},
                       {"rasterised", s.triangles_rasterised}}},
        {"fragments", s.fragments},
        {"pixels_shaded", s.pixels_shaded},
        // raster and shade are summed over threads (CPU time); total is wall time.
        {"time_ms", {{"vertex", s.vertex_ms}, {"setup_and_binning", s.setup_ms}, {"raster_cpu", s.raster_ms},
                     {"shade_cpu", s.shade_ms}, {"total", s.total_ms}}},
    };
}

}  // namespace shade
