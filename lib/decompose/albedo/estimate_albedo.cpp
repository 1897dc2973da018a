// estimate_albedo: validation, shared preparation, the method, shading and confidence outputs.
#include <facerelight/albedo.h>

#include <facerelight/error.h>

#include "albedo_methods.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace facerelight {

using namespace albedo_detail;

AlbedoMethod albedo_method_from_name(const std::string& name)
{
    if (name == "thesis") return AlbedoMethod::Thesis;
    if (name == "robust" || name == "default") return AlbedoMethod::Robust;
    throw Error("unknown albedo method '" + name + "' (expected thesis or robust)");
}

const char* albedo_method_name(AlbedoMethod method)
{
    return method == AlbedoMethod::Thesis ? "thesis" : "robust";
}

namespace albedo_detail {

void MethodOutput::record(int channel, const LightSolve& solve)
{
    condition[std::size_t(channel)] = solve.condition;
    order_used[std::size_t(channel)] = solve.order_used;
    if (solve.fallback) {
        fallback = true;
        warn(solve.warning);
    }
}

void MethodOutput::warn(const std::string& message)
{
    if (message.empty()) return;
    if (std::find(warnings.begin(), warnings.end(), message) == warnings.end())
        warnings.push_back(message);
}

}  // namespace albedo_detail

namespace {

void validate(const AlbedoInputs& src, const AlbedoOptions& o)
{
    if (src.width < 0 || src.height < 0 ||
        src.count != std::size_t(src.width) * std::size_t(src.height))
        throw Error("estimate_albedo: pixel count " + std::to_string(src.count) +
                    " is not width × height (" + std::to_string(src.width) + " × " +
                    std::to_string(src.height) + ")");
    for (int c = 0; c < 3; ++c)
        if (src.count > 0 && (!src.rgb[c] || !src.normal[c]))
            throw Error("estimate_albedo: missing R, G, B or N.X, N.Y, N.Z input");
    if (o.order != 1 && o.order != 2)
        throw Error("estimate_albedo: SH order must be 1 or 2, got " + std::to_string(o.order));
    if (o.iterations < 0 || o.robust_iterations < 0)
        throw Error("estimate_albedo: iterations must be ≥ 0");
    if (!(o.e >= 0.0f && o.e <= 1.0f))
        throw Error("estimate_albedo: blend threshold e must be in [0, 1]");
    if (o.stride < 0) throw Error("estimate_albedo: stride must be ≥ 0");
    if (!(o.median_window >= 0.0f)) throw Error("estimate_albedo: median_window must be ≥ 0");
    if (!(o.max_condition > 1.0)) throw Error("estimate_albedo: max_condition must be > 1");
    if (!(o.regularization >= 0.0)) throw Error("estimate_albedo: regularization must be ≥ 0");
}

}  // namespace

AlbedoResult estimate_albedo(const AlbedoOutputs& dst, const AlbedoInputs& src,
                             const AlbedoOptions& options)
{
    validate(src, options);
    StageTimer total, timer;
    AlbedoResult result;
    const Prepared p = prepare(src, options);
    result.face_pixels = p.face_pixels;
    result.timings.prepare_ms = timer.lap();

    // The methods need albedo storage even when the caller does not want it.
    std::array<std::vector<float>, 3> scratch;
    std::array<float*, 3> albedo{};
    for (int c = 0; c < 3; ++c) {
        albedo[std::size_t(c)] = dst.albedo[c];
        if (!albedo[std::size_t(c)]) {
            scratch[std::size_t(c)].assign(p.count, 0.0f);
            albedo[std::size_t(c)] = scratch[std::size_t(c)].data();
        } else {
            std::fill(albedo[std::size_t(c)], albedo[std::size_t(c)] + p.count, 0.0f);
        }
    }

    MethodOutput out;
    if (p.bad_input_pixels > 0)
        out.warn(std::to_string(p.bad_input_pixels) +
                 " face pixels with non-finite R, G or B ignored");
    std::size_t saturated = 0;
    for (std::size_t i = 0; i < p.count; ++i)
        if ((p.flags[i] & kFace) && (p.flags[i] & kSaturated)) ++saturated;
    if (p.face_pixels > 0 && 2 * saturated > p.face_pixels)
        out.warn(std::to_string(saturated) + " of " + std::to_string(p.face_pixels) +
                 " face pixels saturated");

    if (options.method == AlbedoMethod::Thesis)
        run_thesis(albedo, p, options, out);
    else
        run_robust(albedo, p, options, out);

    for (auto& v : out.light.c)
        if (!std::isfinite(v)) v = 0.0f;
    std::string dark;
    for (int c = 0; c < 3; ++c) {
        const float* row = out.light.row(c);
        if (std::all_of(row, row + 9, [](float v) { return v == 0.0f; }))
            dark += std::string(dark.empty() ? "" : ", ") + "RGB"[c];
    }
    if (p.face_pixels > 0 && !dark.empty()) out.warn("no light found in " + dark);
    result.light = out.light;
    result.condition = out.condition;
    result.worst_condition = *std::max_element(out.condition.begin(), out.condition.end());
    result.order_used = out.order_used;
    result.fallback_used = out.fallback;
    for (const std::string& w : out.warnings)
        result.warning += (result.warning.empty() ? "" : "; ") + w;
    result.iterations = out.iterations;
    result.stride = out.stride;
    result.solve_pixels = out.solve_pixels;
    result.timings.grid_ms = out.grid_ms;
    result.timings.lighting_ms = out.lighting_ms;
    timer.lap();

    write_shading({dst.shading[0], dst.shading[1], dst.shading[2]}, p, result.light);
    result.timings.albedo_ms = out.albedo_ms + timer.lap();
    write_confidence(dst.confidence, p, result.light, {albedo[0], albedo[1], albedo[2]}, options);
    result.timings.confidence_ms = timer.lap();
    result.timings.total_ms = total.lap();
    return result;
}

}  // namespace facerelight
