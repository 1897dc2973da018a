// The relight renderer: runs the passes plan_relight() asks for (relight.h has the model).
#include "relight/cast_shadows.h"
#include "relight/composite.h"
#include "relight/face_frame.h"
#include "relight/face_matte.h"
#include "relight/face_sample.h"
#include "relight/shade_lights.h"
#include "relight/soft_light.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/relight.h>

#include <chrono>
#include <cmath>
#include <map>

namespace facerelight {

using namespace relight_detail;

namespace {

class Stopwatch {
public:
    Stopwatch() : m_start(std::chrono::steady_clock::now()) {}
    double ms() const
    {
        return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - m_start)
            .count();
    }

private:
    std::chrono::steady_clock::time_point m_start;
};

// A light the planner may collapse into SH-9 once measured on the face (plan_relight.cpp).
bool has_sh9_candidate(const Scene& scene)
{
    for (const Light& l : scene.lights)
        if (l.type == LightType::Directional && !l.shadows && !l.specular) return true;
    return false;
}

bool needs_position(const Scene& scene)
{
    for (const Light& l : scene.lights)
        if (l.type == LightType::Point || l.shadows) return true;
    return false;
}

ExactLight prepare_light(const Light& l, const FaceFrame& frame, const Eigen::Matrix3f& to_working,
                         float gain)
{
    ExactLight e;
    e.type = l.type;
    e.direction = l.direction.normalized();
    e.position = l.position;
    e.centre_distance2 = std::max(1e-6f, (l.position - frame.centre).squaredNorm());
    e.rgb = to_working * (l.color * (l.intensity * gain));
    e.wrap = l.wrap;
    e.disc_sin = float(disc_radius(l.size_deg).sin);
    if (l.specular) e.specular = *l.specular;
    return e;
}

// The SH-9 of lights `which` of the scene in the working space, × gain.
ShLight sh_of(const Scene& scene, const std::vector<int>& which, const FaceFrame& frame,
              const Eigen::Matrix3f& to_working, float gain)
{
    ShLight sum;
    for (int i : which) sum += light_to_sh(scene.lights[std::size_t(i)], frame.centre);
    return sh_color_transform(sum, to_working) * gain;
}

float* writable(Image& image, const std::string& layer, const char* comp, PixelType type)
{
    if (Channel* c = image.find(layer, comp)) return c->mutable_data();
    return image.add_channel(layer.empty() ? std::string(comp) : layer + "." + comp, type);
}

// match_exposure: the gain that brings the 98th percentile of the new diffuse luminance over the
// face (mask > 0.5), as rendered (exact lights and shadows included), to that of the source
// shading. Exposing for the highlights keeps a rim or split light dark where it should be, where
// matching the mean would lift its fill.
float exposure_match_gain(const FaceFrame& frame, const ShadingBuffers& buffers)
{
    const aov::FaceLayers& L = frame.layers;
    std::vector<float> old_luma, new_luma;
    for (int j = 0; j < frame.height; ++j)
        for (int i = 0; i < frame.width; ++i) {
            const std::size_t g = frame.global(i, j);
            if (!(L.mask[g] > 0.5f) || !frame.on_face(g)) continue;
            const std::size_t l = std::size_t(j) * std::size_t(frame.width) + std::size_t(i);
            new_luma.push_back(0.2126f * buffers.shading[0][l] + 0.7152f * buffers.shading[1][l] +
                               0.0722f * buffers.shading[2][l]);
            old_luma.push_back(0.2126f * L.shading[0][g] + 0.7152f * L.shading[1][g] +
                               0.0722f * L.shading[2][g]);
        }
    if (new_luma.empty()) return 1.0f;
    auto p98 = [](std::vector<float>& v) {
        auto nth = v.begin() + std::ptrdiff_t(0.98 * double(v.size() - 1));
        std::nth_element(v.begin(), nth, v.end());
        return *nth;
    };
    const float o = p98(old_luma), n = p98(new_luma);
    // A light that leaves the face (nearly) black cannot be matched: keep it as given.
    if (!(o > 0.0f) || !(n > 1e-3f * o) || !std::isfinite(o / n)) return 1.0f;
    return o / n;
}

}  // namespace

