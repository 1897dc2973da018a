// Synthetic Lambertian scenes for the albedo tests: a sphere seen head-on (normals in camera
// space, DESIGN §4), an albedo with patches, a light, optional cast shadow and specular highlight.
#pragma once

#include <facerelight/albedo.h>
#include <facerelight/sh.h>

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <vector>

namespace facerelight::test {

struct Scene {
    int width = 0, height = 0;
    std::vector<float> nx, ny, nz, mask;
    std::vector<float> albedo;                     // true albedo (grey)
    std::vector<float> shading;                    // true shading (without cast shadow)
    std::vector<float> image;                      // rendered (grey, R = G = B)
    std::vector<unsigned char> shadow, highlight;  // regions
    std::size_t count() const { return std::size_t(width) * std::size_t(height); }
};

struct SceneOptions {
    int size = 96;
    float min_nz = 0.0f;  // keep the sphere cap with N.Z ≥ this (faces: ~0.35)
    float base_albedo = 0.5f;
    bool patches = false;  // a few albedo patches (0.3, 0.7, 0.4)
    Eigen::Vector3f light = Eigen::Vector3f(-0.5f, 0.5f, 0.707f);
    float ambient = 0.15f;
    bool sh9 = false;          // shading = SH-9 of the light (exact model) instead of max(0, n·l)
    bool cast_shadow = false;  // a disc in the lit region receives ambient only
    bool specular = false;     // a Phong lobe around the mirror direction
};

inline Scene make_scene(const SceneOptions& o)
{
    Scene s;
    s.width = s.height = o.size;
    const std::size_t n = s.count();
    s.nx.assign(n, 0.0f);
    s.ny.assign(n, 0.0f);
    s.nz.assign(n, 0.0f);
    s.mask.assign(n, 0.0f);
    s.albedo.assign(n, 0.0f);
    s.shading.assign(n, 0.0f);
    s.image.assign(n, 0.0f);
    s.shadow.assign(n, 0);
    s.highlight.assign(n, 0);
    const Eigen::Vector3f l = o.light.normalized();
    const ShLight sh = sh_directional(l);
    const float r = 0.5f * float(o.size) - 1.0f;
    const Eigen::Vector3f h = (l + Eigen::Vector3f(0, 0, 1)).normalized();  // Blinn half-vector
    for (int y = 0; y < o.size; ++y)
        for (int x = 0; x < o.size; ++x) {
            const std::size_t i = std::size_t(y) * std::size_t(o.size) + std::size_t(x);
            const float u = (float(x) - 0.5f * float(o.size - 1)) / r;
            const float v =
                -(float(y) - 0.5f * float(o.size - 1)) / r;  // image y down, camera y up
            const float rr = u * u + v * v;
            if (rr >= 1.0f) continue;
            const Eigen::Vector3f nrm(u, v, std::sqrt(1.0f - rr));
            if (nrm.z() < o.min_nz) continue;
            s.nx[i] = nrm.x();
            s.ny[i] = nrm.y();
            s.nz[i] = nrm.z();
            s.mask[i] = 1.0f;
            float a = o.base_albedo;
            if (o.patches) {
                if ((u - 0.3f) * (u - 0.3f) + (v + 0.3f) * (v + 0.3f) < 0.02f) a = 0.3f;
                if ((u + 0.35f) * (u + 0.35f) + (v + 0.1f) * (v + 0.1f) < 0.015f) a = 0.7f;
                if (std::abs(u) < 0.25f && std::abs(v - 0.45f) < 0.05f) a = 0.4f;
            }
            s.albedo[i] = a;
            const float direct =
                o.sh9 ? sh.shade(0, nrm.x(), nrm.y(), nrm.z()) : std::max(0.0f, nrm.dot(l));
            s.shading[i] = direct + o.ambient;
            float shade = s.shading[i];
            if (o.cast_shadow && (u + 0.2f) * (u + 0.2f) + (v - 0.05f) * (v - 0.05f) < 0.03f) {
                shade = o.ambient;
                s.shadow[i] = 1;
            }
            float spec = 0.0f;
            if (o.specular) {
                const float c = std::max(0.0f, nrm.dot(h));
                spec = 0.6f * std::pow(c, 200.0f);
                if (spec > 0.05f) s.highlight[i] = 1;
            }
            s.image[i] = a * shade + spec;
        }
    return s;
}

/// Inputs of estimate_albedo for a grey scene (R = G = B).
inline AlbedoInputs inputs_of(const Scene& s, const std::vector<float>& image)
{
    AlbedoInputs in;
    for (int c = 0; c < 3; ++c) in.rgb[c] = image.data();
    in.normal[0] = s.nx.data();
    in.normal[1] = s.ny.data();
    in.normal[2] = s.nz.data();
    in.mask = s.mask.data();
    in.count = s.count();
    in.width = s.width;
    in.height = s.height;
    return in;
}

/// Planar output buffers for estimate_albedo.
struct Outputs {
    std::vector<float> albedo[3], shading[3], confidence;
    AlbedoOutputs dst;
    explicit Outputs(std::size_t n)
    {
        for (int c = 0; c < 3; ++c) {
            albedo[c].assign(n, -1.0f);
            shading[c].assign(n, -1.0f);
            dst.albedo[c] = albedo[c].data();
            dst.shading[c] = shading[c].data();
        }
        confidence.assign(n, -1.0f);
        dst.confidence = confidence.data();
    }
};

/// Scale-invariant RMSE of a against b over pixels where `use` is set.
template <class Use>
double si_rmse(const std::vector<float>& a, const std::vector<float>& b, Use use)
{
    double ab = 0, aa = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (use(i)) {
            ab += double(a[i]) * b[i];
            aa += double(a[i]) * a[i];
            ++n;
        }
    const double k = aa > 0 ? ab / aa : 0.0;
    double e = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (use(i)) e += (k * a[i] - b[i]) * (k * a[i] - b[i]);
    return n ? std::sqrt(e / double(n)) : 0.0;
}

}  // namespace facerelight::test
