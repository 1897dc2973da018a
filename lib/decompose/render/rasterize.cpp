// Rasterisation of the fitted mesh into N, P, Z, mask, triangle id and barycentrics.
//
// Per band of image rows (independent of the thread count) the binned triangles are drawn in
// index order into a band-local buffer holding, per pixel, the OR of the covered sub-samples and
// the best "candidate" so far: the visible surface at the pixel centre, or, when no triangle
// covers the centre, at the covered sub-sample nearest to it. Candidates compare by (rank of the
// sample, larger height, lower triangle index): a triangle's candidate is its own lowest-rank
// covered sample, and every triangle that covers the winning sample has that sample as its lowest
// rank, so the comparison is an exact depth test at that sample. The band then resolves its rows
// of the full-frame buffers; Z needs max(P.Z) and is written in a second pass over the covered box.
#include "raster_setup.h"

#include <facerelight/parallel.h>
#include <facerelight/rasterize.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace facerelight {
namespace {

using render::ceil_div;
using render::floor_div;
using render::kSubpixelOne;
using render::RasterSetup;
using render::RasterTriangle;
using render::SamplePattern;

constexpr int kBandRows = 16;
constexpr std::uint8_t kNoRank = 0xff;

struct BandBuffer {
    int x0 = 0, y0 = 0, width = 0, rows = 0;
    std::vector<std::uint64_t> coverage;
    std::vector<std::uint8_t> rank;
    std::vector<std::int32_t> triangle;
    std::vector<double> height;

