// The vertex stage (core/render/renderer.h): every vertex projected in SIMD lanes, and the
// varyings, maps and vertex lighting made for every vertex, or after set-up for the ones
// its triangles use.
#include <algorithm>
#include <vector>

#include "core/render/renderer.h"
#include "core/render/shading_simd.h"
#include "core/render/vertex_simd.h"
#include "core/util/parallel.h"

namespace shade {

bool Renderer::defers_attributes() const {
    if (blending_) return false;
    return std::none_of(frame_.draws.begin(), frame_.draws.end(), [&](const Draw& d) {
        return d.mode == ShadingMode::flat && !(plan_.flat_source == FlatSource::provoking && simd_vertex_lighting_);
    });
}

void Renderer::transform_vertices() {
    // Spans of at most vertex_chunk vertices, so one big mesh uses every thread.
    parallel_for(vertex_spans_.size(), plan_.threads, [&](std::size_t si) {
        const VertexSpan& span = vertex_spans_[si];
        transform_block(frame_.draws[span.draw], span.begin, span.end);
    });
}

void Renderer::transform_block(const Draw& d, std::uint32_t begin, std::uint32_t end) {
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

void Renderer::attribute_used_vertices() {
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

}  // namespace shade
