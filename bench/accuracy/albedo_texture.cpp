// Albedo textures in the face model's uv space (albedo_texture.h).
#include "albedo_texture.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/rasterize.h>

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <random>

namespace facerelight::accuracy {
namespace {

// Smooth value noise over [0, 1]²: a `cells` × `cells` lattice of N(0, 1) values, interpolated
// with smoothstep weights (periodic, so the texture has no seam at the lattice's edge).
class ValueNoise {
public:
    ValueNoise(int cells, std::mt19937& rng) : m_cells(cells), m_v(std::size_t(cells * cells))
    {
        std::normal_distribution<float> g(0.0f, 1.0f);
        for (float& v : m_v) v = g(rng);
    }
    float at(float u, float v) const
    {
        const float x = u * float(m_cells), y = v * float(m_cells);
        const int i = int(std::floor(x)), j = int(std::floor(y));
        const float fx = smooth(x - float(i)), fy = smooth(y - float(j));
        auto L = [&](int a, int b) {
            a = ((a % m_cells) + m_cells) % m_cells;
            b = ((b % m_cells) + m_cells) % m_cells;
            return m_v[std::size_t(b * m_cells + a)];
        };
        return (1 - fy) * ((1 - fx) * L(i, j) + fx * L(i + 1, j)) +
               fy * ((1 - fx) * L(i, j + 1) + fx * L(i + 1, j + 1));
    }

private:
    static float smooth(float t) { return t * t * (3.0f - 2.0f * t); }
    int m_cells;
    std::vector<float> m_v;
};

Eigen::Vector2f landmark_uv(const FaceModel& model, int ibug)
{
    for (const LandmarkVertex& lv : model.landmark_vertices)
        if (lv.landmark == ibug) return model.texcoords.col(lv.vertex);
    return Eigen::Vector2f(std::nanf(""), std::nanf(""));
}

bool inside_polygon(const std::vector<Eigen::Vector2f>& poly, const Eigen::Vector2f& p)
{
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
        const Eigen::Vector2f& a = poly[i];
        const Eigen::Vector2f& b = poly[j];
        if ((a.y() > p.y()) != (b.y() > p.y()) &&
            p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x())
            in = !in;
    }
    return in;
}

float distance_to_polyline(const std::vector<Eigen::Vector2f>& line, const Eigen::Vector2f& p)
{
    float best = 1e30f;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
        const Eigen::Vector2f d = line[i + 1] - line[i];
        const float t =
            std::clamp((p - line[i]).dot(d) / std::max(1e-12f, d.squaredNorm()), 0.f, 1.f);
        best = std::min(best, (line[i] + t * d - p).norm());
    }
    return best;
}

std::vector<Eigen::Vector2f> landmark_polygon(const FaceModel& model, int first, int last)
{
    std::vector<Eigen::Vector2f> out;
    for (int n = first; n <= last; ++n) {
        const Eigen::Vector2f uv = landmark_uv(model, n);
        if (std::isfinite(uv.x())) out.push_back(uv);
    }
    return out;
}

}  // namespace

Eigen::Vector3f AlbedoTexture::sample(float u, float v) const
{
    const float x = std::clamp(u * float(width) - 0.5f, 0.0f, float(width - 1));
    const float y = std::clamp(v * float(height) - 0.5f, 0.0f, float(height - 1));
    const int i = std::min(int(x), width - 2 < 0 ? 0 : width - 2);
    const int j = std::min(int(y), height - 2 < 0 ? 0 : height - 2);
    const float fx = x - float(i), fy = y - float(j);
    const int i1 = std::min(i + 1, width - 1), j1 = std::min(j + 1, height - 1);
    Eigen::Vector3f out;
    for (int c = 0; c < 3; ++c) {
        const std::vector<float>& t = rgb[std::size_t(c)];
        auto T = [&](int a, int b) {
            return t[std::size_t(b) * std::size_t(width) + std::size_t(a)];
        };
        out[c] = (1 - fy) * ((1 - fx) * T(i, j) + fx * T(i1, j)) +
                 fy * ((1 - fx) * T(i, j1) + fx * T(i1, j1));
    }
    return out;
}

