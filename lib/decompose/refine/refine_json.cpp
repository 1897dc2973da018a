// The "refine" entry of facerelight:fit (refine_json.h).
#include "refine/refine_json.h"

namespace facerelight {

nlohmann::ordered_json refine_json(const RefineResult& r, const RefineOptions& o)
{
    nlohmann::ordered_json j;
    j["parameters"] = {{"iterations", o.iterations},
                       {"depth_steps", o.depth_steps},
                       {"solve_size", o.solve_size},
                       {"smoothness", o.smoothness},
                       {"fidelity", o.fidelity},
                       {"damping", o.damping},
                       {"albedo_sigma", o.albedo_sigma},
                       {"robust_scale", o.robust_scale},
                       {"robust_floor", o.robust_floor},
                       {"edge_scale", o.edge_scale},
                       {"confidence_power", o.confidence_power},
                       {"edge_band", o.edge_band},
                       {"max_change_mm", o.max_change_mm},
                       {"mask_threshold", o.mask_threshold}};
    j["grid"] = {r.grid_width, r.grid_height};
    j["step"] = r.grid_step;
    j["unknowns"] = r.unknowns;
    j["iterations"] = r.iterations;
    j["solver"] = r.solver;
    j["pixels"] = r.pixels;
    j["mean_change_px"] = r.mean_change_px;
    j["max_change_px"] = r.max_change_px;
    j["max_change_mm"] = r.max_change_mm;
    j["clamped_pixels"] = r.clamped_pixels;
    j["mean_normal_change_deg"] = r.mean_normal_change_deg;
    j["max_normal_change_deg"] = r.max_normal_change_deg;
    j["edge_normal_change_deg"] = r.edge_normal_change_deg;
    j["dark_normal_change_deg"] = r.dark_normal_change_deg;
    j["residual_before"] = r.residual_before;
    j["residual_after"] = r.residual_after;
    const RefineTimings& t = r.timings;
    j["timings_ms"] = {{"grid", t.grid_ms},     {"lighting", t.lighting_ms},
                       {"albedo", t.albedo_ms}, {"system", t.system_ms},
                       {"solve", t.solve_ms},   {"output", t.output_ms},
                       {"total", t.total_ms}};
    if (!r.warning.empty()) j["warning"] = r.warning;
    return j;
}

}  // namespace facerelight
