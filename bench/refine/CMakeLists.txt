# bench/refine: accuracy and cost of the geometry refinement (refine.h) with the real pipeline on
# Extended Yale B (docs/REFERENCE_FIGURES.md), sharing bench/yale's protocol code. Included from
# bench/CMakeLists.txt with add_subdirectory(refine).
add_executable(refine_eval refine_eval.cpp ${PROJECT_SOURCE_DIR}/bench/yale/yale_protocol.cpp)
target_include_directories(refine_eval PRIVATE ${PROJECT_SOURCE_DIR}/bench/yale)
target_link_libraries(refine_eval PRIVATE facerelight::decompose nlohmann_json::nlohmann_json)
target_compile_definitions(refine_eval PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
