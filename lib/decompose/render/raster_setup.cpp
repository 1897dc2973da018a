// Setup stage of rasterize(): validation, projection, triangle edge equations, binning.
#include "raster_setup.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <string>

namespace facerelight::render {
namespace {

void validate(const Mesh& mesh, const Camera& camera, const RasterOptions& options)
{
    if (options.width < 1 || options.height < 1 || options.width > kMaxImageSize ||
        options.height > kMaxImageSize)
        throw Error("rasterize: output size " + std::to_string(options.width) + "x" +
                    std::to_string(options.height) + " is outside 1 .. " +
                    std::to_string(kMaxImageSize));
    if (options.coverage_samples < 1 || options.coverage_samples > kMaxCoverageSamples)
        throw Error("rasterize: coverage_samples " + std::to_string(options.coverage_samples) +
                    " is outside 1 .. " + std::to_string(kMaxCoverageSamples));
    if (!(options.min_normal_z < 1.0f))
        throw Error("rasterize: min_normal_z " + std::to_string(options.min_normal_z) +
                    " must be below 1");
    if (!camera.rotation.allFinite() || !camera.translation.allFinite() ||
        !std::isfinite(camera.scale) || !(camera.scale > 0.0f))
        throw Error("rasterize: camera is not finite or its scale " + std::to_string(camera.scale) +
                    " is not positive");
    const Eigen::Index nv = mesh.vertices.cols();
    for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (mesh.triangles[t][k] < 0 || mesh.triangles[t][k] >= nv)
                throw Error("rasterize: triangle " + std::to_string(t) + " has vertex index " +
                            std::to_string(mesh.triangles[t][k]) + " outside [0, " +
                            std::to_string(nv) + ")");
    if (options.model_normals && options.model_normals->cols() != nv)
        throw Error("rasterize: model_normals has " +
                    std::to_string(options.model_normals->cols()) + " columns for " +
                    std::to_string(nv) + " vertices");
}

Box2i raster_region(const RasterOptions& options)
{
    Box2i r{0, 0, options.width - 1, options.height - 1};
    if (!options.roi.empty()) {
        r.xmin = std::max(r.xmin, options.roi.xmin);
        r.ymin = std::max(r.ymin, options.roi.ymin);
        r.xmax = std::min(r.xmax, options.roi.xmax);
        r.ymax = std::min(r.ymax, options.roi.ymax);
    }
    return r;
}

void project_vertices(std::vector<ProjectedVertex>& out, const Mesh& mesh, const Camera& camera)
{
    const Eigen::Matrix3d r = camera.rotation.cast<double>();
    const double s = camera.scale, tx = camera.translation.x(), ty = camera.translation.y();
    out.resize(std::size_t(mesh.vertices.cols()));
    parallel_for(0, std::int64_t(out.size()), 8192, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t v = b; v < e; ++v) {
            const Eigen::Vector3d X = mesh.vertices.col(v).cast<double>();
            ProjectedVertex& p = out[std::size_t(v)];
            p.x = s * r.row(0).dot(X) + tx;
            p.y = ty - s * r.row(1).dot(X);
            p.h = s * r.row(2).dot(X);
            p.valid = std::abs(p.x) <= kMaxVertexCoordinate &&
                      std::abs(p.y) <= kMaxVertexCoordinate &&
                      std::abs(p.h) <= kMaxVertexCoordinate;  // also false for NaN
            p.fx = p.valid ? std::llround(p.x * double(kSubpixelOne)) : 0;
            p.fy = p.valid ? std::llround(p.y * double(kSubpixelOne)) : 0;
        }
    });
}

