// The planner: which passes a scene needs (relight.h lists them and the collapse rule).
#include <facerelight/error.h>
#include <facerelight/relight.h>

#include <cctype>
#include <cmath>
#include <cstdio>

namespace facerelight {
namespace {

// SH-9 carries a directional light when its RMS error on camera-facing normals is at most this
// fraction of the light's mean contribution there. The absolute error is nearly the same for every
// direction (RMS ≈ 0.036); the contribution falls as the light moves behind the face: ~5% for a
// frontal light, 17% at 90° to the side, 33% at 110°, > 100% for a rim at 135°.
constexpr double kCarryRatio = 0.25;

std::string lower(std::string s)
{
    for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
    return s;
}

// A pass-name label for light i: its name (spaces → '_'), else "light<i+1>". A name containing
// "shadow" or "specular" would put those words into other passes' names (DESIGN §6 keeps them for
// shadow and specular passes only), so such names fall back to the index.
std::string light_label(const Scene& scene, std::size_t i)
{
    std::string name = scene.lights[i].name;
    for (char& c : name)
        if (std::isspace(static_cast<unsigned char>(c)) || c == ':') c = '_';
    const std::string l = lower(name);
    if (name.empty() || l.find("shadow") != std::string::npos ||
        l.find("specular") != std::string::npos)
        return "light" + std::to_string(i + 1);
    return name;
}

std::string percent(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.0f%%", v * 100.0);
    return buf;
}

}  // namespace

const char* to_string(PassKind kind)
{
    switch (kind) {
        case PassKind::Matte:
            return "matte";
        case PassKind::Shadow:
            return "shadow";
        case PassKind::DiffuseSh:
            return "diffuse-sh";
        case PassKind::DiffuseExact:
            return "diffuse-exact";
        case PassKind::Specular:
            return "specular";
        case PassKind::CollapseCheck:
            return "collapse-check";
        case PassKind::Composite:
            return "composite";
    }
    return "?";
}

RelightPlan plan_relight(const Scene& scene, const RelightOptions& options)
{
    const std::string who =
        scene.name.empty() ? std::string("scene") : "scene '" + scene.name + "'";
    if (scene.lights.empty()) throw Error(who + " has no lights");
    RelightPlan plan;
    plan.mode = options.mode.value_or(scene.mode.value_or(RelightMode::Albedo));
    plan.strength = options.strength.value_or(scene.strength.value_or(1.0f));
    if (!(plan.strength >= 0.0f && plan.strength <= 1.0f))
        throw Error("relight: strength must be in [0, 1], got " + std::to_string(plan.strength));
    if (!std::isfinite(options.exposure) || std::fabs(options.exposure) > 64.0f)
        throw Error("relight: exposure must be a finite number of stops in [-64, 64]");
    if (!std::isfinite(options.rotate_deg)) throw Error("relight: rotate must be finite");
    if (!std::isfinite(options.feather_px) || options.feather_px > 1000.0f)
        throw Error("relight: feather must be at most 1000 px");
    if (!(options.ratio_guard > 0.0f) || !std::isfinite(options.ratio_guard))
        throw Error("relight: ratio guard must be a finite number > 0");
    if (options.face < 1) throw Error("relight: face must be >= 1");
    if (!options.style_to_working.allFinite())
        throw Error("relight: the colour matrix must be finite");

    plan.passes.push_back({PassKind::Matte,
                           "matte",
                           "face box, centre and size; blend weight = mask eroded then blurred "
                           "inward by the feather",
                           {},
                           0.0});

    std::vector<int> collapsed, exact, would_collapse;
    std::vector<std::string> exact_why(scene.lights.size());
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        const int idx = int(i);
        if (l.type == LightType::Sh || l.type == LightType::Env) {
            collapsed.push_back(idx);
            continue;
        }
        if (l.type == LightType::Point) {
            exact.push_back(idx);
            exact_why[i] = "a point light (its direction changes per pixel)";
            continue;
        }
        if (l.shadows || l.specular || l.wrap > 0.0f) {
            exact.push_back(idx);
            exact_why[i] = l.shadows    ? "it casts shadows"
                           : l.wrap > 0 ? "it has wrap"
                                        : "it has specular";
            continue;
        }
        const Sh9Error e = sh9_directional_error(l.direction);
        const double ratio = e.mean_exact > 0.0 ? e.rms / e.mean_exact : 1e9;
        if (ratio > kCarryRatio) {
            exact.push_back(idx);
            exact_why[i] = "SH-9 cannot carry it (from behind: its SH-9 error is " +
                           (ratio > 99.0 ? std::string("> 9900%") : percent(ratio)) +
                           " of its light on camera-facing normals)";
        } else if (options.exact) {
            exact.push_back(idx);
            would_collapse.push_back(idx);
            exact_why[i] = "exact=1 (SH-9 would carry it: error " + percent(ratio) + ")";
        } else {
            collapsed.push_back(idx);
        }
    }

    for (int i : exact)
        if (scene.lights[std::size_t(i)].shadows)
            plan.passes.push_back({PassKind::Shadow,
                                   "shadow:" + light_label(scene, std::size_t(i)),
                                   "cast shadows of this light: ray-march of the P.Z heightfield, "
                                   "softened by its softness",
                                   {i},
                                   0.0});
    if (!collapsed.empty()) {
        std::string list;
        for (int i : collapsed)
            list += (list.empty() ? "" : ", ") + light_label(scene, std::size_t(i));
        plan.passes.push_back({PassKind::DiffuseSh, "diffuse-sh",
                               "one SH-9 evaluation per pixel for " + list, collapsed, 0.0});
    }
    for (int i : exact)
        plan.passes.push_back({PassKind::DiffuseExact,
                               "diffuse-exact:" + light_label(scene, std::size_t(i)),
                               std::string("exact diffuse term of this ") +
                                   to_string(scene.lights[std::size_t(i)].type) +
                                   " light: " + exact_why[std::size_t(i)],
                               {i},
                               0.0});
    for (int i : exact)
        if (scene.lights[std::size_t(i)].specular)
            plan.passes.push_back({PassKind::Specular,
                                   "specular:" + light_label(scene, std::size_t(i)),
                                   "GGX specular lobe of this light (view +z)",
                                   {i},
                                   0.0});
    if (!would_collapse.empty())
        plan.passes.push_back({PassKind::CollapseCheck, "collapse-check",
                               "difference between the exact shading and its SH-9 collapse for "
                               "the lights exact=1 kept exact",
                               would_collapse, 0.0});
    plan.passes.push_back({PassKind::Composite,
                           "composite",
                           std::string(to_string(plan.mode)) + " mode, strength " +
                               std::to_string(plan.strength).substr(0, 4) +
                               ": relit face over the plate with the blend weight",
                           {},
                           0.0});
    return plan;
}

}  // namespace facerelight
