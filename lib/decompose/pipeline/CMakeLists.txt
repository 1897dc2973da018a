# facerelight::decompose — pipeline: photo → AOV image (decompose.h).
target_sources(facerelight_decompose PRIVATE decomposer.cpp aov_writer.cpp shot_state.cpp
  shot_identity.cpp shot_light.cpp)
