// Generated meshes: UV spheres and tori at any subdivision, for tests,
// benchmarks and the speed/accuracy measurements (mesh density is a knob).
#pragma once

#include "core/scene/scene.h"

namespace shade {

/// A UV sphere of `segments` around and `rings` from pole to pole, with exact unit
/// normals at the vertices, counter-clockwise seen from outside; 2·segments·(rings − 1) triangles.
Primitive make_uv_sphere(int segments, int rings, float radius);

/// A torus around the y axis, `segments` around the ring and `sides` around the tube.
Primitive make_torus(int segments, int sides, float ring_radius, float tube_radius);

/// A scene of one instance of `primitive` with `material`, at the origin.
Scene scene_of(Primitive primitive, const Material& material);

}  // namespace shade
