// The conformance peer: the same scene, camera and lights drawn by Mesa through
// OSMesa (gallium llvmpipe). Flat and Gouraud shading use OpenGL's fixed-function
// lighting (glLight, glMaterial, glLightModel, glFog, glShadeModel); Phong shading
// uses GLSL shaders that follow the lecture's per-pixel vertex and fragment shaders
// (typos fixed, extended to several lights, attenuation, spots and fog).
//
// Test-only code: it knows our Scene and RenderPlan only to hand the same inputs to
// GL, and never calls our renderer. Built when libosmesa6-dev is present.
#pragma once

#include <memory>

#include "core/output/image.h"
#include "core/render/plan.h"
#include "core/scene/scene.h"

namespace shade {

/// One OSMesa context with a float RGBA framebuffer of the plan's size, holding the
/// scene's geometry in buffer objects. Throws std::runtime_error when OSMesa fails or
/// the scene needs what the peer does not draw (alpha mask, more than 8 lights, the
/// glTF falloff and cone: use gl_compat; vertex colours in flat or Gouraud shading
/// with ambient ≠ diffuse; texture maps other than a normal map). Textures are
/// uploaded with every mip level we made; a glTF normal map is drawn in per-pixel
/// shading by a GLSL normal-mapping step (tangent space, b = w·(n × t)).
class MesaPeer {
public:
    MesaPeer(const Scene& scene, const RenderPlan& plan);
    ~MesaPeer();
    MesaPeer(const MesaPeer&) = delete;
    MesaPeer& operator=(const MesaPeer&) = delete;

    /// Clears and draws the frame, waits for it (glFinish); returns the milliseconds taken.
    double draw();
    /// The last frame as linear RGBA, row 0 at the top.
    Image image() const;
    /// GL_RENDERER, e.g. "llvmpipe (LLVM 15.0.6, 256 bits)".
    const char* renderer() const;

private:
    struct State;
    std::unique_ptr<State> state_;
};

/// Draws one frame and returns it.
Image render_with_mesa(const Scene& scene, const RenderPlan& plan);

}  // namespace shade
