// Shading-based refinement of the fitted geometry (refine.h): the rounds of lighting, albedo and
// depth on the solve grid, and the refined N, P.Z and Z at full resolution.
#include <facerelight/refine.h>

#include "refine/depth_system.h"
#include "refine/refine_grid.h"
#include "refine/shading_weights.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace facerelight {
namespace {

using namespace refine_detail;
using Clock = std::chrono::steady_clock;

double ms_since(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

double smoothstep(double e0, double e1, double x)
{
    if (e1 <= e0) return x < e0 ? 0.0 : 1.0;
    const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}

void validate(const RefineOutputs& dst, const RefineInputs& src, const RefineOptions& o)
{
    if (src.width <= 0 || src.height <= 0)
        throw Error("refine_geometry: image size " + std::to_string(src.width) + "x" +
                    std::to_string(src.height) + " is not positive");
    for (int c = 0; c < 3; ++c)
        if (!src.rgb[c] || !src.normal[c])
            throw Error("refine_geometry: R, G, B and N.X, N.Y, N.Z are required");
    if (!src.position_z || !src.mask) throw Error("refine_geometry: P.Z and the mask are required");
    const int albedo_planes =
        (src.albedo[0] != nullptr) + (src.albedo[1] != nullptr) + (src.albedo[2] != nullptr);
    if (albedo_planes != 0 && albedo_planes != 3)
        throw Error("refine_geometry: a known albedo needs all three planes (R, G, B)");
    if (!(src.scale > 0.0f) || !std::isfinite(src.scale))
        throw Error("refine_geometry: the face's scale (px/mm) must be > 0");
    (void)dst;
    auto check = [](bool ok, const char* what) {
        if (!ok) throw Error(std::string("refine_geometry: option ") + what + " is out of range");
    };
    check(o.iterations >= 0 && o.iterations <= 100, "iterations (0..100)");
    check(o.depth_steps >= 1 && o.depth_steps <= 20, "depth_steps (1..20)");
    check(o.solve_size >= 0 && o.solve_size <= 8192, "solve_size (0..8192)");
    check(o.smoothness >= 0.0f && std::isfinite(o.smoothness), "smoothness (>= 0)");
    check(o.fidelity >= 0.0f && std::isfinite(o.fidelity), "fidelity (>= 0)");
    check(o.damping >= 0.0f && std::isfinite(o.damping), "damping (>= 0)");
    check(o.albedo_sigma > 0.0f && o.albedo_sigma <= 10.0f, "albedo_sigma (0..10]");
    check(o.robust_scale >= 0.0f && std::isfinite(o.robust_scale), "robust_scale (>= 0)");
    check(o.robust_floor > 0.0f && std::isfinite(o.robust_floor), "robust_floor (> 0)");
    check(o.edge_scale >= 0.0f && std::isfinite(o.edge_scale), "edge_scale (>= 0)");
    check(o.confidence_power >= 0.0f && o.confidence_power <= 10.0f, "confidence_power (0..10)");
    check(o.edge_band >= 0.0f && o.edge_band <= 1.0f, "edge_band (0..1)");
    check(o.max_change_mm > 0.0f && std::isfinite(o.max_change_mm), "max_change_mm (> 0)");
    check(o.mask_threshold >= 0.0f && o.mask_threshold < 1.0f, "mask_threshold [0, 1)");
}

/// C¹ soft clamp to (−B, B): the identity up to B/2, then B/2 + B/2·tanh((|x| − B/2) / (B/2)).
/// Returns the value and its derivative.
std::pair<double, double> soft_clamp(double x, double B)
{
    const double h = 0.5 * B, a = std::abs(x);
    if (a <= h) return {x, 1.0};
    const double t = std::tanh((a - h) / h);
    return {std::copysign(h + h * t, x), 1.0 - t * t};
}

/// The refined geometry at full resolution over the box of the pixels with mask > 0.
void write_full_resolution(const RefineOutputs& dst, const RefineInputs& src, const Grid& grid,
                           const std::vector<double>& change, const RefineOptions& options,
                           RefineResult& result)
{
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
    if (xmax < xmin) return;
    // The distance to the matte edge, on the box grown by one pixel (the box border is outside).
    const int bx = std::max(0, xmin - 1), by = std::max(0, ymin - 1);
    const int bw = std::min(W - 1, xmax + 1) - bx + 1, bh = std::min(H - 1, ymax + 1) - by + 1;
    std::vector<std::uint8_t> inside(std::size_t(bw) * bh);
    for (int y = 0; y < bh; ++y)
        for (int x = 0; x < bw; ++x)
            inside[std::size_t(y) * bw + x] =
                src.mask[std::size_t(y + by) * W + (x + bx)] > 0.5f ? 1 : 0;
    const std::vector<float> dist = distance_to_outside(inside, bw, bh);

    const double k = grid.step;
    const double bound = double(options.max_change_mm) * src.scale;
    const float black = options.lighting.black_level;
    const std::size_t box = std::size_t(bw) * bh;
    std::vector<float> out_n[3], out_h(box, 0.0f);
    for (auto& c : out_n) c.assign(box, 0.0f);
    std::vector<std::uint8_t> written(box, 0);
    struct Stats {
        std::size_t pixels = 0, clamped = 0;
        double sum_change = 0, max_change = 0, sum_angle = 0, max_angle = 0, edge_angle = 0,
               dark_angle = 0;
        double max_height = -1e300;
    };
    const Stats st = parallel_reduce(
        0, bh, 8, Stats{},
        [&](std::int64_t y0, std::int64_t y1) {
            Stats s;
            for (int ly = int(y0); ly < int(y1); ++ly)
                for (int lx = 0; lx < bw; ++lx) {
                    const int x = lx + bx, y = ly + by;
                    const std::size_t i = std::size_t(y) * W + x, li = std::size_t(ly) * bw + lx;
                    if (!(src.mask[i] > 0.0f)) continue;
                    const double n0[3] = {src.normal[0][i], src.normal[1][i], src.normal[2][i]};
                    const double h0 = src.position_z[i];
                    double dh = 0, sx = 0, sy = 0, raw = 0, factor = 1;
                    if (std::isfinite(n0[0] + n0[1] + n0[2] + h0) && n0[2] > 0.0) {
                        const Sample smp =
                            catmull_rom(change, grid.corner_width(), grid.height + 1,
                                        (x - grid.x0 + 0.5) / k, (y - grid.y0 + 0.5) / k);
                        raw = k * smp.value;
                        const auto [v, d] = soft_clamp(raw, bound);
                        dh = v;
                        factor = d;
                        sx = smp.du * d;  // ∂Δh/∂x: k·∂d/∂u·(1/k)
                        sy = smp.dv * d;
                    }
                    double m[3] = {n0[0] - n0[2] * sx, n0[1] + n0[2] * sy, n0[2]};
                    const double len = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
                    if (sx == 0.0 && sy == 0.0) {  // no change of slope: N stays bit-exact
                        m[0] = n0[0], m[1] = n0[1], m[2] = n0[2];
                    } else if (!(len > 0.0) || !std::isfinite(len)) {
                        m[0] = n0[0], m[1] = n0[1], m[2] = n0[2];
                        dh = 0;
                    } else {
                        for (double& v : m) v /= len;
                    }
                    for (int c = 0; c < 3; ++c) out_n[c][li] = float(m[c]);
                    out_h[li] = float(h0 + dh);
                    written[li] = 1;
                    const double cosang =
                        std::clamp(m[0] * n0[0] + m[1] * n0[1] + m[2] * n0[2], -1.0, 1.0);
                    const double n0len = std::sqrt(n0[0] * n0[0] + n0[1] * n0[1] + n0[2] * n0[2]);
                    const double ang =
                        n0len > 0
                            ? std::acos(std::clamp(cosang / n0len, -1.0, 1.0)) * 57.29577951308232
                            : 0.0;
                    ++s.pixels;
                    s.clamped += factor < 1.0 && std::abs(dh) < 0.99 * std::abs(raw) ? 1 : 0;
                    s.sum_change += std::abs(dh);
                    s.max_change = std::max(s.max_change, std::abs(dh));
                    s.sum_angle += ang;
                    s.max_angle = std::max(s.max_angle, ang);
                    if (dist[li] <= 3.0f) s.edge_angle = std::max(s.edge_angle, ang);
                    if (src.rgb[0][i] < black && src.rgb[1][i] < black && src.rgb[2][i] < black)
                        s.dark_angle = std::max(s.dark_angle, ang);
                    s.max_height = std::max(s.max_height, double(out_h[li]));
                }
            return s;
        },
        [](Stats& a, const Stats& b) {
            a.pixels += b.pixels;
            a.clamped += b.clamped;
            a.sum_change += b.sum_change;
            a.max_change = std::max(a.max_change, b.max_change);
            a.sum_angle += b.sum_angle;
            a.max_angle = std::max(a.max_angle, b.max_angle);
            a.edge_angle = std::max(a.edge_angle, b.edge_angle);
            a.dark_angle = std::max(a.dark_angle, b.dark_angle);
            a.max_height = std::max(a.max_height, b.max_height);
        });

    parallel_for(0, bh, 16, [&](std::int64_t y0, std::int64_t y1) {
        for (int ly = int(y0); ly < int(y1); ++ly)
            for (int lx = 0; lx < bw; ++lx) {
                const std::size_t li = std::size_t(ly) * bw + lx;
                if (!written[li]) continue;
                const std::size_t i = std::size_t(ly + by) * W + (lx + bx);
                for (int c = 0; c < 3; ++c)
                    if (dst.normal[c]) dst.normal[c][i] = out_n[c][li];
                if (dst.position_z) dst.position_z[i] = out_h[li];
                if (dst.depth) dst.depth[i] = float(st.max_height + 1.0 - out_h[li]);
            }
    });
    result.pixels = st.pixels;
    result.clamped_pixels = st.clamped;
    if (st.pixels) {
        result.mean_change_px = float(st.sum_change / double(st.pixels));
        result.mean_normal_change_deg = float(st.sum_angle / double(st.pixels));
    }
    result.max_change_px = float(st.max_change);
    result.max_change_mm = float(st.max_change / src.scale);
    result.max_normal_change_deg = float(st.max_angle);
    result.edge_normal_change_deg = float(st.edge_angle);
    result.dark_normal_change_deg = float(st.dark_angle);
}

void keep_diagnostics(RefineResult& result, const Grid& grid, const ShadingModel& model,
                      const DepthSystem& system, const std::vector<float>& confidence,
                      const std::vector<float>& edge, const std::vector<float>& robust)
{
    RefineResult::Diagnostics& d = result.diagnostics;
    d.grid_x0 = grid.x0;
    d.grid_y0 = grid.y0;
    d.weight = model.weight;
    d.confidence = confidence;
    d.edge = edge;
    d.robust = robust;
    const std::size_t n = grid.cells();
    d.albedo.assign(n, 0.0f);
    d.image.assign(n, 0.0f);
    d.change.assign(n, 0.0f);
    const std::vector<double>& ch = system.change();
    for (int gy = 0; gy < grid.height; ++gy)
        for (int gx = 0; gx < grid.width; ++gx) {
            const std::size_t i = grid.cell(gx, gy);
            if (!grid.face[i]) continue;
            for (int c = 0; c < 3; ++c) {
                d.albedo[i] += model.albedo[std::size_t(c)][i] / 3.0f;
                d.image[i] += grid.rgb[c][i] / 3.0f;
            }
            d.change[i] = float(0.25 * grid.step *
                                (ch[grid.corner(gx, gy)] + ch[grid.corner(gx + 1, gy)] +
                                 ch[grid.corner(gx, gy + 1)] + ch[grid.corner(gx + 1, gy + 1)]));
        }
}

}  // namespace

RefineResult refine_geometry(const RefineOutputs& dst, const RefineInputs& src,
                             const RefineOptions& options)
{
    validate(dst, src, options);
    const auto t_total = Clock::now();
    RefineResult result;

    auto t = Clock::now();
    const Grid grid = make_grid(src, options.mask_threshold, options.solve_size,
                                options.lighting.saturation, options.lighting.black_level);
    result.grid_width = grid.width;
    result.grid_height = grid.height;
    result.grid_step = grid.step;
    const double step_px = grid.step;
    const double band_px =
        std::max(double(options.edge_band) * grid.face_size * step_px, 3.0 + step_px);
    std::vector<float> fade(grid.cells(), 0.0f);
    for (std::size_t i = 0; i < grid.cells(); ++i)
        if (grid.face[i]) fade[i] = float(smoothstep(0.5 * band_px, band_px, grid.dist_px[i]));
    double mean_intensity = 0;
    for (std::size_t i = 0; i < grid.cells(); ++i)
        if (grid.face[i])
            mean_intensity += (grid.rgb[0][i] + grid.rgb[1][i] + grid.rgb[2][i]) / 3.0;
    if (grid.face_cells) mean_intensity /= double(grid.face_cells);
    result.timings.grid_ms = ms_since(t);

    constexpr std::size_t kMinCells = 256;  // a face of about 18 × 18 cells
    DepthSystem system(grid, options, float(band_px));
    result.unknowns = system.unknowns();
    if (grid.face_cells < kMinCells || system.unknowns() == 0) {
        result.warning = "face too small to refine (" + std::to_string(grid.face_cells) +
                         " grid cells, at least " + std::to_string(kMinCells) + " needed)";
    } else if (!(mean_intensity > 1e-6)) {
        result.warning = "face too dark to refine";
    }
    result.solver = system.solver();

    if (result.warning.empty()) {
        AlbedoOptions lighting = options.lighting;
        lighting.mask_threshold = 0.5f;
        std::vector<float> face_mask(grid.cells());
        for (std::size_t i = 0; i < grid.cells(); ++i)
            face_mask[i] = grid.face[i] && grid.valid[i] > 0.5f ? 1.0f : 0.0f;
        std::vector<float> confidence(grid.cells(), 0.0f), edge, robust(grid.cells(), 1.0f);
        Planes normal;
        ShadingModel model;
        model.intensity_scale = mean_intensity;
        const bool known_albedo = !grid.known_albedo.empty();
        for (int round = 0; round < options.iterations; ++round) {
            // 1. Lighting and confidence of the current normals.
            t = Clock::now();
            system.cell_normals(normal);
            // With a known albedo the lighting's confidence would judge the image against the
            // lighting's own albedo estimate: the robust weight against the known albedo takes
            // its place (saturated and near-black pixels stay out through grid.valid), and the
            // lighting is the least-squares one of that albedo.
            if (known_albedo) {
                confidence = face_mask;
                if (!options.known_light) {
                    std::vector<float> lw(grid.cells());
                    for (std::size_t i = 0; i < grid.cells(); ++i)
                        lw[i] = face_mask[i] * grid.known_albedo[i] * robust[i];
                    model.light = known_albedo_light(grid, normal, lw);
                }
            } else {
                AlbedoInputs in;
                for (int c = 0; c < 3; ++c) {
                    in.rgb[c] = grid.rgb[c].data();
                    in.normal[c] = normal[std::size_t(c)].data();
                }
                in.mask = face_mask.data();
                in.count = grid.cells();
                in.width = grid.width;
                in.height = grid.height;
                AlbedoOutputs out;
                out.confidence = confidence.data();
                model.light = estimate_albedo(out, in, lighting).light;
            }
            if (options.known_light) model.light = *options.known_light;
            result.timings.lighting_ms += ms_since(t);

            // 2. Albedo (smooth, or the known one), robust and albedo-edge weights. A known
            // albedo explains its own edges: no albedo-edge weight then.
            t = Clock::now();
            const Planes shading = cell_shading(grid, normal, model.light);
            if (round == 0)
                edge = known_albedo ? std::vector<float>(grid.cells(), 1.0f)
                                    : albedo_edge_weights(grid, shading, options.edge_scale);
            std::vector<float> base(grid.cells(), 0.0f);
            for (std::size_t i = 0; i < grid.cells(); ++i)
                if (grid.face[i])
                    base[i] = grid.valid[i] * edge[i] * fade[i] *
                              std::pow(std::max(confidence[i], 0.0f), options.confidence_power) *
                              (known_albedo ? grid.known_albedo[i] : 1.0f);
            std::vector<float> w(grid.cells());
            for (std::size_t i = 0; i < grid.cells(); ++i) w[i] = base[i] * robust[i];
            model.albedo = known_albedo
                               ? grid.albedo
                               : smooth_albedo(grid, shading, w,
                                               double(options.albedo_sigma) * grid.face_size);
            robust = robust_weights(grid, model.albedo, shading, base, options.robust_scale,
                                    options.robust_floor);
            for (std::size_t i = 0; i < grid.cells(); ++i) w[i] = base[i] * robust[i];
            model.weight = std::move(w);
            result.timings.albedo_ms += ms_since(t);

            // 3. Depth.
            if (round == 0) result.residual_before = float(system.residual(model));
            for (int k = 0; k < options.depth_steps; ++k)
                system.step(model, options.damping, result.timings);
            if (round + 1 == options.iterations) {
                result.residual_after = float(system.residual(model));
                if (options.diagnostics)
                    keep_diagnostics(result, grid, model, system, confidence, edge, robust);
            }
            ++result.iterations;
        }
        result.light = model.light;
        result.solver = system.solver();
    }

    t = Clock::now();
    write_full_resolution(dst, src, grid, system.change(), options, result);
    result.timings.output_ms = ms_since(t);
    result.timings.total_ms = ms_since(t_total);
    return result;
}

}  // namespace facerelight
