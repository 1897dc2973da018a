// The accuracy metrics (accuracy_metrics.h).
#include "accuracy_metrics.h"
#include "../yale/si_rmse.h"

#include <algorithm>
#include <cmath>

namespace facerelight::accuracy {

double median(std::vector<double> v)
{
    if (v.empty()) return 0.0;
    const std::size_t m = v.size() / 2;
    std::nth_element(v.begin(), v.begin() + std::ptrdiff_t(m), v.end());
    const double hi = v[m];
    if (v.size() % 2) return hi;
    return 0.5 * (hi + *std::max_element(v.begin(), v.begin() + std::ptrdiff_t(m)));
}

AngleStats normal_error(const float* const e[3], const float* const r[3], const float* mask,
                        std::size_t count)
{
    std::vector<double> angles;
    double sum = 0;
    for (std::size_t i = 0; i < count; ++i) {
        if (!(mask[i] > 0.5f)) continue;
        const double a[3] = {e[0][i], e[1][i], e[2][i]}, b[3] = {r[0][i], r[1][i], r[2][i]};
        const double na = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
        const double nb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
        if (!(na > 1e-6) || !(nb > 1e-6) || !std::isfinite(na) || !std::isfinite(nb)) continue;
        const double c =
            std::clamp((a[0] * b[0] + a[1] * b[1] + a[2] * b[2]) / (na * nb), -1.0, 1.0);
        const double deg = std::acos(c) * 180.0 / M_PI;
        angles.push_back(deg);
        sum += deg;
    }
    AngleStats s;
    s.pixels = angles.size();
    if (angles.empty()) return s;
    s.mean = sum / double(angles.size());
    s.median = median(std::move(angles));
    return s;
}

double si_rmse(const std::vector<double>& a, const std::vector<double>& b)
{
    return bench::si_rmse(a, b);
}

double si_rmse_rgb(const float* const e[3], const float* const r[3], const float* mask,
                   std::size_t count)
{
    double sq = 0;
    std::size_t n = 0;
    for (int c = 0; c < 3; ++c) {
        std::vector<double> a, b;
        for (std::size_t i = 0; i < count; ++i)
            if (mask[i] > 0.5f && std::isfinite(e[c][i]) && std::isfinite(r[c][i])) {
                a.push_back(e[c][i]);
                b.push_back(r[c][i]);
            }
        const double x = si_rmse(a, b);
        sq += x * x * double(a.size());
        n += a.size();
    }
    return n ? std::sqrt(sq / double(n)) : 0.0;
}

double sh_error(const ShLight& e, const ShLight& t)
{
    double sum = 0;
    for (int c = 0; c < 3; ++c) {
        double et = 0, ee = 0, tt = 0;
        for (int k = 0; k < 9; ++k) {
            et += double(e.at(c, k)) * t.at(c, k);
            ee += double(e.at(c, k)) * e.at(c, k);
            tt += double(t.at(c, k)) * t.at(c, k);
        }
        if (!(tt > 0)) continue;
        const double s = ee > 0 ? et / ee : 0.0;
        double r = 0;
        for (int k = 0; k < 9; ++k) r += std::pow(s * e.at(c, k) - t.at(c, k), 2.0);
        sum += std::sqrt(r / tt);
    }
    return sum / 3.0;
}

}  // namespace facerelight::accuracy
