# benchmarks (Google Benchmark). bench_fit: the landmark fit on the shared .pts images, beside
# eos's measured figures (shared/docs/ENVIRONMENT.md).
find_package(benchmark CONFIG REQUIRED)

add_executable(bench_fit bench_fit.cpp)
target_link_libraries(bench_fit PRIVATE facerelight_decompose benchmark::benchmark)
target_compile_definitions(bench_fit PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
