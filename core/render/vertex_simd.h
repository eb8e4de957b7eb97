// The vertex stage's projection in SIMD lanes: world and clip positions, outcodes and
// the snapped screen positions of a run of vertices, the fast path of the scalar
// outcode() and project_vertex() of core/render/raster.h (which stay the reference).
// The same float and double operations in the same order, compiled without fused
// multiply-adds, so every code and ScreenVertex is bit-identical to the scalar path's
// on every target (tests/render/vertex_simd_test.cpp).
#pragma once

#include <cstddef>
#include <cstdint>

#include <glm/glm.hpp>

#include "core/lighting/shading.h"
#include "core/render/raster.h"

namespace shade {

/// What the projection of one draw's vertices reads.
struct ProjectionInputs {
    const glm::vec3* positions = nullptr;  ///< object space
    glm::mat4 world_from_object{1.0f};
    glm::dmat4 clip_from_world{1.0};
    ClipPlanes planes;
    int width = 0, height = 0;
};

/// For vertices [begin, end): codes[i] = outcode(clip), and where that is 0,
/// project_vertex(clip, ...) into screen[i] (left unwritten elsewhere), with clip =
/// clip_from_world · (world_from_object · (p, 1)) as the vertex stage computes them.
void project_vertices(const ProjectionInputs& in, std::size_t begin, std::size_t end, ScreenVertex* screen,
                      std::uint8_t* codes);

/// What the world positions and normals of one draw's vertices read.
struct SurfaceInputs {
    const glm::vec3* positions = nullptr;  ///< object space
    const glm::vec3* normals = nullptr;
    glm::mat4 world_from_object{1.0f};
    glm::mat3 normal_matrix{1.0f};  ///< the inverse transpose of world_from_object's upper 3×3
};

/// For k < count, vertex indices[k]'s world position world_from_object · (p, 1) and
/// normal safe_normalize(normal_matrix · n), to world[k] and normal[k], as the scalar
/// vertex stage computes them (glm's products, the length's sum and the three
/// divisions in the same order).
void world_normals(const SurfaceInputs& in, const std::uint32_t* indices, std::size_t count, glm::vec3* world,
                   glm::vec3* normal);

/// The scalar reference of world_normals.
void world_normals_scalar(const SurfaceInputs& in, const std::uint32_t* indices, std::size_t count, glm::vec3* world,
                          glm::vec3* normal);

/// The scalar reference of project_vertices, one vertex at a time.
void project_vertices_scalar(const ProjectionInputs& in, std::size_t begin, std::size_t end, ScreenVertex* screen,
                             std::uint8_t* codes);

}  // namespace shade
