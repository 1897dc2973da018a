// Rendering a synthetic case (synthetic_face.h): model face → raster → AOV → relight() → effects.
#include "synthetic_face.h"

#include "photo_effects.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/fit.h>
#include <facerelight/rasterize.h>
#include <facerelight/relight.h>

#include <algorithm>
#include <cmath>
#include <random>

namespace facerelight::accuracy {
namespace {

const char* kRGB[3] = {"R", "G", "B"};
const char* kXYZ[3] = {"X", "Y", "Z"};
constexpr const char* kWorkingSpace = "Linear Rec.709 (sRGB)";

// The case's lighting with exactly the effects it asks for on its directional lights.
Scene with_effects(Scene s, const SyntheticCase& c, bool shadows, bool specular)
{
    for (Light& l : s.lights) {
        if (c.cast) l.color = l.color.cwiseProduct(*c.cast);
        if (l.type != LightType::Directional) continue;
        l.shadows.reset();
        l.specular.reset();
        if (shadows && c.shadows) l.shadows = ShadowEffect{*c.shadows};
        if (specular && c.specular > 0.0f) l.specular = SpecularEffect{c.specular, c.roughness};
    }
    return s;
}

Image render(const Image& aov, const Scene& scene, bool exact)
{
    RelightOptions o;
    o.mode = RelightMode::Albedo;
    o.strength = 1.0f;
    o.feather_px = 0.0f;
    o.exact = exact;
    o.use_key_side = false;
    Image out;
    relight(out, aov, scene, o);
    return out;
}

const float* plane(const Image& im, const std::string& layer, const char* comp)
{
    const Channel* ch = im.find(layer, comp);
    if (!ch) throw Error("synthetic render: missing channel " + layer + "." + comp);
    return ch->data();
}

float percentile(std::vector<float> v, double q)
{
    if (v.empty()) return 0.0f;
    auto nth = v.begin() + std::ptrdiff_t(q * double(v.size() - 1));
    std::nth_element(v.begin(), nth, v.end());
    return *nth;
}

}  // namespace

SyntheticFace render_synthetic_face(const FaceModel& model, const SyntheticCase& c,
                                    const AlbedoTexture& texture)
{
    SyntheticFace f;
    f.spec = c;
    std::mt19937 rng(c.seed);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::normal_distribution<float> G(0.0f, 1.0f);
    auto uniform = [&](float a, float b) { return a + (b - a) * U(rng); };

    // Pose, identity, expression (drawn in a fixed order, so a case's face does not change when
    // an explicit angle is given for another).
    const float ryaw = uniform(-30.0f, 30.0f), rpitch = uniform(-15.0f, 15.0f);
    const float rroll = uniform(-8.0f, 8.0f);
    f.pose =
        Eigen::Vector3f(c.yaw.value_or(ryaw), c.pitch.value_or(rpitch), c.roll.value_or(rroll));
    f.alpha = Eigen::VectorXf::Zero(model.num_components());
    for (int k = 0; k < model.num_components(); ++k) f.alpha[k] = c.shape_sigma * G(rng);
    f.psi = Eigen::VectorXf::Zero(model.num_expressions());
    for (int k = 0; k < 2 && model.num_expressions() > 0; ++k) {
        const int e = int(U(rng) * float(model.num_expressions())) % model.num_expressions();
        f.psi[e] = c.expression * U(rng);
    }
    const Mesh mesh = model_mesh(model, model_shape(model, f.alpha, f.psi));

    // Camera: the face `face_px` tall, its box centred (with a small random offset).
    f.camera.rotation = rotation_from_pose(f.pose[0], f.pose[1], f.pose[2]);
    const Eigen::Matrix3Xf rotated = f.camera.rotation * mesh.vertices;
    const Eigen::Vector3f lo = rotated.rowwise().minCoeff(), hi = rotated.rowwise().maxCoeff();
    f.camera.scale = c.face_px / std::max(1.0f, hi.y() - lo.y());
    const Eigen::Vector3f mid = 0.5f * (lo + hi);
    const float jx = uniform(-0.04f, 0.04f) * float(c.size),
                jy = uniform(-0.04f, 0.04f) * float(c.size);
    f.camera.translation = Eigen::Vector2f(0.5f * float(c.size) - f.camera.scale * mid.x() + jx,
                                           0.5f * float(c.size) + f.camera.scale * mid.y() + jy);

    RasterOptions ro;
    ro.width = ro.height = c.size;
    const RasterResult r = rasterize(mesh, f.camera, ro);
    if (r.bbox.empty()) throw Error(c.name + ": the face covers no pixel");

    // The AOV image the renderer lights: plate, albedo through the uv, the raster's geometry.
    const std::size_t n = std::size_t(c.size) * std::size_t(c.size);
    Image aov(c.size, c.size);
    aov.set_color_space(kWorkingSpace);
    aov.metadata().set_string("facerelight:workingSpace", kWorkingSpace);
    float* rgb[3];
    float* alb[3];
    for (int ch = 0; ch < 3; ++ch) {
        rgb[ch] = aov.add_channel(kRGB[ch], PixelType::Float);
        alb[ch] = aov.add_channel(std::string("albedo.") + kRGB[ch], PixelType::Float);
        aov.add_channel(std::string("shading.") + kRGB[ch], PixelType::Float);
    }
    aov.add_channel("A", PixelType::Half, 1.0f);
    const Eigen::Vector3f tint(uniform(0.8f, 1.1f), uniform(0.8f, 1.1f), uniform(0.8f, 1.1f));
    const Eigen::Vector3f tone = skin_tone(c.tone);
    for (int y = 0; y < c.size; ++y)
        for (int x = 0; x < c.size; ++x) {
            const std::size_t i = r.index(x, y);
            const float ramp = 0.08f + 0.12f * float(x + y) / float(2 * c.size);
            for (int ch = 0; ch < 3; ++ch) rgb[ch][i] = ramp * tint[ch];
            if (r.triangle[i] < 0) continue;
            Eigen::Vector3f a = tone;
            if (c.albedo != AlbedoSource::Flat) {
                const auto& t = mesh.triangles[std::size_t(r.triangle[i])];
                const Eigen::Vector2f uv = r.bary0[i] * mesh.texcoords.col(t[0]) +
                                           r.bary1[i] * mesh.texcoords.col(t[1]) +
                                           r.bary2[i] * mesh.texcoords.col(t[2]);
                a = texture.sample(uv.x(), uv.y());
            }
            for (int ch = 0; ch < 3; ++ch) alb[ch][i] = a[ch];
        }
    const std::vector<float>* geo[3][3] = {{&r.normal_x, &r.normal_y, &r.normal_z},
                                           {&r.position_x, &r.position_y, &r.position_z}};
    for (int ch = 0; ch < 3; ++ch) {
        aov.add_channel(std::string("N.") + kXYZ[ch], PixelType::Float,
                        std::vector<float>(*geo[0][ch]));
        aov.add_channel(std::string("P.") + kXYZ[ch], PixelType::Float,
                        std::vector<float>(*geo[1][ch]));
    }
    aov.add_channel("Z", PixelType::Float, std::vector<float>(r.depth));
    aov.add_channel("mask.A", PixelType::Float, std::vector<float>(r.mask));

    // Render with the renderer of the relight tools; the effect layers from renders without them.
    const Scene lighting = case_lighting(c);
    f.scene = with_effects(lighting, c, true, true);
    Image lit = render(aov, f.scene, c.exact);
    std::vector<float> specular[3], shadow(n, 0.0f);
    if (c.specular > 0.0f) {
        const Image diffuse = render(aov, with_effects(lighting, c, true, false), c.exact);
        for (int ch = 0; ch < 3; ++ch) {
            const float* a = plane(lit, "", kRGB[ch]);
            const float* b = plane(diffuse, "", kRGB[ch]);
            specular[ch].resize(n);
            for (std::size_t i = 0; i < n; ++i) specular[ch][i] = a[i] - b[i];
        }
    } else {
        for (auto& s : specular) s.assign(n, 0.0f);
    }
    if (c.shadows) {
        const Image open = render(aov, with_effects(lighting, c, false, false), c.exact);
        const float* s[3] = {plane(lit, "shading", "R"), plane(lit, "shading", "G"),
                             plane(lit, "shading", "B")};
        const float* o[3] = {plane(open, "shading", "R"), plane(open, "shading", "G"),
                             plane(open, "shading", "B")};
        for (std::size_t i = 0; i < n; ++i) {
            const float ls = 0.2126f * s[0][i] + 0.7152f * s[1][i] + 0.0722f * s[2][i];
            const float lo = 0.2126f * o[0][i] + 0.7152f * o[1][i] + 0.0722f * o[2][i];
            shadow[i] = lo > 1e-6f ? std::clamp(1.0f - ls / lo, 0.0f, 1.0f) : 0.0f;
        }
    }

    // Exposure: the 99th percentile of the face's shading luminance at 1.5 (a light skin's
    // brightest parts near 0.85, a dark skin stays dark).
    {
        std::vector<float> luma;
        const float* R = plane(lit, "shading", "R");
        const float* Gp = plane(lit, "shading", "G");
        const float* B = plane(lit, "shading", "B");
        for (std::size_t i = 0; i < n; ++i)
            if (r.mask[i] > 0.5f) luma.push_back(0.2126f * R[i] + 0.7152f * Gp[i] + 0.0722f * B[i]);
        const float p99 = percentile(luma, 0.99);
        f.exposure = p99 > 1e-6f ? 1.5f / p99 : 1.0f;
    }
    f.light = scene_to_sh(f.scene) * f.exposure;
    for (Light& l : f.scene.lights) l.intensity *= f.exposure;

    // Ground truth.
    f.truth = aov;
    for (int ch = 0; ch < 3; ++ch) {
        const float* lit_rgb = plane(lit, "", kRGB[ch]);
        const float* lit_s = plane(lit, "shading", kRGB[ch]);
        float* t_rgb = f.truth.find("", kRGB[ch])->mutable_data();
        float* t_s = f.truth.find("shading", kRGB[ch])->mutable_data();
        for (std::size_t i = 0; i < n; ++i) {
            t_rgb[i] = lit_rgb[i] * f.exposure;
            t_s[i] = lit_s[i] * f.exposure;
            specular[ch][i] *= f.exposure;
        }
        f.truth.add_channel(std::string("specular.") + kRGB[ch], PixelType::Float,
                            std::move(specular[ch]));
    }
    f.truth.add_channel("shadow.Y", PixelType::Float, std::move(shadow));
    aov::set_sh(f.truth, 1, f.light);

    // Landmarks.
    for (auto& p : f.landmarks) p = Eigen::Vector2f(std::nanf(""), std::nanf(""));
    auto at = [&](int v) { return f.camera.project(mesh.vertices.col(v)); };
    for (const LandmarkVertex& lv : model.landmark_vertices)
        f.landmarks[std::size_t(lv.landmark - 1)] = at(lv.vertex);
    for (std::size_t i = 0; i < model.contour_landmarks_right.size(); ++i)
        if (2 * i < model.model_contour.right.size())
            f.landmarks[std::size_t(model.contour_landmarks_right[i] - 1)] =
                at(model.model_contour.right[2 * i]);
    for (std::size_t i = 0; i < model.contour_landmarks_left.size(); ++i)
        if (2 * i < model.model_contour.left.size())
            f.landmarks[std::size_t(model.contour_landmarks_left[i] - 1)] =
                at(model.model_contour.left[2 * i]);
    // iBUG 61 and 65 (the inner mouth corners) have no model vertex: next to the outer corners.
    auto blend = [&](int dst, int corner, int a, int b) {
        const auto& L = f.landmarks;
        f.landmarks[std::size_t(dst - 1)] = 0.6f * L[std::size_t(corner - 1)] +
                                            0.2f * L[std::size_t(a - 1)] +
                                            0.2f * L[std::size_t(b - 1)];
    };
    blend(61, 49, 62, 68);
    blend(65, 55, 64, 66);
    for (const auto& p : f.landmarks)
        if (!std::isfinite(p.x()) || !std::isfinite(p.y()))
            throw Error(c.name + ": the model's landmark mapping leaves a landmark undefined");
    Metadata& md = f.truth.metadata();
    const Eigen::Matrix<float, 3, 4> m = f.camera.matrix();
    float cam[12];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j) cam[i * 4 + j] = m(i, j);
    md.set_floats("facerelight:camera", cam, 12);
    md.set_floats("facerelight:pose", f.pose.data(), 3);
    std::vector<float> lm;
    for (const auto& p : f.landmarks) {
        lm.push_back(p.x());
        lm.push_back(p.y());
    }
    md.set_floats("facerelight:landmarks", lm);
    md.set_string("facerelight:synthetic", c.description);
    md.set_string("facerelight:albedoSource",
                  c.albedo == AlbedoSource::Flat ? std::string("flat skin tone") : texture.source);

    // The photo: the clean render through the case's effects.
    f.photo = Image(c.size, c.size);
    f.photo.set_color_space(kWorkingSpace);
    float* out[3];
    for (int ch = 0; ch < 3; ++ch) {
        out[ch] = f.photo.add_channel(kRGB[ch], PixelType::Float);
        const float* src = f.truth.find("", kRGB[ch])->data();
        std::copy(src, src + n, out[ch]);
    }
    f.photo.add_channel("A", PixelType::Half, 1.0f);
    EffectOptions e;
    e.saturation = c.saturation;
    e.noise = c.noise;
    e.jpeg = c.jpeg;
    e.seed = c.seed ^ 0x9e3779b9u;
    apply_photo_effects(f.photo, e);
    return f;
}

}  // namespace facerelight::accuracy
