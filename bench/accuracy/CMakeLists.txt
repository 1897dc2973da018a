# bench/accuracy: what accuracy costs in time (DESIGN §9). Included from bench/CMakeLists.txt.
#   facerelight_accuracy  the synthetic ground truth (faces with known everything) and the metrics;
#                         also compiled into test_decompose by tests/bench
#   synth_faces           writes synthetic cases (photo, exact landmarks, ground-truth AOVs)
#   accuracy_sweep        every accuracy knob vs time on Yale B, synthetic faces and portraits
#                         (scripts/accuracy.sh runs it and draws the plot)
add_library(facerelight_accuracy STATIC
  accuracy_metrics.cpp
  albedo_texture.cpp
  photo_effects.cpp
  synthetic_case.cpp
  synthetic_face.cpp)
target_include_directories(facerelight_accuracy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(facerelight_accuracy PUBLIC facerelight::decompose
  PRIVATE OpenImageIO::OpenImageIO nlohmann_json::nlohmann_json)

add_executable(synth_faces synth_faces.cpp sweep_settings.cpp)
target_link_libraries(synth_faces PRIVATE facerelight_accuracy)
target_compile_definitions(synth_faces PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

add_executable(accuracy_sweep
  accuracy_sweep.cpp
  accuracy_report.cpp
  portrait_eval.cpp
  sweep_settings.cpp
  synthetic_eval.cpp
  ${PROJECT_SOURCE_DIR}/bench/yale/yale_pipeline.cpp
  ${PROJECT_SOURCE_DIR}/bench/yale/yale_protocol.cpp)
target_include_directories(accuracy_sweep PRIVATE ${PROJECT_SOURCE_DIR}/bench/yale)
target_link_libraries(accuracy_sweep PRIVATE facerelight_accuracy nlohmann_json::nlohmann_json)
target_compile_definitions(accuracy_sweep PRIVATE FACERELIGHT_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
