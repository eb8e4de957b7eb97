// glm vectors as JSON arrays, for the tools' JSON reports (the scene and the resolved
// config). nlohmann's adl_serializer could do it implicitly, but an explicit call keeps
// it visible where a vector becomes an array.
#pragma once

#include <glm/vec3.hpp>
#include <glm/vec4.hpp>
#include <nlohmann/json.hpp>

namespace shade {

inline nlohmann::json vec_json(const glm::vec3& v) { return {v.x, v.y, v.z}; }
inline nlohmann::json vec_json(const glm::vec4& v) { return {v.x, v.y, v.z, v.w}; }

}  // namespace shade
