// The solve grid of the geometry refinement (refine_grid.h).
#include "refine/refine_grid.h"

#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>

namespace facerelight::refine_detail {

int grid_step(int longer, int solve_size)
{
    if (solve_size <= 0 || longer <= solve_size) return 1;
    return std::max(1, int(std::lround(double(longer) / double(solve_size))));
}

Grid make_grid(const RefineInputs& src, float mask_threshold, int solve_size, float saturation,
               float black_level)
{
    Grid g;
    const int W = src.width, H = src.height;
    int xmin = W, ymin = H, xmax = -1, ymax = -1;
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x)
            if (src.mask[std::size_t(y) * W + x] > 0.0f) {
                xmin = std::min(xmin, x);
                xmax = std::max(xmax, x);
                ymin = std::min(ymin, y);
                ymax = std::max(ymax, y);
            }
    if (xmax < xmin) return g;
    const int bw = xmax - xmin + 1, bh = ymax - ymin + 1;
    g.step = grid_step(std::max(bw, bh), solve_size);
    const int k = g.step;
    constexpr int kMargin = 2;
    g.x0 = xmin - kMargin * k;
    g.y0 = ymin - kMargin * k;
    g.width = (bw + k - 1) / k + 2 * kMargin;
    g.height = (bh + k - 1) / k + 2 * kMargin;
    const std::size_t n = g.cells();
    for (int c = 0; c < 3; ++c) {
        g.rgb[c].assign(n, 0.0f);
        g.normal[c].assign(n, 0.0f);
    }
    g.face.assign(n, 0);
    g.valid.assign(n, 0.0f);
    const bool with_albedo = src.albedo[0] && src.albedo[1] && src.albedo[2];
    if (with_albedo) {
        for (auto& a : g.albedo) a.assign(n, 0.0f);
        g.known_albedo.assign(n, 0.0f);
    }
    auto flat = [&](int x, int y) {
        const std::size_t i = std::size_t(y) * W + x;
        for (int c = 0; c < 3; ++c) {
            const float v = src.rgb[c][i];
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    const int xx = std::clamp(x + dx, 0, W - 1), yy = std::clamp(y + dy, 0, H - 1);
                    if (src.rgb[c][std::size_t(yy) * W + xx] != v) return false;
                }
        }
        return true;
    };

    parallel_for(0, g.height, 8, [&](std::int64_t r0, std::int64_t r1) {
        for (int gy = int(r0); gy < int(r1); ++gy)
            for (int gx = 0; gx < g.width; ++gx) {
                double sum_rgb[3] = {0, 0, 0}, sum_n[3] = {0, 0, 0}, sum_a[3] = {0, 0, 0};
                int inside = 0, usable = 0, known = 0;
                for (int y = g.y0 + gy * k; y < g.y0 + (gy + 1) * k; ++y) {
                    if (y < 0 || y >= H) continue;
                    for (int x = g.x0 + gx * k; x < g.x0 + (gx + 1) * k; ++x) {
                        if (x < 0 || x >= W) continue;
                        const std::size_t i = std::size_t(y) * W + x;
                        if (!(src.mask[i] > mask_threshold)) continue;
                        const float v[6] = {src.rgb[0][i],    src.rgb[1][i],    src.rgb[2][i],
                                            src.normal[0][i], src.normal[1][i], src.normal[2][i]};
                        bool ok = v[5] > 0.0f;
                        for (float f : v) ok = ok && std::isfinite(f);
                        if (!ok) continue;
                        for (int c = 0; c < 3; ++c) {
                            sum_rgb[c] += v[c];
                            sum_n[c] += v[3 + c];
                        }
                        ++inside;
                        if (with_albedo) {
                            const float a[3] = {src.albedo[0][i], src.albedo[1][i],
                                                src.albedo[2][i]};
                            if (a[0] > 0 && a[1] > 0 && a[2] > 0 && std::isfinite(a[0]) &&
                                std::isfinite(a[1]) && std::isfinite(a[2])) {
                                for (int c = 0; c < 3; ++c) sum_a[c] += a[c];
                                ++known;
                            }
                        }
                        const bool saturated =
                            v[0] >= saturation || v[1] >= saturation || v[2] >= saturation;
                        const bool black =
                            v[0] < black_level && v[1] < black_level && v[2] < black_level;
                        if (!saturated && !black && !flat(x, y)) ++usable;
                    }
                }
                if (2 * inside < k * k) continue;
                const double len =
                    std::sqrt(sum_n[0] * sum_n[0] + sum_n[1] * sum_n[1] + sum_n[2] * sum_n[2]);
                if (!(len > 0.0) || !(sum_n[2] > 0.0)) continue;
                const std::size_t ci = g.cell(gx, gy);
                for (int c = 0; c < 3; ++c) {
                    g.rgb[c][ci] = float(sum_rgb[c] / inside);
                    g.normal[c][ci] = float(sum_n[c] / len);
                }
                g.face[ci] = 1;
                g.valid[ci] = float(usable) / float(inside);
                if (with_albedo && known > 0) {
                    for (int c = 0; c < 3; ++c) g.albedo[c][ci] = float(sum_a[c] / known);
                    g.known_albedo[ci] = float(known) / float(inside);
                }
            }
    });
    for (std::uint8_t f : g.face) g.face_cells += f;
    g.face_size = float(std::sqrt(double(g.face_cells)));
    g.dist_px = distance_to_outside(g.face, g.width, g.height);
    for (float& d : g.dist_px) d *= float(k);
    return g;
}