RasterTriangle setup_triangle(const std::array<int, 3>& tri, const std::vector<ProjectedVertex>& pv,
                              const Box2i& region, bool culling)
{
    RasterTriangle t;
    const ProjectedVertex* m[3] = {&pv[std::size_t(tri[0])], &pv[std::size_t(tri[1])],
                                   &pv[std::size_t(tri[2])]};
    if (!m[0]->valid || !m[1]->valid || !m[2]->valid) return t;
    const std::int64_t area_img = (m[1]->fx - m[0]->fx) * (m[2]->fy - m[0]->fy) -
                                  (m[1]->fy - m[0]->fy) * (m[2]->fx - m[0]->fx);
    if (area_img == 0) return t;
    // Counter-clockwise for the viewer (camera y up) is clockwise in image coordinates (y down).
    t.front = area_img < 0;
    if (culling && !t.front) return t;
    static constexpr std::uint8_t kFront[3] = {0, 2, 1}, kBack[3] = {0, 1, 2};
    const std::uint8_t* order = t.front ? kFront : kBack;
    std::int64_t xmin = INT64_MAX, xmax = INT64_MIN, ymin = INT64_MAX, ymax = INT64_MIN;
    for (int k = 0; k < 3; ++k) {
        const ProjectedVertex& p = *m[order[k]];
        t.corner[k] = order[k];
        t.vertex[k] = tri[order[k]];
        t.vx[k] = p.fx;
        t.vy[k] = p.fy;
        t.h[k] = p.h;
        xmin = std::min(xmin, p.fx);
        xmax = std::max(xmax, p.fx);
        ymin = std::min(ymin, p.fy);
        ymax = std::max(ymax, p.fy);
    }
    for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        const std::int64_t dx = t.vx[j] - t.vx[i], dy = t.vy[j] - t.vy[i];
        t.a[k] = -dy;
        t.b[k] = dx;
        const bool top_left = dy < 0 || (dy == 0 && dx > 0);
        t.bias[k] = top_left ? 0 : 1;
    }
    t.inv_area2 = 1.0 / double(area_img < 0 ? -area_img : area_img);
    // Pixels whose square [x − ½, x + ½] can hold a sample of the triangle.
    const std::int64_t half = kSubpixelOne / 2;
    t.px0 = int(std::max<std::int64_t>(region.xmin, ceil_div(xmin - half, kSubpixelOne)));
    t.px1 = int(std::min<std::int64_t>(region.xmax, floor_div(xmax + half, kSubpixelOne)));
    t.py0 = int(std::max<std::int64_t>(region.ymin, ceil_div(ymin - half, kSubpixelOne)));
    t.py1 = int(std::min<std::int64_t>(region.ymax, floor_div(ymax + half, kSubpixelOne)));
    if (t.px0 > t.px1 || t.py0 > t.py1) return t;
    // Geometric normal in camera space (y up), mesh order, from the unsnapped positions.
    const Eigen::Vector3d p0(m[0]->x, -m[0]->y, m[0]->h), p1(m[1]->x, -m[1]->y, m[1]->h),
        p2(m[2]->x, -m[2]->y, m[2]->h);
    const Eigen::Vector3d n = (p1 - p0).cross(p2 - p0);
    const double len = n.norm();
    t.face_normal = len > 0.0 ? Eigen::Vector3f((n / len).cast<float>())
                              : Eigen::Vector3f(0.0f, 0.0f, t.front ? 1.0f : -1.0f);
    t.valid = true;
    return t;
}

}  // namespace

SamplePattern make_sample_pattern(int n)
{
    SamplePattern sp;
    sp.n = n;
    for (int i = 0; i < n; ++i)
        sp.offset[i] = std::llround(((i + 0.5) / n - 0.5) * double(kSubpixelOne));
    const int count = n * n;
    std::vector<int> order(static_cast<std::size_t>(count));
    for (int s = 0; s < count; ++s) order[std::size_t(s)] = s;
    auto dist2 = [&](int s) {
        const std::int64_t ox = sp.offset[s % n], oy = sp.offset[s / n];
        return ox * ox + oy * oy;
    };
    std::stable_sort(order.begin(), order.end(), [&](int p, int q) { return dist2(p) < dist2(q); });
    sp.rank_sample[0] = -1;
    for (int r = 0; r < count; ++r) sp.rank_sample[r + 1] = order[std::size_t(r)];
    sp.full_mask = count == 64 ? ~std::uint64_t(0) : (std::uint64_t(1) << count) - 1;
    return sp;
}

void setup_raster(RasterSetup& dst, const Mesh& mesh, const Camera& camera,
                  const RasterOptions& options, int band_rows)
{
    validate(mesh, camera, options);
    dst.band_rows = band_rows;
    dst.region = raster_region(options);

    if (options.model_normals)
        dst.normals.noalias() = camera.rotation * *options.model_normals;
    else
        dst.normals.noalias() = camera.rotation * vertex_normals(mesh, options.normal_weighting);

    project_vertices(dst.vertices, mesh, camera);
    const std::int64_t nt = std::int64_t(mesh.triangles.size());
    dst.triangles.resize(std::size_t(nt));
    parallel_for(0, nt, 4096, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t t = b; t < e; ++t)
            dst.triangles[std::size_t(t)] =
                dst.region.empty() ? RasterTriangle{}
                                   : setup_triangle(mesh.triangles[std::size_t(t)], dst.vertices,
                                                    dst.region, options.backface_culling);
    });

    // Counting sort of the valid triangles into bands, in triangle order.
    const int nbands = (options.height + band_rows - 1) / band_rows;
    dst.band_begin.assign(std::size_t(nbands) + 1, 0);
    for (const RasterTriangle& t : dst.triangles)
        if (t.valid)
            for (int b = t.py0 / band_rows; b <= t.py1 / band_rows; ++b)
                ++dst.band_begin[std::size_t(b) + 1];
    for (int b = 0; b < nbands; ++b) dst.band_begin[std::size_t(b) + 1] += dst.band_begin[b];
    dst.band_list.resize(std::size_t(dst.band_begin.back()));
    dst.band_fill.assign(dst.band_begin.begin(), dst.band_begin.end() - 1);
    for (std::int64_t i = 0; i < nt; ++i) {
        const RasterTriangle& t = dst.triangles[std::size_t(i)];
        if (t.valid)
            for (int b = t.py0 / band_rows; b <= t.py1 / band_rows; ++b)
                dst.band_list[std::size_t(dst.band_fill[std::size_t(b)]++)] = std::int32_t(i);
    }
}

}  // namespace facerelight::render