    void reset(int bx0, int by0, int w, int r)
    {
        x0 = bx0;
        y0 = by0;
        width = w;
        rows = r;
        const std::size_t n = std::size_t(w) * std::size_t(r);
        coverage.assign(n, 0);
        rank.assign(n, kNoRank);
        triangle.assign(n, -1);
        height.assign(n, 0.0);
    }
};

/// Draws triangle `index` (mesh order) into the rows of `buf`.
void draw_triangle(BandBuffer& buf, const RasterTriangle& t, std::int32_t index,
                   const SamplePattern& sp)
{
    const int y_begin = std::max(t.py0, buf.y0), y_end = std::min(t.py1, buf.y0 + buf.rows - 1);
    if (y_begin > y_end) return;
    const int n = sp.n;
    // Per edge: the sub-sample offsets' contributions along x and y, and their extremes.
    std::int64_t ax[3][render::kMaxCoverageSamples], by[3][render::kMaxCoverageSamples];
    std::int64_t lo[3], hi[3], step[3];
    for (int k = 0; k < 3; ++k) {
        std::int64_t axmin = 0, axmax = 0, bymin = 0, bymax = 0;
        for (int i = 0; i < n; ++i) {
            ax[k][i] = t.a[k] * sp.offset[i];
            by[k][i] = t.b[k] * sp.offset[i];
            axmin = std::min(axmin, ax[k][i]);
            axmax = std::max(axmax, ax[k][i]);
            bymin = std::min(bymin, by[k][i]);
            bymax = std::max(bymax, by[k][i]);
        }
        // Offsets are symmetric about the centre, so lo ≤ 0 ≤ hi.
        lo[k] = axmin + bymin;
        hi[k] = axmax + bymax;
        step[k] = t.a[k] * kSubpixelOne;
    }
    for (int y = y_begin; y <= y_end; ++y) {
        const std::int64_t py = std::int64_t(y) * kSubpixelOne;
        // The span of pixels where every edge may still hold a sample: w_k(x) + hi_k ≥ 0.
        std::int64_t w0[3];
        std::int64_t xa = t.px0, xb = t.px1;
        for (int k = 0; k < 3; ++k) {
            w0[k] = t.edge(k, std::int64_t(t.px0) * kSubpixelOne, py) - t.bias[k];
            const std::int64_t v = w0[k] + hi[k];
            if (step[k] > 0)
                xa = std::max(xa, t.px0 + ceil_div(-v, step[k]));
            else if (step[k] < 0)
                xb = std::min(xb, t.px0 + floor_div(v, -step[k]));
            else if (v < 0)
                xb = xa - 1;
        }
        if (xa > xb) continue;
        std::int64_t w[3];
        for (int k = 0; k < 3; ++k) w[k] = w0[k] + step[k] * (xa - t.px0);
        std::size_t p = std::size_t(y - buf.y0) * std::size_t(buf.width) + std::size_t(xa - buf.x0);
        for (std::int64_t x = xa; x <= xb;
             ++x, ++p, w[0] += step[0], w[1] += step[1], w[2] += step[2]) {
            const bool centre = w[0] >= 0 && w[1] >= 0 && w[2] >= 0;
            std::uint64_t mask;
            if (w[0] + lo[0] >= 0 && w[1] + lo[1] >= 0 && w[2] + lo[2] >= 0) {
                mask = sp.full_mask;
            } else {
                mask = 0;
                for (int j = 0; j < n; ++j) {
                    const std::int64_t r0 = w[0] + by[0][j], r1 = w[1] + by[1][j],
                                       r2 = w[2] + by[2][j];
                    for (int i = 0; i < n; ++i)
                        if (r0 + ax[0][i] >= 0 && r1 + ax[1][i] >= 0 && r2 + ax[2][i] >= 0)
                            mask |= std::uint64_t(1) << (j * n + i);
                }
                if (!mask && !centre) continue;
            }
            buf.coverage[p] |= mask;
            int r = 0;
            if (!centre)
                for (r = 1; !((mask >> sp.rank_sample[r]) & 1); ++r) {
                }
            if (r > buf.rank[p]) continue;
            const std::int64_t ox = sp.offset_x(r), oy = sp.offset_y(r);
            double h = 0.0;
            for (int k = 0; k < 3; ++k)
                h += double(w[k] + t.bias[k] + t.a[k] * ox + t.b[k] * oy) * t.h[k];
            h *= t.inv_area2;
            if (r < buf.rank[p] || h > buf.height[p]) {
                buf.rank[p] = std::uint8_t(r);
                buf.height[p] = h;
                buf.triangle[p] = index;
            }
        }
    }
}

struct BandStats {
    Box2i bbox;
    float max_height = -std::numeric_limits<float>::infinity();
};

void write_outside(RasterResult& dst, std::size_t begin, std::size_t end)
{
    if (end <= begin) return;
    const auto fill = [&](auto& v, auto value) {
        std::fill(v.begin() + std::ptrdiff_t(begin), v.begin() + std::ptrdiff_t(end), value);
    };
    fill(dst.normal_x, 0.0f);
    fill(dst.normal_y, 0.0f);
    fill(dst.normal_z, 0.0f);
    fill(dst.position_x, 0.0f);
    fill(dst.position_y, 0.0f);
    fill(dst.position_z, 0.0f);
    fill(dst.depth, kRasterFarDepth);
    fill(dst.mask, 0.0f);
    fill(dst.triangle, std::int32_t(-1));
    fill(dst.bary0, -1.0f);
    fill(dst.bary1, -1.0f);
    fill(dst.bary2, -1.0f);
}

/// Writes the outside values to image rows [ya, yb) of `dst` (clipped to its rows).
void write_outside_rows(RasterResult& dst, int ya, int yb)
{
    ya = std::max(ya, dst.y0);
    yb = std::min(yb, dst.y0 + dst.height);
    if (yb <= ya) return;
    const std::size_t w = std::size_t(dst.width);
    write_outside(dst, std::size_t(ya - dst.y0) * w, std::size_t(yb - dst.y0) * w);
}

/// Writes the outside values to image columns [xa, xb) of image row y (clipped to `dst`).
void write_outside_span(RasterResult& dst, int y, int xa, int xb)
{
    xa = std::max(xa, dst.x0);
    xb = std::min(xb, dst.x0 + dst.width);
    if (xb <= xa) return;
    const std::size_t row = std::size_t(y - dst.y0) * std::size_t(dst.width);
    write_outside(dst, row + std::size_t(xa - dst.x0), row + std::size_t(xb - dst.x0));
}

/// Writes the band's rows of the result buffers from its candidates.
BandStats resolve_band(RasterResult& dst, const BandBuffer& buf, const RasterSetup& setup,
                       const SamplePattern& sp, float min_normal_z, int image_height)
{
    BandStats stats;
    const float inv_samples = 1.0f / float(sp.n * sp.n);
    const float clamp_xy = std::sqrt(std::max(0.0f, 1.0f - min_normal_z * min_normal_z));
    float* const nx = dst.normal_x.data();
    float* const ny = dst.normal_y.data();
    float* const nz = dst.normal_z.data();
    float* const px = dst.position_x.data();
    float* const py = dst.position_y.data();
    float* const pz = dst.position_z.data();
    float* const depth = dst.depth.data();
    float* const mask = dst.mask.data();
    std::int32_t* const tri = dst.triangle.data();
    float* const b0 = dst.bary0.data();
    float* const b1 = dst.bary1.data();
    float* const b2 = dst.bary2.data();
    const int right = dst.x0 + dst.width;  // one past the result's last column
    for (int yr = 0; yr < buf.rows; ++yr) {
        const int y = buf.y0 + yr;
        const std::size_t row = dst.index(buf.x0, y);
        write_outside_span(dst, y, dst.x0, buf.x0);
        write_outside_span(dst, y, buf.x0 + buf.width, right);
        const float pos_y = float(image_height - 1 - y);
        int row_x0 = buf.width, row_x1 = -1;
        for (int xr = 0; xr < buf.width; ++xr) {
            const std::size_t q = std::size_t(yr) * std::size_t(buf.width) + std::size_t(xr);
            const std::size_t p = row + std::size_t(xr);
            const std::uint64_t cov = buf.coverage[q];
            if (!cov) {
                nx[p] = ny[p] = nz[p] = px[p] = py[p] = pz[p] = mask[p] = 0.0f;
                depth[p] = kRasterFarDepth;
                tri[p] = -1;
                b0[p] = b1[p] = b2[p] = -1.0f;
                continue;
            }
            const int x = buf.x0 + xr;
            row_x0 = std::min(row_x0, xr);
            row_x1 = xr;
            const RasterTriangle& t = setup.triangles[std::size_t(buf.triangle[q])];
            const int r = buf.rank[q];
            const std::int64_t sx = std::int64_t(x) * kSubpixelOne + sp.offset_x(r);
            const std::int64_t sy = std::int64_t(y) * kSubpixelOne + sp.offset_y(r);
            double bc[3], h = 0.0;
            Eigen::Vector3f n = Eigen::Vector3f::Zero();
            for (int k = 0; k < 3; ++k) {
                const double w = double(t.edge(k, sx, sy));
                bc[k] = w * t.inv_area2;
                h += w * t.h[k];
                n += float(bc[k]) * setup.normals.col(t.vertex[k]);
            }
            h *= t.inv_area2;
            const float len2 = n.squaredNorm();
            n = len2 > 1e-12f && std::isfinite(len2) ? Eigen::Vector3f(n * (1.0f / std::sqrt(len2)))
                                                     : t.face_normal;
            if (t.front && n.z() < min_normal_z) {
                // Turn towards the viewer keeping the azimuth (N.Z = min_normal_z).
                const float xy = std::sqrt(n.x() * n.x() + n.y() * n.y());
                n = xy > 0.0f ? Eigen::Vector3f(n.x() * (clamp_xy / xy), n.y() * (clamp_xy / xy),
                                                min_normal_z)
                              : t.face_normal;
            }
            float bary[3];
            for (int k = 0; k < 3; ++k) bary[t.corner[k]] = float(bc[k]);
            const float height = float(h);
            nx[p] = n.x();
            ny[p] = n.y();
            nz[p] = n.z();
            px[p] = float(x);
            py[p] = pos_y;
            pz[p] = height;
            depth[p] = kRasterFarDepth;  // set once max(P.Z) is known
            mask[p] = cov == sp.full_mask ? 1.0f : float(__builtin_popcountll(cov)) * inv_samples;
            tri[p] = buf.triangle[q];
            b0[p] = bary[0];
            b1[p] = bary[1];
            b2[p] = bary[2];
            stats.max_height = std::max(stats.max_height, height);
        }
        if (row_x1 < 0) continue;
        const Box2i row_box{buf.x0 + row_x0, y, buf.x0 + row_x1, y};
        if (stats.bbox.empty()) stats.bbox = row_box;
        stats.bbox.xmin = std::min(stats.bbox.xmin, row_box.xmin);
        stats.bbox.xmax = std::max(stats.bbox.xmax, row_box.xmax);
        stats.bbox.ymax = y;
    }
    return stats;
}

/// Rasterises band `b` (rows b·kBandRows ..) into `dst`, using `buf` as scratch.
BandStats rasterize_band(RasterResult& dst, BandBuffer& buf, const RasterSetup& setup,
                         const SamplePattern& sp, const RasterOptions& options, int b)
{
    const int y0 = b * kBandRows, y1 = std::min(options.height, y0 + kBandRows) - 1;
    const std::int32_t first = setup.band_begin[std::size_t(b)],
                       last = setup.band_begin[std::size_t(b) + 1];
    const Box2i& region = setup.region;
    const int ry0 = std::max(y0, region.ymin), ry1 = std::min(y1, region.ymax);
    if (first == last || ry0 > ry1) {
        write_outside_rows(dst, y0, y1 + 1);
        return {};
    }
    write_outside_rows(dst, y0, ry0);
    write_outside_rows(dst, ry1 + 1, y1 + 1);
    // Only the columns the band's triangles can reach.
    int bx0 = region.xmax, bx1 = region.xmin;
    for (std::int32_t i = first; i < last; ++i) {
        const RasterTriangle& t = setup.triangles[std::size_t(setup.band_list[std::size_t(i)])];
        bx0 = std::min(bx0, t.px0);
        bx1 = std::max(bx1, t.px1);
    }
    buf.reset(bx0, ry0, bx1 - bx0 + 1, ry1 - ry0 + 1);
    for (std::int32_t i = first; i < last; ++i) {
        const std::int32_t t = setup.band_list[std::size_t(i)];
        draw_triangle(buf, setup.triangles[std::size_t(t)], t, sp);
    }
    return resolve_band(dst, buf, setup, sp, options.min_normal_z, options.height);
}

/// This thread's band scratch, kept between calls. Not inlined, so that the band code works on a
/// plain reference rather than re-deriving the thread-local address (__tls_get_addr) per access.
[[gnu::noinline]] BandBuffer& thread_band_buffer()
{
    thread_local BandBuffer buf;
    return buf;
}

// Fresh memory is expensive on the VMs this runs on: first touching it costs ~10 ms per MB in
// 4 KiB page faults against ~1 ms per MB with 2 MiB pages (bench/bench_rasterize.cpp, "Fresh"),
// and a 9 MP result is 432 MB. Large buffers are therefore reserved and advised as transparent
// huge pages before their first touch (a no-op where THP is off or unsupported).
void advise_huge_pages(void* data, std::size_t bytes)
{
#if defined(__linux__) && defined(MADV_HUGEPAGE)
    constexpr std::uintptr_t kHuge = std::uintptr_t(1) << 21;
    if (bytes < 2 * kHuge) return;
    const std::uintptr_t begin =
        (reinterpret_cast<std::uintptr_t>(data) + kHuge - 1) & ~(kHuge - 1);
    const std::uintptr_t end = (reinterpret_cast<std::uintptr_t>(data) + bytes) & ~(kHuge - 1);
    if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
    (void)data;
    (void)bytes;
#endif
}

template <class T>
void size_buffer(std::vector<T>& v, std::size_t n)
{
    if (v.size() == n) return;
    if (v.capacity() < n) {
        std::vector<T>().swap(v);
        v.reserve(n);
        advise_huge_pages(v.data(), n * sizeof(T));
    }
    v.resize(n);
}

void ensure_size(RasterResult& dst, const Box2i& area)
{
    const int width = area.empty() ? 0 : area.width(), height = area.empty() ? 0 : area.height();
    const std::size_t n = std::size_t(width) * std::size_t(height);
    dst.x0 = area.xmin;
    dst.y0 = area.ymin;
    dst.width = width;
    dst.height = height;
    for (auto* v : {&dst.normal_x, &dst.normal_y, &dst.normal_z, &dst.position_x, &dst.position_y,
                    &dst.position_z, &dst.depth, &dst.mask, &dst.bary0, &dst.bary1, &dst.bary2})
        size_buffer(*v, n);
    size_buffer(dst.triangle, n);
}

}  // namespace

