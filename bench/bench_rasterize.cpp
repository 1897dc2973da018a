// Cost of rasterize(): a face-sized mesh (~1500 px across) in a 9 MP frame (3000 × 3000).
//
// The mesh is a unit icosphere subdivided `level` times (level 4: 5120 triangles, about the
// visible part of the 3448-vertex Surrey Face Model; level 6: 81920), scaled to 750 px radius.
// Arguments: level, coverage sub-samples per axis, threads. "Reuse" rasterises into the same
// RasterResult every iteration (steady state); "Fresh" allocates a new full-frame result each
// time (the cost of a single decomposition); "Roi" restricts the work to the face's box.
#include <facerelight/parallel.h>
#include <facerelight/rasterize.h>

#include <benchmark/benchmark.h>

#include "icosphere.h"

#include <Eigen/Geometry>

#include <cmath>
#include <map>
#include <utility>

namespace {

using namespace facerelight;

constexpr int kFrame = 3000;
constexpr float kRadius = 750.0f;

const Mesh& face_mesh(int level)
{
    static std::map<int, Mesh> cache;
    auto it = cache.find(level);
    if (it == cache.end()) it = cache.emplace(level, test::icosphere(level)).first;
    return it->second;
}

Camera face_camera()
{
    Camera c;
    c.rotation =
        Eigen::AngleAxisf(0.3f, Eigen::Vector3f(0.2f, 1, 0.1f).normalized()).toRotationMatrix();
    c.scale = kRadius;
    c.translation = {1400.5f, 1550.25f};
    return c;
}

RasterOptions options(const benchmark::State& state)
{
    RasterOptions o;
    o.width = kFrame;
    o.height = kFrame;
    o.coverage_samples = int(state.range(1));
    return o;
}

void report(benchmark::State& state, const RasterResult& r)
{
    state.counters["face_px"] = double(r.bbox.width()) * double(r.bbox.height());
    state.counters["triangles"] = double(face_mesh(int(state.range(0))).triangles.size());
}

void BM_RasterizeReuse(benchmark::State& state)
{
    set_thread_count(int(state.range(2)));
    const Mesh& mesh = face_mesh(int(state.range(0)));
    const Camera cam = face_camera();
    const RasterOptions o = options(state);
    RasterResult r;
    rasterize(r, mesh, cam, o);  // allocate outside the timing
    for (auto _ : state) {
        rasterize(r, mesh, cam, o);
        benchmark::DoNotOptimize(r.mask.data());
    }
    report(state, r);
}

void BM_RasterizeFresh(benchmark::State& state)
{
    set_thread_count(int(state.range(2)));
    const Mesh& mesh = face_mesh(int(state.range(0)));
    const Camera cam = face_camera();
    const RasterOptions o = options(state);
    Box2i bbox;
    for (auto _ : state) {
        RasterResult r = rasterize(mesh, cam, o);
        benchmark::DoNotOptimize(r.mask.data());
        bbox = r.bbox;
    }
    state.counters["face_px"] = double(bbox.width()) * double(bbox.height());
}

void BM_RasterizeRoi(benchmark::State& state)
{
    set_thread_count(int(state.range(2)));
    const Mesh& mesh = face_mesh(int(state.range(0)));
    const Camera cam = face_camera();
    RasterOptions o = options(state);
    o.roi = {1400 - 760, 1550 - 760, 1400 + 760, 1550 + 760};
    RasterResult r;
    rasterize(r, mesh, cam, o);
    for (auto _ : state) {
        rasterize(r, mesh, cam, o);
        benchmark::DoNotOptimize(r.mask.data());
    }
    report(state, r);
}

void BM_VertexNormals(benchmark::State& state)
{
    const Mesh& mesh = face_mesh(int(state.range(0)));
    for (auto _ : state) benchmark::DoNotOptimize(vertex_normals(mesh).data());
    state.counters["triangles"] = double(mesh.triangles.size());
}

}  // namespace

BENCHMARK(BM_RasterizeReuse)
    ->ArgNames({"level", "samples", "threads"})
    ->Args({4, 4, 1})
    ->Args({4, 4, 2})
    ->Args({6, 4, 2})
    ->Args({4, 1, 2})
    ->Args({4, 8, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RasterizeFresh)
    ->ArgNames({"level", "samples", "threads"})
    ->Args({4, 4, 1})
    ->Args({4, 4, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_RasterizeRoi)
    ->ArgNames({"level", "samples", "threads"})
    ->Args({4, 4, 2})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_VertexNormals)->Arg(4)->Arg(6)->Unit(benchmark::kMicrosecond);

BENCHMARK_MAIN();
