#include "core/render/render.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/lighting/shading.h"
#include "core/render/frame.h"
#include "core/render/raster.h"
#include "core/render/shading_simd.h"
#include "core/render/vertex_simd.h"
#include "core/render/visibility.h"
#include "core/util/denormals.h"
#include "core/util/error.h"
#include "core/util/parallel.h"

namespace shade {
namespace {

using Clock = std::chrono::steady_clock;

// Work items of the vertex stage and of triangle set-up: big enough to amortise
// claiming one, small enough that one large mesh keeps every thread busy.
constexpr std::uint32_t vertex_chunk = 16384;
constexpr std::size_t triangle_chunk = 16384;

double ms_since(Clock::time_point start) {
    return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

SurfaceMaterial<float> surface_material(const Material& m, const glm::vec3& modulate) {
    SurfaceMaterial<float> s;
    s.ambient = m.ambient * modulate;
    s.diffuse = m.diffuse * modulate;
    s.specular = m.specular;
    s.emission = m.emission;
    s.shininess = m.shininess;
    return s;
}

/// A mapped draw's vertices are lit with a unit material: each term is then the
/// lights' sum, which the pixel multiplies by the material the maps give there
/// (exact for every colour; the exponent is the material's factors').
SurfaceMaterial<float> unit_material(const Material& m) {
    SurfaceMaterial<float> s;
    s.ambient = s.diffuse = s.specular = glm::vec3(1.0f);
    s.shininess = m.shininess;
    return s;
}

/// Fixed-function GL's lit vertex colour: the terms summed and clamped to [0, 1]
/// (GL_CLAMP_VERTEX_COLOR) as one colour (GL_SINGLE_COLOR, the default), kept in the
/// diffuse slot so that the texture modulates all of it, as GL_MODULATE does.
LightingTerms<float> gl_vertex_colour(const LightingTerms<float>& lit) {
    LightingTerms<float> out;
    out.diffuse = glm::clamp(lit.sum(), 0.0f, 1.0f);
    return out;
}

class Renderer {
public:
    Renderer(const Scene& scene, const RenderPlan& plan) : scene_(scene), plan_(plan) {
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

    RenderResult run() {
        const auto start = Clock::now();
        RenderResult result;
        result.beauty = Image(plan_.width, plan_.height, Image::Unwritten{});  // each tile writes its background

        auto t = Clock::now();
        make_draws();
        simd_vertex_lighting_ = simd_lights_vertices(frame_, plan_.aovs);
        blending_ = std::any_of(frame_.draws.begin(), frame_.draws.end(),
                                [](const Draw& d) { return d.material.alpha_mode == AlphaMode::blend; });
        deferred_attributes_ = defers_attributes();
        if (vertex_lit_ && simd_vertex_lighting_)
            frame_.lit_colours.resize(frame_.varyings.size());  // 24 bytes a vertex, left unwritten here
        else if (vertex_lit_)
            frame_.lights.resize(frame_.varyings.size());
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

private:
    void make_draws() {
        scene_.for_each_draw([&](const Instance& inst, const Primitive& prim) {
            Draw d;
            d.primitive = &prim;
            d.material = d.primitive->material >= 0 ? scene_.materials[std::size_t(d.primitive->material)] : Material{};
            d.mode = d.material.shading.value_or(plan_.shading);
            if (plan_.gl_compat) d.material.shininess = std::min(d.material.shininess, gl_max_exponent);
            const auto& base_uv =
                d.material.base_color_texcoord == 1 ? d.primitive->texcoords1 : d.primitive->texcoords;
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
        if (mapped_) frame_.maps.resize(frame_.varyings.size());
    }

    /// The textures of a mapped draw's slots; a slot whose uv set the primitive lacks
    /// stays empty (the plan warns).
    void set_maps(Draw& d) {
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

    glm::dvec4 clip_position(const Varyings& v) const {
        return clip_from_world_ * glm::dvec4(glm::dvec3(v.world), 1.0);
    }

    /// Gouraud, and GL's flat shading (the provoking vertex's lighting), light vertices.
    bool lit_per_vertex(const Draw& d) const {
        return d.mode == ShadingMode::gouraud ||
               (d.mode == ShadingMode::flat && plan_.flat_source == FlatSource::provoking);
    }

    LightingTerms<float> light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const {
        if (plan_.environment) {
            return evaluate_lighting(p, n, m, plan_.lights_f, plan_.params,
                                     DynamicLighting{plan_.params.specular, plan_.params.local_viewer},
                                     plan_.environment->irradiance_over_pi(n));
        }
        return evaluate_lighting(p, n, m, plan_.lights_f, plan_.params);
    }
    /// The lighting of a vertex or face, as it is interpolated or held.
    LightingTerms<float> vertex_light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const {
        const LightingTerms<float> lit = light(p, n, m);
        return plan_.gl_compat ? gl_vertex_colour(lit) : lit;
    }

    /// Whether the vertex stage only projects, and each vertex set-up keeps gets its
    /// varyings (and maps, and lighting) after set-up: a closed mesh's back half, and what
    /// lies off screen or between pixel centres, is never written. Not when set-up reads
    /// more than a clipped triangle's vertices: blending's sort keys, flat faces (lit at
    /// their centroid, or by the scalar path from their provoking vertex).
    bool defers_attributes() const {
        if (blending_) return false;
        return std::none_of(frame_.draws.begin(), frame_.draws.end(), [&](const Draw& d) {
            return d.mode == ShadingMode::flat &&
                   !(plan_.flat_source == FlatSource::provoking && simd_vertex_lighting_);
        });
    }

    /// One draw's vertex computations, its inputs in locals: through the stores to the
    /// frame's arrays the compiler would otherwise re-read every one of them per vertex.
    /// The vertex stage, the pass after set-up and set-up's clipping all compute a
    /// vertex through these, so its values are the same whichever computes them.
    struct DrawVertices {
        const Renderer& r;
        const Draw& d;
        const Primitive& prim = *d.primitive;
        const glm::mat4 world_from_object = d.world_from_object;
        const glm::mat3 normal_matrix = d.normal_matrix;
        const glm::vec2* const uvs = base_uv().empty() ? nullptr : base_uv().data();
        const glm::vec4* const colours = prim.colors.empty() ? nullptr : prim.colors.data();
        // Flat and Gouraud fog per vertex and interpolate the factor; Phong shading
        // fogs per pixel.
        const bool vertex_fog = r.plan_.fog.mode != FogMode::none && d.mode != ShadingMode::phong;

        const std::vector<glm::vec2>& base_uv() const {
            return d.material.base_color_texcoord == 1 ? prim.texcoords1 : prim.texcoords;
        }
        glm::vec3 world(std::size_t i) const {
            return glm::vec3(world_from_object * glm::vec4(prim.positions[i], 1.0f));
        }
        /// Vertex i's varyings (i counted in the draw).
        Varyings varyings(std::size_t i) const {
            return varyings(i, world(i), safe_normalize(normal_matrix * prim.normals[i]));
        }
        /// The same with its world position and normal made already (world_normals).
        Varyings varyings(std::size_t i, const glm::vec3& world_position, const glm::vec3& normal) const {
            Varyings v;
            v.world = world_position;
            v.normal = normal;
            v.uv = uvs ? uvs[i] : glm::vec2(0.0f);
            v.color = colours ? colours[i] : glm::vec4(1.0f);
            v.fog = 1.0f;
            // gl_compat does as Mesa: it interpolates the fog coordinate instead, and the
            // pixel kernel computes the factor from it.
            if (vertex_fog) {
                const RenderPlan& plan = r.plan_;
                const glm::dvec3 eye(plan.view.eye), forward(plan.view.forward);
                v.fog = plan.gl_compat ? float(fog_coordinate(plan.fog, eye, forward, glm::dvec3(v.world)))
                                       : float(surface_fog_factor(plan.fog, eye, forward, glm::dvec3(v.world)));
            }
            return v;
        }
        MapVaryings maps(std::size_t i) const {
            MapVaryings m;
            if (!prim.texcoords.empty()) m.uv[0] = prim.texcoords[i];
            if (!prim.texcoords1.empty()) m.uv[1] = prim.texcoords1[i];
            if (d.normal_mapped) {
                // A mirroring transform flips the bitangent (b = w·n × t).
                const glm::vec4 t = prim.tangents[i];
                m.tangent =
                    glm::vec4(safe_normalize(glm::mat3(d.world_from_object) * glm::vec3(t)), (d.mirrored ? -t.w : t.w));
            }
            return m;
        }
        /// The scalar path's lighting of a vertex with these varyings.
        VertexLight light(const Varyings& v) const {
            const SurfaceMaterial<float> m =
                d.mapped ? unit_material(d.material) : surface_material(d.material, glm::vec3(v.color));
            VertexLight l;
            l.front = r.vertex_light(v.world, v.normal, m);
            if (d.two_sided) l.back = r.vertex_light(v.world, -v.normal, m);
            return l;
        }
        /// The SIMD path's lighting of a vertex with these varyings (its lanes' own).
        LitColour colour(const Varyings& v) const {
            LitColour lit;
            light_vertices_simd(r.plan_, d, &v, 1, &lit);
            return lit;
        }
        /// Vertex i's varyings, maps and scalar lighting, written to the frame.
        void write_attributes(std::size_t i, const Varyings& v, Frame& frame) const {
            const std::size_t k = d.first_vertex + i;
            frame.varyings[k] = v;
            if (d.mapped) frame.maps[k] = maps(i);
            if (r.lit_per_vertex(d) && !r.simd_vertex_lighting_) frame.lights[k] = light(v);
        }
    };

    /// The vertex stage: clip positions and outcodes, and each vertex inside the clip
    /// planes projected; and unless they are deferred (defers_attributes), the varyings,
    /// maps and scalar lighting.
    void transform_vertices() {
        // Spans of at most vertex_chunk vertices, so one big mesh uses every thread.
        parallel_for(vertex_spans_.size(), plan_.threads, [&](std::size_t si) {
            const VertexSpan& span = vertex_spans_[si];
            transform_block(frame_.draws[span.draw], span.begin, span.end);
        });
    }

    void transform_block(const Draw& d, std::uint32_t begin, std::uint32_t end) {
        if (!deferred_attributes_) {
            const DrawVertices vertices{*this, d};
            for (std::size_t i = begin; i < end; ++i) vertices.write_attributes(i, vertices.varyings(i), frame_);
        }
        // Projected once here, for every triangle that shares the vertex; set-up then
        // reads the outcode to accept, reject or clip a triangle (and recomputes
        // clip_position for the few it clips).
        ProjectionInputs in;
        in.positions = d.primitive->positions.data();
        in.world_from_object = d.world_from_object;
        in.clip_from_world = clip_from_world_;
        in.planes = planes_;
        in.width = plan_.width, in.height = plan_.height;
        project_vertices(in, begin, end, frame_.screen.data() + d.first_vertex, outcodes_.data() + d.first_vertex);
        if (!deferred_attributes_ && lit_per_vertex(d) && simd_vertex_lighting_) {
            const std::size_t first = d.first_vertex + begin;
            light_vertices_simd(plan_, d, &frame_.varyings[first], end - begin, &frame_.lit_colours[first]);
        }
    }

    /// The vertex stage's second half when it is deferred: the varyings (maps, lighting)
    /// of the vertices the kept triangles use (marked in used_vertices_ by set-up); then
    /// their SIMD lighting where the draw lights its vertices in lanes, each vertex in
    /// lanes of its own, so which others share its vector changes nothing.
    void attribute_used_vertices() {
        parallel_for(vertex_spans_.size(), plan_.threads, [&](std::size_t si) {
            const VertexSpan& span = vertex_spans_[si];
            const Draw& d = frame_.draws[span.draw];
            const DrawVertices vertices{*this, d};
            thread_local std::vector<std::uint32_t> thread_used;
            std::vector<std::uint32_t>& used = thread_used;
            used.clear();
            const std::uint8_t* const marks = used_vertices_.data() + d.first_vertex;
            for (std::uint32_t i = span.begin; i < span.end; ++i) {
                if (marks[i]) used.push_back(i);
            }
            // Positions and normals in SIMD lanes (bit for bit what varyings(i) makes).
            thread_local std::vector<glm::vec3> thread_world, thread_normal;
            std::vector<glm::vec3>&world = thread_world, &normal = thread_normal;
            world.resize(used.size()), normal.resize(used.size());
            world_normals(
                {d.primitive->positions.data(), d.primitive->normals.data(), d.world_from_object, d.normal_matrix},
                used.data(), used.size(), world.data(), normal.data());
            for (std::size_t k = 0; k < used.size(); ++k)
                vertices.write_attributes(used[k], vertices.varyings(used[k], world[k], normal[k]), frame_);
            if (lit_per_vertex(d) && simd_vertex_lighting_) {
                light_vertices_simd(plan_, d, &frame_.varyings[d.first_vertex], used.size(),
                                    &frame_.lit_colours[d.first_vertex], used.data());
            }
        });
    }

    /// Flat shading's colour of one source triangle: lit once at its centroid with
    /// its face normal, or (GL) the lighting of its provoking vertex, the last one.
    Face make_face(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& provoking,
                   const VertexLight* provoking_light) const {
        Face f;
        if (plan_.flat_source == FlatSource::provoking) {
            f.lit = provoking_light->front;
            f.lit_back = provoking_light->back;
            return f;
        }
        const Varyings centre = face_point(d, a, b, provoking);
        const SurfaceMaterial<float> m =
            d.mapped ? unit_material(d.material) : surface_material(d.material, glm::vec3(centre.color));
        f.lit = vertex_light(centre.world, centre.normal, m);
        if (d.two_sided) f.lit_back = vertex_light(centre.world, -centre.normal, m);
        return f;
    }

    /// Where a flat face is lit when it is lit at its centroid: the centroid, the face
    /// normal (a mirror's flipped) and the vertices' mean colour.
    static Varyings face_point(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& c) {
        Varyings p{};
        p.world = (a.world + b.world + c.world) / 3.0f;
        p.normal = safe_normalize(glm::cross(b.world - a.world, c.world - a.world));
        if (d.mirrored) p.normal = -p.normal;
        p.color = (a.color + b.color + c.color) / 3.0f;
        p.fog = 1.0f;
        return p;
    }

    /// What one span of a draw's source triangles sets up: its screen triangles and
    /// their sort keys, the vertices clipping made (numbered from `base`) and the
    /// flat faces (numbered from 0). Spans are set up in parallel and merged in
    /// order, so the frame is the same whatever the thread count.
    struct SetupSpan {
        std::uint32_t draw = 0;
        std::size_t begin = 0, end = 0;  ///< source triangles [begin, end)
        std::vector<TriangleRecord> triangles;
        std::vector<float> keys;
        std::vector<Varyings> clipped;
        std::vector<ScreenVertex> clipped_screen;  ///< each clipped vertex projected (when projectable)
        std::vector<VertexLight> clipped_lights;   ///< when the frame lights vertices
        std::vector<LitColour> clipped_colours;    ///< when it lights them in SIMD lanes
        std::vector<MapVaryings> clipped_maps;     ///< when the frame has mapped draws
        std::vector<Face> faces;
        std::vector<LitColour> face_colours;  ///< instead of faces under SIMD vertex lighting

        std::uint64_t in = 0, culled = 0, clip_count = 0;
    };

    /// A span's vertices: the frame's, and after them (from index `base`) the ones its
    /// clipping makes. Built per span and moved into it at the end: spans sit side by
    /// side in memory, and per-triangle writes to them from two threads would share
    /// cache lines.
    struct SpanVertices {
        const Frame& frame;
        const DrawVertices& source;  ///< the span's draw's, for its vertices' attributes when they are deferred
        bool deferred;               ///< the source vertices' attributes are made after set-up
        const UninitializedVector<std::uint8_t>& outcodes;
        std::uint32_t base;
        bool vertex_lit, mapped;
        std::vector<Varyings> clipped;
        std::vector<ScreenVertex> screen;
        std::vector<std::uint8_t> codes;  // 0, or outcode_unprojectable
        std::vector<VertexLight> lights;
        std::vector<MapVaryings> maps;
        std::vector<LitColour> colours;  // instead of lights when the frame has lit_colours

        // A source vertex's attributes, when they are deferred, are computed here for the
        // few set-up reads (the vertices of a clipped triangle), as the pass after set-up
        // computes them.
        std::uint32_t in_draw(std::uint32_t i) const { return i - source.d.first_vertex; }
        Varyings vertex(std::uint32_t i) const {
            if (i >= base) return clipped[i - base];
            return deferred ? source.varyings(in_draw(i)) : frame.varyings[i];
        }
        VertexLight light(std::uint32_t i) const {
            if (i >= base) return lights[i - base];
            return deferred ? source.light(vertex(i)) : frame.lights[i];
        }
        LitColour colour(std::uint32_t i) const {
            if (i >= base) return colours[i - base];
            return deferred ? source.colour(vertex(i)) : frame.lit_colours[i];
        }
        MapVaryings map(std::uint32_t i) const {
            if (i >= base) return maps[i - base];
            return deferred ? source.maps(in_draw(i)) : frame.maps[i];
        }
        const ScreenVertex* screen_of(std::uint32_t i) const { return i < base ? &frame.screen[i] : &screen[i - base]; }
        std::uint8_t code(std::uint32_t i) const { return i < base ? outcodes[i] : codes[i - base]; }

        /// The vertex a clip plane makes between a and b at k, projected where it can be.
        ClipVertex add_between(const ClipVertex& a, const ClipVertex& b, double k, int width, int height) {
            clipped.push_back(lerp(vertex(a.attributes), vertex(b.attributes), float(k)));
            if (vertex_lit && !frame.lit_colours.empty())
                colours.push_back(lerp(colour(a.attributes), colour(b.attributes), float(k)));
            else if (vertex_lit)
                lights.push_back(lerp(light(a.attributes), light(b.attributes), float(k)));
            if (mapped) maps.push_back(lerp(map(a.attributes), map(b.attributes), float(k)));
            const glm::dvec4 clip = glm::mix(a.clip, b.clip, k);
            screen.emplace_back();
            codes.push_back(project_vertex(clip, width, height, screen.back()) ? 0 : outcode_unprojectable);
            return ClipVertex{clip, base + std::uint32_t(clipped.size() - 1)};
        }
    };

    /// The order key of a transparent triangle, blended back to front: its centroid's
    /// view depth (sort: triangle) or its draw's (sort: object). Clipped pieces keep
    /// their source triangle's key.
    float blend_key(const Draw& d, std::uint32_t draw, const SpanVertices& v, std::uint32_t i0, std::uint32_t i1,
                    std::uint32_t i2) const {
        if (d.material.alpha_mode != AlphaMode::blend) return 0.0f;
        if (plan_.transparency_sort == TransparencySort::object) return draw_depth_[draw];
        const glm::vec3 centroid = (v.vertex(i0).world + v.vertex(i1).world + v.vertex(i2).world) / 3.0f;
        return glm::dot(centroid - plan_.view.eye, plan_.view.forward);
    }

    void setup_span(SetupSpan& s, std::uint32_t base) const {
        const Draw& d = frame_.draws[s.draw];
        const Primitive& prim = *d.primitive;
        const CullMode cull = d.material.double_sided ? CullMode::none : CullMode::back;
        std::vector<ClipVertex> poly;
        std::uint64_t culled = 0, clip_count = 0;
        std::vector<TriangleRecord> triangles;
        std::vector<float> keys;
        std::vector<Face> faces;
        std::vector<LitColour> face_colours;
        std::vector<Varyings> face_points;  // the SIMD path's faces lit at their centroid
        const DrawVertices source{*this, d};
        SpanVertices v{frame_, source, deferred_attributes_, outcodes_, base, vertex_lit_, mapped_, {}, {}, {}, {},
                       {},     {}};
        triangles.reserve((s.end - s.begin) / 2 + 16);  // about half face the camera
        if (d.mode == ShadingMode::flat && plan_.flat_source != FlatSource::provoking)
            (simd_vertex_lighting_ ? face_colours.reserve((s.end - s.begin) / 2 + 16)
                                   : faces.reserve((s.end - s.begin) / 2 + 16));
        const bool provoking_face = simd_vertex_lighting_ && plan_.flat_source == FlatSource::provoking;
        // One source triangle (its indices from index t) with everything it can need: a
        // flat face, a blending key, clipping.
        const auto set_up_triangle = [&](std::size_t t) __attribute__((noinline)) {
            std::uint32_t i0 = d.first_vertex + prim.indices[t];
            std::uint32_t i1 = d.first_vertex + prim.indices[t + 1];
            std::uint32_t i2 = d.first_vertex + prim.indices[t + 2];
            // A flat triangle's face is lit when a piece of it is first set up: the culled
            // half of a closed mesh costs no lighting. Its provoking vertex is the last
            // one as the file gives it, before a mirror's swap.
            // Under SIMD vertex lighting a GL-flat triangle's "face" is its provoking vertex,
            // whose lit colour it reads: no face is made.
            const std::uint32_t f0 = i0, f1 = i1, f2 = i2;
            const auto face =
                provoking_face ? f2 : std::uint32_t(simd_vertex_lighting_ ? face_colours.size() : faces.size());
            bool face_made = d.mode != ShadingMode::flat || provoking_face;
            const auto make_face_once = [&] {
                if (face_made) return;
                face_made = true;
                if (!simd_vertex_lighting_) {
                    const VertexLight provoking_light = vertex_lit_ ? v.light(f2) : VertexLight{};
                    faces.push_back(make_face(d, v.vertex(f0), v.vertex(f1), v.vertex(f2), &provoking_light));
                } else {  // lit below, all of the span's faces at once in SIMD lanes
                    face_points.push_back(face_point(d, v.vertex(f0), v.vertex(f1), v.vertex(f2)));
                    face_colours.emplace_back();
                }
            };
            if (d.mirrored) std::swap(i1, i2);  // a mirroring transform flips the winding
            const float key = blend_key(d, s.draw, v, i0, i1, i2);
            // Each vertex was projected in the vertex stage; a vertex in a clipped
            // polygon is inside every plane, so only its projectability is left to check.
            TriangleRecord record;
            const auto set_up = [&](const ScreenVertex* a, const ScreenVertex* b, const ScreenVertex* c,
                                    std::uint32_t ia, std::uint32_t ib, std::uint32_t ic)
                __attribute__((always_inline)) {
                if (!setup_record({a, b, c}, {ia, ib, ic}, plan_.width, plan_.height, cull, s.draw, face, record,
                                  sample_extent_))
                    return false;
                triangles.push_back(record);
                make_face_once();
                if (blending_) keys.push_back(key);  // only the transparent order reads them
                return true;
            };
            const std::uint8_t c0 = outcodes_[i0], c1 = outcodes_[i1], c2 = outcodes_[i2];
            bool drawn = false;
            if ((c0 | c1 | c2) == 0) {  // the common case, without the checks of clipped vertices
                const ScreenVertex* screen = frame_.screen.data();
                drawn = set_up(screen + i0, screen + i1, screen + i2, i0, i1, i2);
            } else if ((c0 & c1 & c2 & ~outcode_unprojectable) == 0) {  // else wholly outside one plane
                ++clip_count;
                const std::array<ClipVertex, 3> tri{ClipVertex{clip_position(v.vertex(i0)), i0},
                                                    ClipVertex{clip_position(v.vertex(i1)), i1},
                                                    ClipVertex{clip_position(v.vertex(i2)), i2}};
                poly = clip_triangle(tri, planes_, [&](const ClipVertex& a, const ClipVertex& b, double k) {
                    return v.add_between(a, b, k, plan_.width, plan_.height);
                });
                // The polygon's fan; its vertices may be new ones of this span.
                for (std::size_t k = 1; k + 1 < poly.size(); ++k) {
                    const std::uint32_t a = poly[0].attributes, b = poly[k].attributes, c = poly[k + 1].attributes;
                    if ((v.code(a) | v.code(b) | v.code(c)) & outcode_unprojectable) continue;
                    drawn |= set_up(v.screen_of(a), v.screen_of(b), v.screen_of(c), a, b, c);
                }
            }
            if (!drawn) ++culled;
        };
        // A flat face is made only where it is lit at its centroid or by the scalar path.
        if (blending_ || (d.mode == ShadingMode::flat && !provoking_face)) {
            for (std::size_t t = 3 * s.begin; t < 3 * s.end; t += 3) set_up_triangle(t);
        } else {
            // The common case in a loop of its own, small enough for the compiler to keep
            // in registers (inside the general one it spilled): no face, no key, and a
            // triangle inside every clip plane. The rest goes through set_up_triangle.
            const std::uint32_t* const indices = prim.indices.data();
            const std::uint8_t* const codes = outcodes_.data();
            const ScreenVertex* const screen = frame_.screen.data();
            const std::uint32_t first = d.first_vertex;
            const bool mirrored = d.mirrored;
            const int width = plan_.width, height = plan_.height;
            const SampleExtent extent = sample_extent_;
            TriangleRecord record;
            for (std::size_t t = 3 * s.begin; t < 3 * s.end; t += 3) {
                std::uint32_t i0 = first + indices[t], i1 = first + indices[t + 1], i2 = first + indices[t + 2];
                if ((codes[i0] | codes[i1] | codes[i2]) != 0) {
                    set_up_triangle(t);
                    continue;
                }
                const std::uint32_t face = provoking_face ? i2 : 0;  // as set_up_triangle numbers it
                if (mirrored) std::swap(i1, i2);
                if (setup_record({screen + i0, screen + i1, screen + i2}, {i0, i1, i2}, width, height, cull, s.draw,
                                 face, record, extent))
                    triangles.push_back(record);
                else
                    ++culled;
            }
        }
        if (deferred_attributes_) mark_used_vertices(triangles, base);
        s.triangles = std::move(triangles);
        s.keys = std::move(keys);
        s.clipped = std::move(v.clipped);
        s.clipped_screen = std::move(v.screen);
        s.clipped_lights = std::move(v.lights);
        s.clipped_colours = std::move(v.colours);
        s.clipped_maps = std::move(v.maps);
        light_vertices_simd(plan_, d, face_points.data(), face_points.size(), face_colours.data());
        s.faces = std::move(faces);
        s.face_colours = std::move(face_colours);
        s.in = s.end - s.begin;
        s.culled = culled;
        s.clip_count = clip_count;
    }

    /// Marks the source vertices the triangles read their lighting from (a GL-flat
    /// triangle's provoking vertex among them) for light_used_vertices.
    void mark_used_vertices(const std::vector<TriangleRecord>& triangles, std::uint32_t base) const {
        const bool provoking = plan_.flat_source == FlatSource::provoking;
        std::uint8_t* const used = used_vertices_.data();
        // Spans share vertices: relaxed atomic stores, all of the same 1.
        const auto mark = [&](std::uint32_t i) {
            if (i < base) std::atomic_ref(used[i]).store(1, std::memory_order_relaxed);
        };
        for (const TriangleRecord& t : triangles) {
            for (const std::uint32_t i : t.vertices) mark(i);
            if (provoking && frame_.draws[t.draw].mode == ShadingMode::flat) mark(t.face);
        }
    }

    void setup_triangles(RenderStats& stats) {
        std::vector<SetupSpan> spans;
        for (std::uint32_t di = 0; di < frame_.draws.size(); ++di) {
            const std::size_t n = frame_.draws[di].primitive->indices.size() / 3;
            for (std::size_t b = 0; b < n; b += triangle_chunk) {
                SetupSpan span;
                span.draw = di;
                span.begin = b;
                span.end = std::min(n, b + triangle_chunk);
                spans.push_back(std::move(span));
            }
        }
        const auto base = std::uint32_t(frame_.varyings.size());
        parallel_for(spans.size(), plan_.threads, [&](std::size_t i) { setup_span(spans[i], base); });

        // Merged in span order: each span's triangles go to their place in one
        // array (copied in parallel), with clipped-vertex and face numbers made global.
        std::vector<std::size_t> first_triangle(spans.size() + 1, 0);
        std::vector<std::uint32_t> vertex_offset(spans.size()), face_offset(spans.size());
        std::size_t clipped = 0, faces = 0;
        for (std::size_t i = 0; i < spans.size(); ++i) {
            first_triangle[i + 1] = first_triangle[i] + spans[i].triangles.size();
            vertex_offset[i] = std::uint32_t(clipped);
            face_offset[i] = std::uint32_t(faces);
            clipped += spans[i].clipped.size();
            faces += spans[i].faces.size() + spans[i].face_colours.size();
        }
        frame_.triangles.resize(first_triangle.back());
        if (simd_vertex_lighting_) frame_.face_colours.resize(faces);  // trivial: copied into in parallel below
        parallel_for(spans.size(), plan_.threads, [&](std::size_t i) {
            std::copy(spans[i].face_colours.begin(), spans[i].face_colours.end(),
                      frame_.face_colours.data() + face_offset[i]);
            std::vector<LitColour>().swap(spans[i].face_colours);
            TriangleRecord* out = frame_.triangles.data() + first_triangle[i];
            if (spans[i].clipped.empty() && face_offset[i] == 0) {  // nothing to renumber
                std::copy(spans[i].triangles.begin(), spans[i].triangles.end(), out);
                std::vector<TriangleRecord>().swap(spans[i].triangles);
                return;
            }
            for (const TriangleRecord& t : spans[i].triangles) {
                *out = t;
                for (std::uint32_t& a : out->vertices) {
                    if (a >= base) a += vertex_offset[i];
                }
                out->face += face_offset[i];
                ++out;
            }
            std::vector<TriangleRecord>().swap(spans[i].triangles);  // free as we go
        });
        sort_keys_.reserve(frame_.triangles.size());
        frame_.varyings.reserve(base + clipped);
        frame_.screen.reserve(base + clipped);
        if (vertex_lit_ && !simd_vertex_lighting_) frame_.lights.reserve(base + clipped);
        if (simd_vertex_lighting_) frame_.lit_colours.reserve(base + clipped);
        if (mapped_) frame_.maps.reserve(base + clipped);
        if (!simd_vertex_lighting_) frame_.faces.reserve(faces);
        for (SetupSpan& span : spans) {
            sort_keys_.insert(sort_keys_.end(), span.keys.begin(), span.keys.end());
            frame_.varyings.insert(frame_.varyings.end(), span.clipped.begin(), span.clipped.end());
            frame_.screen.insert(frame_.screen.end(), span.clipped_screen.begin(), span.clipped_screen.end());
            frame_.lights.insert(frame_.lights.end(), span.clipped_lights.begin(), span.clipped_lights.end());
            frame_.lit_colours.insert(frame_.lit_colours.end(), span.clipped_colours.begin(),
                                      span.clipped_colours.end());
            frame_.maps.insert(frame_.maps.end(), span.clipped_maps.begin(), span.clipped_maps.end());
            frame_.faces.insert(frame_.faces.end(), span.faces.begin(), span.faces.end());
            stats.triangles_in += span.in;
            stats.triangles_culled += span.culled;
            stats.triangles_clipped += span.clip_count;
        }
        stats.triangles_rasterised = frame_.triangles.size();
        order_transparent_last();
    }

    /// The view depth of each draw's world-bounds centre (sort: object, as three.js
    /// and Blender sort).
    void compute_draw_depths() {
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

    /// Opaque (and MASK) triangles first, in submission order; then the transparent
    /// ones in blending order: as submitted (sort: none, and exact, which sorts per
    /// sample later), or back to front by key (a stable sort, so ties keep submission
    /// order and the result is the same whatever the thread count).
    void order_transparent_last() {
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
        if (plan_.transparency_sort == TransparencySort::object ||
            plan_.transparency_sort == TransparencySort::triangle) {
            std::stable_sort(split, order.end(),
                             [&](std::uint32_t a, std::uint32_t b) { return sort_keys_[a] > sort_keys_[b]; });
        }
        UninitializedVector<TriangleRecord> sorted;
        sorted.reserve(order.size());
        for (std::uint32_t i : order) sorted.push_back(frame_.triangles[i]);
        frame_.triangles.swap(sorted);
    }

    void rasterise_and_shade(const TileBins& bins, const PixelKernel& kernel, RenderResult& result) {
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
                if (!kernel
                         .writes_every_pixel) {  // the kernel writes covered pixels only: the rest hold the background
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

    const Scene& scene_;
    const RenderPlan& plan_;
    Frame frame_;
    glm::dmat4 clip_from_world_{1.0};
    ClipPlanes planes_;
    SampleExtent sample_extent_;
    UninitializedVector<std::uint8_t>
        outcodes_;                   ///< per source vertex (see outcode), written whole by the vertex stage
    std::vector<float> sort_keys_;   ///< per screen triangle, before ordering
    std::vector<float> draw_depth_;  ///< per draw: view depth of its bounds centre
    std::uint32_t first_transparent_ = 0;
    bool vertex_lit_ = false;  ///< some draw lights its vertices: frame_.lights is filled
    /// The SIMD vertex-lit kernel will shade the frame: the vertices lit per vertex are lit
    /// in SIMD lanes (light_vertices_simd), and they and the flat faces hold their terms'
    /// sums (frame_.lit_colours, frame_.face_colours).
    bool simd_vertex_lighting_ = false;
    /// Per source vertex, under SIMD vertex lighting: 1 where a set-up triangle uses it.
    /// Mutable: set-up (const) marks it, from several threads (relaxed atomic stores).
    mutable std::vector<std::uint8_t> used_vertices_;
    bool deferred_attributes_ = false;  ///< see defers_attributes
    struct VertexSpan {
        std::uint32_t draw, begin, end;  ///< vertices [begin, end) of a draw
    };
    std::vector<VertexSpan> vertex_spans_;  ///< the vertex stage's work items
    bool mapped_ = false;                   ///< some draw is mapped: frame_.maps is filled
    bool has_transparency_ = false;
    bool blending_ = false;  ///< some draw is BLEND: set-up keeps sort keys
};

}  // namespace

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