RelightResult relight(Image& dst, const Image& src, const Scene& scene_in,
                      const RelightOptions& options)
{
    const std::string file = aov::display_name(src);
    // Validates the options first (the rule is measured below, on this face's normals).
    plan_relight(scene_in, options, FaceSample{{Eigen::Vector3f(0.0f, 0.0f, 1.0f)}, {}});
    const int faces = aov::face_count(src);
    if (faces == 0)
        throw Error(file +
                    ": no face layers (N.X, N.Y, N.Z) - is this a facerelight AOV file? "
                    "(make one with --decompose)");
    if (options.face > faces)
        throw Error(file + ": face " + std::to_string(options.face) + " asked, the image has " +
                    std::to_string(faces));
    const int face = options.face;
    unsigned required = aov::kBeauty | aov::kAlbedo | aov::kShading | aov::kNormals | aov::kMask;
    if (needs_position(scene_in)) required |= aov::kPosition;
    const aov::FaceLayers layers = aov::face_layers(src, face, required);

    RelightResult result;
    // matte: runs first, everything else needs the face's box and centre.
    Stopwatch matte_clock;
    FaceFrame frame = measure_face(src, layers, face);
    // The normals the planner measures SH-9 on, when it has a light to measure.
    const FaceSample sample = has_sh9_candidate(scene_in)
                                  ? sample_face(frame)
                                  : FaceSample{{Eigen::Vector3f(0.0f, 0.0f, 1.0f)}, frame.centre};
    const float feather = options.feather_px < 0.0f ? default_feather(frame) : options.feather_px;
    grow_frame(frame, 2 * feather_radius(feather) + 2);
    const std::vector<float> weight = face_weight(frame, feather);
    const std::vector<float> albedo_weight =
        layers.matte ? albedo_mode_weight(frame) : std::vector<float>();
    const double matte_ms = matte_clock.ms();
    result.feather_px = feather;

    // The lighting as it falls on this face: broad/short from the pose, then the view-axis turn.
    Scene scene = scene_in;
    if (options.use_key_side && scene.key_side) {
        std::optional<float> yaw;
        if (auto pose = aov::get_pose(src, face)) yaw = (*pose)[0];
        KeySideResult ks = apply_key_side(scene, yaw, frame.centre.x());
        scene = std::move(ks.scene);
        (ks.ambiguous ? result.warnings : result.notes).push_back(ks.note);
    }
    if (options.rotate_deg != 0.0f)
        scene = rotate_scene(scene, options.rotate_deg, frame.centre.head<2>());
    result.plan = plan_relight(scene, options, sample);

    const Eigen::Matrix3f& M = options.style_to_working;
    const float gain = std::exp2(options.exposure);
    std::map<int, ExactLight> exact;
    for (const RelightPass& p : result.plan.passes)
        if (p.kind == PassKind::DiffuseExact || p.kind == PassKind::CollapseCheck)
            for (int i : p.lights)
                exact[i] = prepare_light(scene.lights[std::size_t(i)], frame, M, gain);

    ShadingBuffers buffers;
    for (auto& s : buffers.shading) s.assign(frame.local_count(), 0.0f);
    if (result.plan.has(PassKind::Specular))
        for (auto& s : buffers.specular) s.assign(frame.local_count(), 0.0f);
    std::map<int, std::vector<float>> visibility;
    auto vis_of = [&](int i) -> const float* {
        auto it = visibility.find(i);
        return it == visibility.end() ? nullptr : it->second.data();
    };

    // In place when dst is src: the planes the composite writes (R, G, B, the face's shading)
    // are then not copied, unless another Image shares them (copy-on-write, image.h). Every
    // check that can fail has run by then: the composite is the last pass.
    Image copy;
    if (&dst != &src) copy = src;
    Image& out = &dst == &src ? dst : copy;
    for (RelightPass& pass : result.plan.passes) {
        Stopwatch clock;
        switch (pass.kind) {
            case PassKind::Matte:
                pass.milliseconds = matte_ms;
                continue;
            case PassKind::Shadow: {
                const int i = pass.lights.front();
                visibility[i] = cast_shadows(frame, exact.at(i),
                                             scene.lights[std::size_t(i)].shadows->softness_px);
                break;
            }
            case PassKind::DiffuseSh:
                shade_sh(buffers, frame, sh_of(scene, pass.lights, frame, M, gain));
                break;
            case PassKind::DiffuseExact: {
                std::vector<ExactLight> lights;
                std::vector<const float*> vis;
                for (int i : pass.lights) {
                    lights.push_back(exact.at(i));
                    vis.push_back(vis_of(i));
                }
                const ShLight sh = sh_of(scene, pass.sh_lights, frame, M, gain);
                shade_exact(buffers, frame, lights, vis, pass.sh_lights.empty() ? nullptr : &sh);
                break;
            }
            case PassKind::Specular: {
                const int i = pass.lights.front();
                shade_specular(buffers, frame, exact.at(i), vis_of(i));
                break;
            }
            case PassKind::CollapseCheck: {
                std::vector<ExactLight> lights;
                for (int i : pass.lights) lights.push_back(exact.at(i));
                result.collapse =
                    collapse_error(frame, sh_of(scene, pass.lights, frame, M, gain), lights);
                break;
            }
            case PassKind::Composite: {
                if (options.match_exposure) {
                    result.exposure_gain = exposure_match_gain(frame, buffers);
                    for (auto* set : {&buffers.shading, &buffers.specular})
                        for (auto& plane : *set)
                            for (float& v : plane) v *= result.exposure_gain;
                }
                const std::string shading = aov::layer_prefix(face) + "shading";
                float* const rgb[3] = {writable(out, "", "R", PixelType::Half),
                                       writable(out, "", "G", PixelType::Half),
                                       writable(out, "", "B", PixelType::Half)};
                float* const sh[3] = {writable(out, shading, "R", PixelType::Half),
                                      writable(out, shading, "G", PixelType::Half),
                                      writable(out, shading, "B", PixelType::Half)};
                CompositeInputs in;
                in.frame = &frame;
                in.light = &buffers;
                in.weight = &weight;
                in.albedo_weight = albedo_weight.empty() ? nullptr : &albedo_weight;
                in.mode = result.plan.mode;
                in.strength = result.plan.strength;
                in.ratio_guard = options.ratio_guard;
                composite(rgb, sh, in);
                break;
            }
        }
        pass.milliseconds = clock.ms();
    }

    // facerelight:sh of the face: the whole rig's SH, mixed with the old one by the strength.
    std::vector<int> all(scene.lights.size());
    for (std::size_t i = 0; i < all.size(); ++i) all[i] = int(i);
    const ShLight fresh = sh_of(scene, all, frame, M, gain * result.exposure_gain);
    const float t = result.plan.strength;
    ShLight mixed = fresh;
    if (src.metadata().contains(aov::attribute(face, "sh"))) {
        const ShLight old = aov::get_sh(src, face);
        for (std::size_t k = 0; k < 27; ++k) mixed.c[k] = (1.0f - t) * old.c[k] + t * fresh.c[k];
    } else if (t < 1.0f) {
        result.notes.push_back("no " + aov::attribute(face, "sh") +
                               " in the input: the new one is the new lighting, unmixed");
    }
    result.light = mixed;
    aov::set_sh(out, face, mixed);
    out.metadata().set_string(aov::attribute(face, "relitWith"),
                              scene_in.name.empty() ? std::string("scene") : scene_in.name);
    if (&dst != &src) dst = std::move(copy);
    return result;
}

}  // namespace facerelight
