// Tangent generation for normal maps, by MikkTSpace's conventions (the glTF
// rule for primitives without TANGENT). Written here rather than taken from
// Blender's mikktspace.c because Debian packages no MikkTSpace library; what it
// must agree with is tested against a file that carries MikkTSpace tangents
// (NormalTangentMirrorTest) and against its mirrored halves.
#include <algorithm>
#include <cmath>

#include "core/scene/scene.h"

namespace shade {
namespace {

float corner_angle(const glm::vec3& at, const glm::vec3& a, const glm::vec3& b) {
    const glm::vec3 u = a - at, v = b - at;
    const float lu = glm::length(u), lv = glm::length(v);
    if (!(lu > 0.0f) || !(lv > 0.0f)) return 0.0f;
    return std::acos(std::clamp(glm::dot(u, v) / (lu * lv), -1.0f, 1.0f));
}

/// Any unit vector perpendicular to n (n unit or zero).
glm::vec3 perpendicular(const glm::vec3& n) {
    const glm::vec3 axis = std::abs(n.x) < 0.9f ? glm::vec3(1, 0, 0) : glm::vec3(0, 1, 0);
    const glm::vec3 t = axis - n * glm::dot(n, axis);
    const float len = glm::length(t);
    return len > 0.0f ? t / len : glm::vec3(1, 0, 0);
}

/// Copies vertex i's attributes to a new vertex and returns its index.
std::uint32_t duplicate_vertex(Primitive& p, std::uint32_t i) {
    auto copy = [i](auto& attribute) {
        if (!attribute.empty()) attribute.push_back(attribute[i]);
    };
    copy(p.positions);
    copy(p.normals);
    copy(p.texcoords);
    copy(p.texcoords1);
    copy(p.colors);
    return std::uint32_t(p.positions.size() - 1);
}

}  // namespace

void generate_tangents(Primitive& p, int uv_set) {
    // Read before any vertex is split (splitting grows the attribute arrays).
    const std::vector<glm::vec2>& uv_ref = uv_set == 1 ? p.texcoords1 : p.texcoords;
    const std::size_t triangles = p.indices.size() / 3;
    if (uv_ref.empty() || p.normals.empty()) {
        p.tangents.assign(p.positions.size(), glm::vec4(1, 0, 0, 1));
        for (std::size_t i = 0; i < p.positions.size(); ++i) {
            p.tangents[i] = glm::vec4(perpendicular(p.normals.empty() ? glm::vec3(0) : p.normals[i]), 1.0f);
        }
        p.tangents_generated = true;
        return;
    }
    // Per triangle: the uv gradient's tangent and bitangent, and its handedness.
    std::vector<glm::vec3> face_t(triangles), face_b(triangles);
    std::vector<int> face_sign(triangles, 0);  // 0: no uv area, adds nothing
    for (std::size_t f = 0; f < triangles; ++f) {
        const std::uint32_t* v = &p.indices[3 * f];
        const glm::vec3 e1 = p.positions[v[1]] - p.positions[v[0]], e2 = p.positions[v[2]] - p.positions[v[0]];
        const glm::vec2 d1 = uv_ref[v[1]] - uv_ref[v[0]], d2 = uv_ref[v[2]] - uv_ref[v[0]];
        const float det = d1.x * d2.y - d2.x * d1.y;
        if (!(std::abs(det) > 0.0f) || !std::isfinite(det)) continue;
        // T and B scaled by |det| (MikkTSpace keeps magnitudes only for its weights;
        // the direction is all that is used here).
        const float sign = det > 0.0f ? 1.0f : -1.0f;
        face_t[f] = (e1 * d2.y - e2 * d1.y) * sign;
        // glTF's normal maps are OpenGL's: their +y (green) is up in the image, the
        // way v decreases (glTF's v runs down the image). So B = −∂p/∂v.
        face_b[f] = -(e2 * d1.x - e1 * d2.x) * sign;
        face_sign[f] = det > 0.0f ? 1 : -1;
    }
    // A vertex shared by triangles of both handedness (a mirror seam) is split: the
    // triangles of the sign with fewer corners there get a copy of the vertex.
    const std::size_t original = p.positions.size();
    std::vector<int> balance(original, 0);
    for (std::size_t f = 0; f < triangles; ++f) {
        for (int k = 0; k < 3; ++k) balance[p.indices[3 * f + std::size_t(k)]] += face_sign[f];
    }
    std::vector<std::int64_t> split_copy(original, -1);
    for (std::size_t f = 0; f < triangles; ++f) {
        if (face_sign[f] == 0) continue;
        for (int k = 0; k < 3; ++k) {
            std::uint32_t& index = p.indices[3 * f + std::size_t(k)];
            if (index >= original) continue;
            const int majority = balance[index] >= 0 ? 1 : -1;
            if (face_sign[f] == majority) continue;
            if (split_copy[index] < 0) split_copy[index] = duplicate_vertex(p, index);
            index = std::uint32_t(split_copy[index]);
        }
    }
    std::vector<glm::vec3> sum_t(p.positions.size(), glm::vec3(0.0f)), sum_b(p.positions.size(), glm::vec3(0.0f));
    for (std::size_t f = 0; f < triangles; ++f) {
        if (face_sign[f] == 0) continue;
        const std::uint32_t* v = &p.indices[3 * f];
        for (int k = 0; k < 3; ++k) {
            const float w = corner_angle(p.positions[v[k]], p.positions[v[(k + 1) % 3]], p.positions[v[(k + 2) % 3]]);
            const glm::vec3 n = p.normals[v[k]];
            // Each face's vectors projected into the vertex's tangent plane and made
            // unit before they are summed, as MikkTSpace does.
            glm::vec3 t = face_t[f] - n * glm::dot(n, face_t[f]);
            glm::vec3 b = face_b[f] - n * glm::dot(n, face_b[f]);
            const float lt = glm::length(t), lb = glm::length(b);
            if (lt > 0.0f) sum_t[v[k]] += w * t / lt;
            if (lb > 0.0f) sum_b[v[k]] += w * b / lb;
        }
    }
    p.tangents.resize(p.positions.size());
    for (std::size_t i = 0; i < p.positions.size(); ++i) {
        const glm::vec3 n = p.normals[i];
        glm::vec3 t = sum_t[i] - n * glm::dot(n, sum_t[i]);
        const float len = glm::length(t);
        t = len > 1e-20f && std::isfinite(len) ? t / len : perpendicular(n);
        const float w = glm::dot(glm::cross(n, t), sum_b[i]) < 0.0f ? -1.0f : 1.0f;
        p.tangents[i] = glm::vec4(t, w);
    }
    p.tangents_generated = true;
}

}  // namespace shade