Eigen::Vector3f skin_tone(int index)
{
    // Linear Rec.709 diffuse albedo of light, medium and dark skin (in the range of measured
    // skin reflectance; the darkest keeps its red bias).
    switch (((index % 3) + 3) % 3) {
        case 0:
            return {0.56f, 0.38f, 0.29f};
        case 1:
            return {0.40f, 0.25f, 0.17f};
        default:
            return {0.17f, 0.10f, 0.07f};
    }
}

AlbedoTexture procedural_skin_texture(const FaceModel& model, const SkinTextureOptions& o)
{
    if (model.texcoords.cols() != model.num_vertices())
        throw Error("the face model has no per-vertex texture coordinates");
    AlbedoTexture t;
    t.width = t.height = o.size;
    t.source = "procedural skin (seed " + std::to_string(o.seed) + ")";
    const std::size_t n = std::size_t(o.size) * std::size_t(o.size);
    for (auto& plane : t.rgb) plane.assign(n, 0.0f);
    std::mt19937 rng(o.seed);
    const ValueNoise coarse(6, rng), medium(17, rng), fine(61, rng), pores(211, rng);

    // Feature placement from the uv of the landmark vertices (iBUG numbers, 1-based).
    const std::vector<Eigen::Vector2f> lips = landmark_polygon(model, 49, 60);
    const std::vector<Eigen::Vector2f> brow_r = landmark_polygon(model, 18, 22);
    const std::vector<Eigen::Vector2f> brow_l = landmark_polygon(model, 23, 27);
    const std::vector<Eigen::Vector2f> eye_r = landmark_polygon(model, 37, 42);
    const std::vector<Eigen::Vector2f> eye_l = landmark_polygon(model, 43, 48);
    auto centroid = [](const std::vector<Eigen::Vector2f>& p) {
        Eigen::Vector2f c = Eigen::Vector2f::Zero();
        for (const auto& q : p) c += q;
        return p.empty() ? c : Eigen::Vector2f(c / float(p.size()));
    };
    const Eigen::Vector2f mouth = centroid(lips);
    const Eigen::Vector2f cheek_r = 0.5f * (centroid(eye_r) + mouth) + Eigen::Vector2f(-0.06f, 0);
    const Eigen::Vector2f cheek_l = 0.5f * (centroid(eye_l) + mouth) + Eigen::Vector2f(0.06f, 0);
    const float eye_radius =
        0.5f * std::max(0.01f, (eye_r.empty() ? 0.04f : (eye_r.front() - eye_r[3]).norm()));

    // Freckles: small dark dots at random places.
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    std::vector<Eigen::Vector3f> dots;  // u, v, radius (uv units)
    const int ndots = int(o.freckles * 900.0f);
    for (int k = 0; k < ndots; ++k)
        dots.emplace_back(U(rng), U(rng), (0.8f + 1.5f * U(rng)) / float(o.size));

    for (int j = 0; j < o.size; ++j)
        for (int i = 0; i < o.size; ++i) {
            const Eigen::Vector2f p((float(i) + 0.5f) / float(o.size),
                                    (float(j) + 0.5f) / float(o.size));
            Eigen::Vector3f a = o.tone;
            const float blotch = o.blotch_amplitude *
                                 (0.6f * coarse.at(p.x(), p.y()) + 0.3f * medium.at(p.x(), p.y()) +
                                  0.1f * fine.at(p.x(), p.y()));
            a *= std::exp(blotch);
            a *= 1.0f + 0.03f * pores.at(p.x(), p.y());
            for (const Eigen::Vector2f& c : {cheek_r, cheek_l}) {
                const float w = std::exp(-(p - c).squaredNorm() / (2.0f * 0.045f * 0.045f));
                a = a.cwiseProduct(
                    Eigen::Vector3f(1.0f + 0.10f * w, 1.0f - 0.08f * w, 1.0f - 0.06f * w));
            }
            if (lips.size() >= 3 && inside_polygon(lips, p))
                a = a.cwiseProduct(Eigen::Vector3f(0.95f, 0.62f, 0.66f));
            for (const auto* brow : {&brow_r, &brow_l})
                if (brow->size() >= 2) {
                    const float d = distance_to_polyline(*brow, p);
                    const float w = std::clamp(1.5f - d / 0.008f, 0.0f, 1.0f);
                    a *= 1.0f - 0.7f * w;
                }
            for (const auto* eye : {&eye_r, &eye_l})
                if (eye->size() >= 3) {
                    const Eigen::Vector2f c = centroid(*eye);
                    if (inside_polygon(*eye, p))
                        a = (p - c).norm() < 0.55f * eye_radius
                                ? Eigen::Vector3f(0.05f, 0.035f, 0.025f)
                                : Eigen::Vector3f(0.55f, 0.5f, 0.47f);
                }
            for (const Eigen::Vector3f& d : dots) {
                const float dist = (p - d.head<2>()).norm();
                if (dist < d.z()) a *= 0.8f;
            }
            const std::size_t k = std::size_t(j) * std::size_t(o.size) + std::size_t(i);
            for (int c = 0; c < 3; ++c) t.rgb[std::size_t(c)][k] = std::clamp(a[c], 0.01f, 0.95f);
        }
    return t;
}

