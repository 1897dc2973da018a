# bench/yale: the Extended Yale B accuracy/cost evaluation of the albedo + lighting methods
# (docs/REFERENCE_FIGURES.md). Included from bench/CMakeLists.txt with add_subdirectory(yale).
add_executable(yale_eval yale_eval.cpp yale_protocol.cpp)
target_link_libraries(yale_eval PRIVATE facerelight::decompose)
target_compile_definitions(yale_eval PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
