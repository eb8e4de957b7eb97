// A render's statistics as JSON (`--stats json`), apart from core/render/render.cpp so that
// the file of the stages does not compile nlohmann/json's header.
#include <nlohmann/json.hpp>

#include "core/render/render.h"

namespace shade {

nlohmann::json stats_json(const RenderPlan& plan, const RenderStats& s) {
    nlohmann::json lights = nlohmann::json::array();
    for (const Light& l : plan.lights) {
        nlohmann::json light = {
            {"name", l.name}, {"type", to_string(l.type)}, {"diffuse", {l.diffuse.r, l.diffuse.g, l.diffuse.b}}};
        if (l.photometric)
            light["units"] = l.type == LightType::directional ? "lux × light_scale" : "candela × light_scale";
        lights.push_back(light);
    }
    nlohmann::json ignored = nlohmann::json::array();
    for (const Scene::Ignored& i : plan.ignored) ignored.push_back({{"feature", i.feature}, {"where", i.where}});
    return {
        {"image", {{"width", plan.width}, {"height", plan.height}, {"samples", plan.samples}}},
        {"camera", plan.view.source},
        {"shading", to_string(plan.shading)},
        {"specular", to_string(plan.params.specular)},
        {"precision", to_string(plan.precision)},
        {"transparency", {{"sort", to_string(plan.transparency_sort)}, {"blend", to_string(plan.blend)}}},
        {"lights", lights},
        {"light_source", plan.light_source},
        {"light_scale", plan.light_scale},
        {"ignored", ignored},
        {"features", features_json(plan.features)},
        {"kernel", s.kernel},
        {"simd_target", s.simd_target.empty() ? nlohmann::json(nullptr) : nlohmann::json(s.simd_target)},
        {"threads", plan.threads},
        {"triangles",
         {{"in", s.triangles_in},
          {"culled", s.triangles_culled},
          {"clipped", s.triangles_clipped},
          {"rasterised", s.triangles_rasterised}}},
        {"fragments", s.fragments},
        {"samples_shaded", s.samples_shaded},
        {"non_finite_replaced", {{"nan", s.non_finite.nan}, {"inf", s.non_finite.inf}}},
        // raster and shade are summed over threads (CPU time); total is wall time.
        {"time_ms",
         {{"vertex", s.vertex_ms},
          {"setup", s.setup_ms},
          {"binning", s.binning_ms},
          {"raster_cpu", s.raster_ms},
          {"shade_cpu", s.shade_ms},
          {"resolve_cpu", s.resolve_ms},
          {"total", s.total_ms}}},
    };
}

}  // namespace shade