FittedFace fitted_face(const Image& aov, const FaceModel& model)
{
    const std::string name = aov::display_name(aov);
    const auto fit = aov.metadata().get_string(aov::attribute(1, "fit"));
    const auto cam = aov.metadata().get_floats(aov::attribute(1, "camera"));
    if (!fit || !cam || cam->size() != 12) throw Error(name + ": no facerelight:fit / camera");
    const nlohmann::json j = nlohmann::json::parse(*fit);
    const std::vector<float> alpha = j.at("shape").get<std::vector<float>>();
    const std::vector<float> psi = j.at("expression").get<std::vector<float>>();
    const Eigen::VectorXf a = Eigen::Map<const Eigen::VectorXf>(alpha.data(), long(alpha.size()));
    const Eigen::VectorXf e = Eigen::Map<const Eigen::VectorXf>(psi.data(), long(psi.size()));
    FittedFace f;
    f.mesh = model_mesh(model, model_shape(model, a, e));
    const auto& m = *cam;
    const Eigen::Vector3f r0(m[0], m[1], m[2]), r1(m[4], m[5], m[6]), r2(m[8], m[9], m[10]);
    const float s = r0.norm();
    if (!(s > 0.0f)) throw Error(name + ": facerelight:camera has scale 0");
    f.camera.scale = s;
    f.camera.rotation.row(0) = r0 / s;
    f.camera.rotation.row(1) = -r1 / s;
    f.camera.rotation.row(2) = r2 / s;
    f.camera.translation = Eigen::Vector2f(m[3], m[7]);
    return f;
}