void rasterize(RasterResult& dst, const Mesh& mesh, const Camera& camera,
               const RasterOptions& options)
{
    // Scratch is kept per thread between calls so that repeated rasterisations touch no fresh
    // memory (see advise_huge_pages); the results never depend on what it held before. Bound to
    // a reference so that the bands running on other threads use this thread's instance.
    thread_local RasterSetup t_setup;
    RasterSetup& setup = t_setup;
    render::setup_raster(setup, mesh, camera, options, kBandRows);
    const SamplePattern sp = render::make_sample_pattern(options.coverage_samples);
    // The buffers: the whole frame, or with crop_to_roi the region (the frame when it is empty).
    Box2i area{0, 0, options.width - 1, options.height - 1};
    if (options.crop_to_roi && !setup.region.empty()) area = setup.region;
    ensure_size(dst, area);

    const int nbands = int(setup.band_begin.size()) - 1;
    std::vector<BandStats> stats(static_cast<std::size_t>(nbands));
    parallel_for(0, nbands, 1, [&](std::int64_t b0, std::int64_t b1) {
        BandBuffer& buf = thread_band_buffer();
        for (int b = int(b0); b < int(b1); ++b)
            stats[std::size_t(b)] = rasterize_band(dst, buf, setup, sp, options, b);
    });

    Box2i bbox;
    float max_height = -std::numeric_limits<float>::infinity();
    for (const BandStats& s : stats) {
        if (s.bbox.empty()) continue;
        max_height = std::max(max_height, s.max_height);
        if (bbox.empty()) {
            bbox = s.bbox;
            continue;
        }
        bbox.xmin = std::min(bbox.xmin, s.bbox.xmin);
        bbox.ymin = std::min(bbox.ymin, s.bbox.ymin);
        bbox.xmax = std::max(bbox.xmax, s.bbox.xmax);
        bbox.ymax = std::max(bbox.ymax, s.bbox.ymax);
    }
    dst.bbox = bbox;
    dst.max_height = bbox.empty() ? 0.0f : max_height;
    if (bbox.empty()) return;
    const double zref = double(dst.max_height) + 1.0;
    parallel_for(bbox.ymin, bbox.ymax + 1, kBandRows, [&](std::int64_t y0, std::int64_t y1) {
        for (std::int64_t y = y0; y < y1; ++y)
            for (int x = bbox.xmin; x <= bbox.xmax; ++x) {
                const std::size_t p = dst.index(x, int(y));
                if (dst.mask[p] > 0.0f) dst.depth[p] = float(zref - double(dst.position_z[p]));
            }
    });
}

RasterResult rasterize(const Mesh& mesh, const Camera& camera, const RasterOptions& options)
{
    RasterResult result;
    rasterize(result, mesh, camera, options);
    return result;
}

}  // namespace facerelight
