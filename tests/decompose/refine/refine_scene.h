// Synthetic heightfield faces for the refinement tests: an ellipsoid "head" (the fitted shape)
// and the true surface = the ellipsoid plus features, rendered Lambertian under SH light.
#pragma once

#include <facerelight/refine.h>
#include <facerelight/sh.h>

#include <cmath>
#include <functional>
#include <vector>

namespace facerelight::test {

struct HeightScene {
    int width = 160, height = 160;
    float scale = 1.0f;  // px/mm
    std::vector<float> rgb[3];
    std::vector<float> ref_n[3], ref_h;    // the "fitted" shape
    std::vector<float> true_n[3], true_h;  // the surface that made the image
    std::vector<float> mask;

    RefineInputs inputs() const
    {
        RefineInputs in;
        for (int c = 0; c < 3; ++c) {
            in.rgb[c] = rgb[c].data();
            in.normal[c] = ref_n[c].data();
        }
        in.position_z = ref_h.data();
        in.mask = mask.data();
        in.width = width;
        in.height = height;
        in.scale = scale;
        return in;
    }
    std::size_t count() const { return std::size_t(width) * std::size_t(height); }
};

/// Ellipsoid of semi-axes (a, b) px and depth c px centred in the image; mask where
/// (x/a)² + (y/b)² < extent (0.85: normals down to ~70° from the viewer; 0.98: ~81°, grazing).
/// `feature(x, y)` (pixel coordinates) adds height to the TRUE surface only; `albedo(x, y, c)`
/// gives the albedo of channel c. Normals from analytic central differences of the height (step
/// 1e-2 px): n = normalize(−∂h/∂x, ∂h/∂y, 1), image y down.
inline HeightScene make_height_scene(const std::function<double(double, double)>& feature,
                                     const std::function<double(double, double, int)>& albedo,
                                     const ShLight& light, int size = 160, double extent = 0.85)
{
    HeightScene s;
    s.width = s.height = size;
    const double cx = 0.5 * (size - 1), cy = 0.5 * (size - 1);
    const double a = 0.36 * size, b = 0.44 * size, c = 0.32 * size;
    auto base = [&](double x, double y) {
        const double u = (x - cx) / a, v = (y - cy) / b;
        return c * std::sqrt(std::max(1e-6, 1.0 - u * u - v * v));
    };
    const std::size_t n = s.count();
    for (int k = 0; k < 3; ++k) {
        s.rgb[k].assign(n, 0.0f);
        s.ref_n[k].assign(n, 0.0f);
        s.true_n[k].assign(n, 0.0f);
    }
    s.ref_h.assign(n, 0.0f);
    s.true_h.assign(n, 0.0f);
    s.mask.assign(n, 0.0f);
    auto normal = [](const std::function<double(double, double)>& h, double x, double y,
                     float out[3]) {
        const double e = 1e-2;
        const double hx = (h(x + e, y) - h(x - e, y)) / (2 * e);
        const double hy = (h(x, y + e) - h(x, y - e)) / (2 * e);
        const double len = std::sqrt(hx * hx + hy * hy + 1.0);
        out[0] = float(-hx / len);
        out[1] = float(hy / len);
        out[2] = float(1.0 / len);
    };
    const std::function<double(double, double)> ref = base;
    const std::function<double(double, double)> truth = [&](double x, double y) {
        return base(x, y) + feature(x, y);
    };
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x) {
            const std::size_t i = std::size_t(y) * size + x;
            const double u = (x - cx) / a, v = (y - cy) / b;
            if (u * u + v * v >= extent) continue;
            s.mask[i] = 1.0f;
            float nr[3], nt[3];
            normal(ref, x, y, nr);
            normal(truth, x, y, nt);
            for (int k = 0; k < 3; ++k) {
                s.ref_n[k][i] = nr[k];
                s.true_n[k][i] = nt[k];
            }
            s.ref_h[i] = float(ref(x, y));
            s.true_h[i] = float(truth(x, y));
            for (int k = 0; k < 3; ++k)
                s.rgb[k][i] =
                    float(albedo(x, y, k) * std::max(0.0f, light.shade(k, nt[0], nt[1], nt[2])));
        }
    return s;
}

/// A white key light from the upper right plus ambient, as SH.
inline ShLight test_light()
{
    ShLight l = sh_directional(Eigen::Vector3f(0.35f, 0.35f, 0.87f).normalized());
    for (int c = 0; c < 3; ++c) l.at(c, 0) += 0.3f / kShK0;
    return l;
}

/// Mean angle (degrees) between two normal maps over mask > 0.5.
inline double mean_angle(const std::vector<float> a[3], const std::vector<float> b[3],
                         const std::vector<float>& mask)
{
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t i = 0; i < mask.size(); ++i) {
        if (mask[i] <= 0.5f) continue;
        double d = 0, la = 0, lb = 0;
        for (int c = 0; c < 3; ++c) {
            d += double(a[c][i]) * b[c][i];
            la += double(a[c][i]) * a[c][i];
            lb += double(b[c][i]) * b[c][i];
        }
        sum += std::acos(std::clamp(d / std::sqrt(la * lb), -1.0, 1.0)) * 57.29577951308232;
        ++n;
    }
    return n ? sum / double(n) : 0.0;
}

}  // namespace facerelight::test
