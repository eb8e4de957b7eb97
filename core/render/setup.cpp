// Set-up (core/render/renderer.h): each source triangle accepted, rejected or clipped by
// its vertices' outcodes, culled and bounded into a TriangleRecord; the spans set up in
// parallel and merged in order, so the frame is the same whatever the thread count.
#include <algorithm>
#include <array>
#include <atomic>
#include <vector>

#include "core/render/renderer.h"
#include "core/util/parallel.h"

namespace shade {

Face Renderer::make_face(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& provoking,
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

Varyings Renderer::face_point(const Draw& d, const Varyings& a, const Varyings& b, const Varyings& c) {
    Varyings p{};
    p.world = (a.world + b.world + c.world) / 3.0f;
    p.normal = safe_normalize(glm::cross(b.world - a.world, c.world - a.world));
    if (d.mirrored) p.normal = -p.normal;
    p.color = (a.color + b.color + c.color) / 3.0f;
    p.fog = 1.0f;
    return p;
}

float Renderer::blend_key(const Draw& d, std::uint32_t draw, const SpanVertices& v, std::uint32_t i0, std::uint32_t i1,
                          std::uint32_t i2) const {
    if (d.material.alpha_mode != AlphaMode::blend) return 0.0f;
    if (plan_.transparency_sort == TransparencySort::object) return draw_depth_[draw];
    const glm::vec3 centroid = (v.vertex(i0).world + v.vertex(i1).world + v.vertex(i2).world) / 3.0f;
    return glm::dot(centroid - plan_.view.eye, plan_.view.forward);
}

void Renderer::setup_span(SetupSpan& s, std::uint32_t base) const {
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
    SpanVertices v{frame_, source, deferred_attributes_, outcodes_, base, vertex_lit_, mapped_, {}, {}, {}, {}, {}, {}};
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
        const auto set_up = [&](const ScreenVertex* a, const ScreenVertex* b, const ScreenVertex* c, std::uint32_t ia,
                                std::uint32_t ib, std::uint32_t ic) __attribute__((always_inline)) {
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
            if (setup_record({screen + i0, screen + i1, screen + i2}, {i0, i1, i2}, width, height, cull, s.draw, face,
                             record, extent))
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

void Renderer::mark_used_vertices(const std::vector<TriangleRecord>& triangles, std::uint32_t base) const {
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

void Renderer::setup_triangles(RenderStats& stats) {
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
        frame_.lit_colours.insert(frame_.lit_colours.end(), span.clipped_colours.begin(), span.clipped_colours.end());
        frame_.maps.insert(frame_.maps.end(), span.clipped_maps.begin(), span.clipped_maps.end());
        frame_.faces.insert(frame_.faces.end(), span.faces.begin(), span.faces.end());
        stats.triangles_in += span.in;
        stats.triangles_culled += span.culled;
        stats.triangles_clipped += span.clip_count;
    }
    stats.triangles_rasterised = frame_.triangles.size();
    order_transparent_last();
}

}  // namespace shade
