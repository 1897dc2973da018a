// The facerelight:fit header attribute (DESIGN §5).
#include <facerelight/fit.h>

#include <nlohmann/json.hpp>

namespace facerelight {

std::string fit_json(const FitResult& result, const FitOptions& options, const FaceModel& model)
{
    nlohmann::ordered_json j;
    j["rms_px"] = result.rms_px;
    j["iterations"] = result.iterations;
    j["lambda"] = options.lambda;
    j["lambda_units"] = options.lambda_in_eos_pixels ? "eos_px" : "mm2";
    j["shape"] = std::vector<float>(result.shape.data(), result.shape.data() + result.shape.size());
    j["expression"] = std::vector<float>(result.expression.data(),
                                         result.expression.data() + result.expression.size());
    j["expression_names"] = model.expression_names;
    j["pose"] = {result.pose[0], result.pose[1], result.pose[2]};
    j["scale_px_per_mm"] = result.camera.scale;
    j["landmarks_used"] = result.landmarks_used;
    int counts[3] = {0, 0, 0};
    for (const Correspondence& c : result.correspondences) ++counts[int(c.kind)];
    j["correspondences"] = {
        {"landmark", counts[0]}, {"front_contour", counts[1]}, {"occluding_contour", counts[2]}};
    j["options"] = {{"front_contour", options.front_contour},
                    {"occluding_contour", options.occluding_contour},
                    {"expressions", options.fit_expressions}};
    const FitTimings& t = result.timings_ms;
    j["timings_ms"] = {
        {"camera", t.camera},   {"shape", t.shape},         {"expression", t.expression},
        {"contour", t.contour}, {"occluding", t.occluding}, {"mesh", t.mesh},
        {"total", t.total}};
    return j.dump();
}

}  // namespace facerelight
