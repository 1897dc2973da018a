// Scoring the pipeline on synthetic faces (synthetic_eval.h).
#include "synthetic_eval.h"

#include "accuracy_metrics.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/landmarks.h>

#include <nlohmann/json.hpp>

#include <cmath>

namespace facerelight::accuracy {
namespace {

const char* kRGB[3] = {"R", "G", "B"};
const char* kXYZ[3] = {"X", "Y", "Z"};

RelightOptions protocol(RelightOptions o)
{
    o.mode = RelightMode::Albedo;
    o.strength = 1.0f;
    o.feather_px = 0.0f;
    o.match_exposure = false;
    o.use_key_side = false;
    return o;
}

struct Planes {
    const float* p[3];
};
Planes planes(const Image& im, const std::string& layer, const char* const comp[3])
{
    Planes out;
    for (int c = 0; c < 3; ++c) {
        const Channel* ch = im.find(layer, comp[c]);
        if (!ch) throw Error(aov::display_name(im) + ": no " + layer + "." + comp[c]);
        out.p[c] = ch->data();
    }
    return out;
}

double total_ms(const Image& aov)
{
    const auto fit = aov.metadata().get_string("facerelight:fit");
    if (!fit) return 0.0;
    return nlohmann::json::parse(*fit).at("timings_ms").value("total", 0.0);
}

}  // namespace

std::vector<Scene> synthetic_targets(std::optional<float> shadow_softness)
{
    const float dirs[4][2] = {{30, 20}, {-45, 10}, {60, 35}, {-15, -20}};
    std::vector<Scene> out;
    for (const auto& d : dirs) {
        Scene s;
        s.name = "target";
        Light key;
        key.type = LightType::Directional;
        key.name = "key";
        key.direction = direction_from_azimuth_elevation(d[0], d[1]);
        if (shadow_softness) key.shadows = ShadowEffect{*shadow_softness};
        s.lights.push_back(key);
        Light amb;
        amb.type = LightType::Sh;
        amb.name = "ambient";
        for (int c = 0; c < 3; ++c) amb.sh.at(c, 0) = 0.1f / kShK0;
        s.lights.push_back(amb);
        out.push_back(s);
    }
    return out;
}

SyntheticSet make_synthetic_set(std::vector<SyntheticFace> faces, const std::string& scratch)
{
    SyntheticSet set;
    set.faces = std::move(faces);
    set.targets = synthetic_targets(2.0f);
    RelightOptions ro = protocol({});
    ro.exact = true;
    for (const SyntheticFace& f : set.faces) {
        const std::string pts = scratch + "/" + f.spec.name + ".pts";
        write_pts(pts, f.landmarks, 1);
        set.pts_files.push_back(pts);
        std::vector<Image> relit;
        for (const Scene& t : set.targets) {
            Image out;
            relight(out, f.truth, t, ro);
            relit.push_back(std::move(out));
        }
        set.truth_relit.push_back(std::move(relit));
    }
    return set;
}

SyntheticErrors evaluate_synthetic(const Decomposer& decomposer, const ColorConfig& color,
                                   const SyntheticSet& set, const DecomposeOptions& options,
                                   const RelightOptions& relight_options,
                                   std::optional<float> shadow_softness)
{
    SyntheticErrors out;
    const RelightOptions ro = protocol(relight_options);
    const std::vector<Scene> targets = synthetic_targets(shadow_softness);
    for (std::size_t f = 0; f < set.faces.size(); ++f) {
        const SyntheticFace& face = set.faces[f];
        SyntheticScore s;
        Image aov;
        try {
            aov = decomposer.decompose(face.photo, color, options);
            s.detected = true;
        } catch (const Error&) {
            DecomposeOptions given = options;
            given.landmarks_file = set.pts_files[f];
            given.landmarks_base = 1;
            aov = decomposer.decompose(face.photo, color, given);
        }
        s.total_ms = total_ms(aov);
        const std::size_t n = aov.pixel_count();
        const float* est_mask = aov.find("mask.A")->data();
        const float* true_mask = face.truth.find("mask.A")->data();
        std::vector<float> mask(n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) mask[i] = est_mask[i] > 0.5f && true_mask[i] > 0.5f;

        const AngleStats a =
            normal_error(planes(aov, "N", kXYZ).p, planes(face.truth, "N", kXYZ).p, mask.data(), n);
        s.normal_mean = a.mean;
        s.normal_median = a.median;
        s.albedo = si_rmse_rgb(planes(aov, "albedo", kRGB).p, planes(face.truth, "albedo", kRGB).p,
                               mask.data(), n);
        s.sh = sh_error(aov::get_sh(aov, 1), face.light);
        double relit = 0;
        for (std::size_t t = 0; t < targets.size(); ++t) {
            Image est;
            relight(est, aov, targets[t], ro);
            relit += si_rmse_rgb(planes(est, "", kRGB).p, planes(set.truth_relit[f][t], "", kRGB).p,
                                 mask.data(), n);
        }
        s.relit = relit / double(targets.size());
        out.faces.push_back(s);
        out.detected += s.detected ? 1 : 0;
    }
    const double k = out.faces.empty() ? 1.0 : double(out.faces.size());
    for (const SyntheticScore& s : out.faces) {
        out.mean.normal_mean += s.normal_mean / k;
        out.mean.normal_median += s.normal_median / k;
        out.mean.albedo += s.albedo / k;
        out.mean.sh += s.sh / k;
        out.mean.relit += s.relit / k;
        out.mean.total_ms += s.total_ms / k;
    }
    out.mean.detected = out.detected == int(out.faces.size());
    return out;
}

}  // namespace facerelight::accuracy