AlbedoTexture bake_albedo_texture(const Image& aov, const Mesh& mesh, const Camera& camera,
                                  int size, float min_confidence)
{
    const std::string name = aov::display_name(aov);
    if (mesh.texcoords.cols() != mesh.vertices.cols())
        throw Error(name + ": the mesh has no per-vertex texture coordinates");
    const aov::FaceLayers L =
        aov::face_layers(aov, 1, aov::kAlbedo | aov::kMask | aov::kConfidence);
    RasterOptions ro;
    ro.width = aov.width();
    ro.height = aov.height();
    ro.coverage_samples = 1;
    const RasterResult r = rasterize(mesh, camera, ro);

    const std::size_t n = std::size_t(size) * std::size_t(size);
    std::array<std::vector<double>, 3> sum;
    for (auto& s : sum) s.assign(n, 0.0);
    std::vector<double> weight(n, 0.0);
    for (std::size_t p = 0; p < aov.pixel_count(); ++p) {
        const int tri = r.triangle[p];
        if (tri < 0 || !(L.mask[p] >= 0.99f) || !(L.confidence[p] >= min_confidence)) continue;
        const auto& t = mesh.triangles[std::size_t(tri)];
        const Eigen::Vector2f uv = r.bary0[p] * mesh.texcoords.col(t[0]) +
                                   r.bary1[p] * mesh.texcoords.col(t[1]) +
                                   r.bary2[p] * mesh.texcoords.col(t[2]);
        const int i = std::clamp(int(uv.x() * float(size)), 0, size - 1);
        const int j = std::clamp(int(uv.y() * float(size)), 0, size - 1);
        const std::size_t k = std::size_t(j) * std::size_t(size) + std::size_t(i);
        for (int c = 0; c < 3; ++c) sum[std::size_t(c)][k] += L.albedo[c][p];
        weight[k] += 1.0;
    }
    // Unseen texels take their mirror image (the SFM's uv layout is symmetric about u = 0.5).
    for (int j = 0; j < size; ++j)
        for (int i = 0; i < size; ++i) {
            const std::size_t k = std::size_t(j) * std::size_t(size) + std::size_t(i);
            const std::size_t m = std::size_t(j) * std::size_t(size) + std::size_t(size - 1 - i);
            if (weight[k] == 0.0 && weight[m] > 0.0) {
                // Counts as seen, with a small weight in the pull step.
                for (int c = 0; c < 3; ++c)
                    sum[std::size_t(c)][k] = 1e-3 * sum[std::size_t(c)][m] / weight[m];
                weight[k] = 1e-3;
            }
        }
    // Pull-push: average 2×2 blocks up to 1×1, then fill unseen texels from the coarser level.
    struct Level {
        int size;
        std::array<std::vector<double>, 3> sum;
        std::vector<double> weight;
    };
    std::vector<Level> levels;
    levels.push_back({size, sum, weight});
    while (levels.back().size > 1) {
        const Level& f = levels.back();
        Level c;
        c.size = (f.size + 1) / 2;
        const std::size_t cn = std::size_t(c.size) * std::size_t(c.size);
        for (auto& s : c.sum) s.assign(cn, 0.0);
        c.weight.assign(cn, 0.0);
        for (int j = 0; j < f.size; ++j)
            for (int i = 0; i < f.size; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(f.size) + std::size_t(i);
                const std::size_t q = std::size_t(j / 2) * std::size_t(c.size) + std::size_t(i / 2);
                for (int ch = 0; ch < 3; ++ch)
                    c.sum[std::size_t(ch)][q] += f.sum[std::size_t(ch)][k];
                c.weight[q] += f.weight[k];
            }
        levels.push_back(std::move(c));
    }
    if (!(levels.back().weight[0] > 0.0)) throw Error(name + ": no face pixel to bake");
    for (std::size_t l = levels.size() - 1; l-- > 0;) {
        Level& f = levels[l];
        const Level& c = levels[l + 1];
        for (int j = 0; j < f.size; ++j)
            for (int i = 0; i < f.size; ++i) {
                const std::size_t k = std::size_t(j) * std::size_t(f.size) + std::size_t(i);
                if (f.weight[k] > 0.0) continue;
                const std::size_t q = std::size_t(j / 2) * std::size_t(c.size) + std::size_t(i / 2);
                const double w = c.weight[q];
                for (int ch = 0; ch < 3; ++ch)
                    f.sum[std::size_t(ch)][k] = c.sum[std::size_t(ch)][q] / w;
                f.weight[k] = 1.0;
            }
    }
    AlbedoTexture t;
    t.width = t.height = size;
    t.source = "albedo baked from the decomposition of " + name;
    const Level& top = levels.front();
    for (int c = 0; c < 3; ++c) {
        t.rgb[std::size_t(c)].resize(n);
        for (std::size_t k = 0; k < n; ++k)
            t.rgb[std::size_t(c)][k] =
                std::clamp(float(top.sum[std::size_t(c)][k] / top.weight[k]), 0.005f, 1.0f);
    }
    return t;
}

}  // namespace facerelight::accuracy