std::vector<float> distance_to_outside(const std::vector<std::uint8_t>& inside, int width,
                                       int height)
{
    // Two raster passes of the 3-4 chamfer metric (Borgefors 1986), in units of 1/3 px.
    constexpr int kBig = 1 << 28;
    std::vector<int> d(inside.size());
    for (std::size_t i = 0; i < inside.size(); ++i) d[i] = inside[i] ? kBig : 0;
    auto at = [&](int x, int y) -> int {
        if (x < 0 || y < 0 || x >= width || y >= height) return 0;
        return d[std::size_t(y) * width + x];
    };
    for (int y = 0; y < height; ++y)
        for (int x = 0; x < width; ++x) {
            int& v = d[std::size_t(y) * width + x];
            if (v == 0) continue;
            v = std::min({v, at(x - 1, y) + 3, at(x, y - 1) + 3, at(x - 1, y - 1) + 4,
                          at(x + 1, y - 1) + 4});
        }
    for (int y = height - 1; y >= 0; --y)
        for (int x = width - 1; x >= 0; --x) {
            int& v = d[std::size_t(y) * width + x];
            if (v == 0) continue;
            v = std::min({v, at(x + 1, y) + 3, at(x, y + 1) + 3, at(x + 1, y + 1) + 4,
                          at(x - 1, y + 1) + 4});
        }
    std::vector<float> out(d.size());
    for (std::size_t i = 0; i < d.size(); ++i) out[i] = float(d[i]) / 3.0f;
    return out;
}

Sample catmull_rom(const std::vector<double>& field, int corner_width, int corner_height, double u,
                   double v)
{
    const double fu = std::floor(u), fv = std::floor(v);
    const double t = u - fu, s = v - fv;
    const int iu = int(fu), iv = int(fv);
    auto weights = [](double x, double w[4], double dw[4]) {
        const double x2 = x * x, x3 = x2 * x;
        w[0] = 0.5 * (-x3 + 2 * x2 - x);
        w[1] = 0.5 * (3 * x3 - 5 * x2 + 2);
        w[2] = 0.5 * (-3 * x3 + 4 * x2 + x);
        w[3] = 0.5 * (x3 - x2);
        dw[0] = 0.5 * (-3 * x2 + 4 * x - 1);
        dw[1] = 0.5 * (9 * x2 - 10 * x);
        dw[2] = 0.5 * (-9 * x2 + 8 * x + 1);
        dw[3] = 0.5 * (3 * x2 - 2 * x);
    };
    double wu[4], dwu[4], wv[4], dwv[4];
    weights(t, wu, dwu);
    weights(s, wv, dwv);
    Sample out;
    for (int j = 0; j < 4; ++j) {
        const int cy = std::clamp(iv - 1 + j, 0, corner_height - 1);
        double row = 0, drow = 0;
        for (int i = 0; i < 4; ++i) {
            const int cx = std::clamp(iu - 1 + i, 0, corner_width - 1);
            const double f = field[std::size_t(cy) * corner_width + cx];
            row += wu[i] * f;
            drow += dwu[i] * f;
        }
        out.value += wv[j] * row;
        out.du += wv[j] * drow;
        out.dv += dwv[j] * row;
    }
    return out;
}

void gaussian_blur(std::vector<double>& plane, int width, int height, double sigma)
{
    if (!(sigma > 0.0) || width <= 0 || height <= 0) return;
    const int r = std::max(1, int(std::ceil(3.0 * sigma)));
    std::vector<double> k(std::size_t(2 * r + 1));
    double sum = 0;
    for (int i = -r; i <= r; ++i)
        sum += k[std::size_t(i + r)] = std::exp(-0.5 * i * i / (sigma * sigma));
    for (double& w : k) w /= sum;
    std::vector<double> tmp(plane.size());
    parallel_for(0, height, 8, [&](std::int64_t y0, std::int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y) {
            const double* row = plane.data() + std::size_t(y) * width;
            double* out = tmp.data() + std::size_t(y) * width;
            for (int x = 0; x < width; ++x) {
                double acc = 0;
                const int a = std::max(-r, -x), b = std::min(r, width - 1 - x);
                for (int i = a; i <= b; ++i) acc += k[std::size_t(i + r)] * row[x + i];
                out[x] = acc;
            }
        }
    });
    parallel_for(0, height, 8, [&](std::int64_t y0, std::int64_t y1) {
        for (int y = int(y0); y < int(y1); ++y) {
            double* out = plane.data() + std::size_t(y) * width;
            std::fill(out, out + width, 0.0);
            const int a = std::max(-r, -y), b = std::min(r, height - 1 - y);
            for (int i = a; i <= b; ++i) {
                const double w = k[std::size_t(i + r)];
                const double* row = tmp.data() + std::size_t(y + i) * width;
                for (int x = 0; x < width; ++x) out[x] += w * row[x];
            }
        }
    });
}

}  // namespace facerelight::refine_detail
