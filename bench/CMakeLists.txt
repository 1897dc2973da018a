# benchmarks (Google Benchmark). bench_fit: the landmark fit on the shared .pts images, beside
# eos's measured figures (shared/docs/ENVIRONMENT.md).
find_package(benchmark CONFIG REQUIRED)

add_executable(bench_fit bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE facerelight_decompose benchmark::benchmark)
target_compile_definitions(bench_fit PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# bench_rasterize: the rasteriser at image sizes up to 9 MP.
add_executable(bench_rasterize bench_rasterize.cpp)
target_link_libraries(bench_rasterize PRIVATE facerelight_decompose benchmark::benchmark)

# bench_relight: each relight pass type, time per megapixel.
add_executable(bench_relight bench_relight.cpp)
target_link_libraries(bench_relight PRIVATE facerelight_core benchmark::benchmark)

# yale_eval: the Extended Yale B protocol of shared/docs/REFERENCE_FIGURES.md.
add_subdirectory(yale)

# bench_shots: flicker of decomposed sequences and the per-frame cost (docs/sequences.md).
add_subdirectory(shots)
