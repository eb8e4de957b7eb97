// The renderer of one frame (render() in core/render/render.h), its stages in three files:
// render.cpp (the frame's order: draws, stages, the tiles on threads), vertex_stage.cpp
// (every vertex projected; the varyings, maps and vertex lighting of those set-up keeps)
// and setup.cpp (clipping, culling and bounding into the frame's triangle records).
// Internal to core/render/.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/lighting/shading.h"
#include "core/render/frame.h"
#include "core/render/plan.h"
#include "core/render/raster.h"
#include "core/render/render.h"
#include "core/scene/scene.h"
#include "core/util/uninitialized.h"

namespace shade {

class Renderer {
public:
    Renderer(const Scene& scene, const RenderPlan& plan);

    RenderResult run();

private:
    static constexpr std::uint32_t vertex_chunk = 16384;  ///< vertices a work item of the vertex stage
    static constexpr std::size_t triangle_chunk = 16384;  ///< source triangles a work item of set-up

    static SurfaceMaterial<float> surface_material(const Material& m, const glm::vec3& modulate);
    /// A mapped draw's vertices are lit with a unit material: each term is then the
    /// lights' sum, which the pixel multiplies by the material the maps give there
    /// (exact for every colour; the exponent is the material's factors').
    static SurfaceMaterial<float> unit_material(const Material& m);
    /// Fixed-function GL's lit vertex colour: the terms summed and clamped to [0, 1]
    /// (GL_CLAMP_VERTEX_COLOR) as one colour (GL_SINGLE_COLOR, the default), kept in the
    /// diffuse slot so that the texture modulates all of it, as GL_MODULATE does.
    static LightingTerms<float> gl_vertex_colour(const LightingTerms<float>& lit);

    void make_draws();

    /// The textures of a mapped draw's slots; a slot whose uv set the primitive lacks
    /// stays empty (the plan warns).
    void set_maps(Draw& d);

    glm::dvec4 clip_position(const Varyings& v) const {
        return clip_from_world_ * glm::dvec4(glm::dvec3(v.world), 1.0);
    }

    /// Gouraud, and GL's flat shading (the provoking vertex's lighting), light vertices.
    bool lit_per_vertex(const Draw& d) const {
        return d.mode == ShadingMode::gouraud ||
               (d.mode == ShadingMode::flat && plan_.flat_source == FlatSource::provoking);
    }

    LightingTerms<float> light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const;
    /// The lighting of a vertex or face, as it is interpolated or held.
    LightingTerms<float> vertex_light(const glm::vec3& p, const glm::vec3& n, const SurfaceMaterial<float>& m) const;

    /// Whether the vertex stage only projects, and each vertex set-up keeps gets its
    /// varyings (and maps, and lighting) after set-up: a closed mesh's back half, and what
    /// lies off screen or between pixel centres, is never written. Not when set-up reads
    /// more than a clipped triangle's vertices: blending's sort keys, flat faces (lit at
    /// their centroid, or by the scalar path from their provoking vertex).
    bool defers_attributes() const;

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
    void transform_vertices();

    void transform_block(const Draw& d, std::uint32_t begin, std::uint32_t end);

    /// The vertex stage's second half when it is deferred: the varyings (maps, lighting)
    /// of the vertices the kept triangles use (marked in used_vertices_ by set-up); then
    /// their SIMD lighting where the draw lights its vertices in lanes, each vertex in
    /// lanes of its own, so which others share its vector changes nothing.
    void attribute_used_vertices();

    /// Flat shading's colour of one source triangle: lit once at its centroid with
    /// its face normal, or (GL) the lighting of its provoking vertex, the last one.
    Face make_face(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& provoking,
                   const VertexLight* provoking_light) const;

    /// Where a flat face is lit when it is lit at its centroid: the centroid, the face
    /// normal (a mirror's flipped) and the vertices' mean colour.
    static Varyings face_point(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& c);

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
                    std::uint32_t i2) const;

    void setup_span(SetupSpan& s, std::uint32_t base) const;

    /// Marks the source vertices the triangles read (a GL-flat triangle's provoking vertex
    /// among them) for attribute_used_vertices.
    void mark_used_vertices(const std::vector<TriangleRecord>& triangles, std::uint32_t base) const;

    void setup_triangles(RenderStats& stats);

    /// The view depth of each draw's world-bounds centre (sort: object, as three.js
    /// and Blender sort).
    void compute_draw_depths();

    /// Opaque (and MASK) triangles first, in submission order; then the transparent
    /// ones in blending order: as submitted (sort: none, and exact, which sorts per
    /// sample later), or back to front by key (a stable sort, so ties keep submission
    /// order and the result is the same whatever the thread count).
    void order_transparent_last();

    void rasterise_and_shade(const TileBins& bins, const PixelKernel& kernel, RenderResult& result);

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
    std::size_t vertex_room_ = 0;           ///< the per-vertex arrays' capacity: the draws' vertices and clipping's
    bool mapped_ = false;                   ///< some draw is mapped: frame_.maps is filled
    bool has_transparency_ = false;
    bool blending_ = false;  ///< some draw is BLEND: set-up keeps sort keys
};

}  // namespace shade
