# bench/shots: flicker of decomposed shots with and without the shot-level options, and the cost
# per frame of a long sequence (docs/sequences.md). Included from bench/CMakeLists.txt with
# add_subdirectory(shots). bench_shots runs the built `facerelight` host.
add_executable(bench_shots bench_shots.cpp)
target_link_libraries(bench_shots PRIVATE facerelight_decompose nlohmann_json::nlohmann_json)
target_compile_definitions(bench_shots PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  FACERELIGHT_HOST="$<TARGET_FILE:facerelight>")
add_dependencies(bench_shots facerelight plugin_decompose)
