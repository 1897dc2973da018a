# facerelight::decompose — refine: shading-based refinement of the fitted geometry (refine.h).
target_sources(facerelight_decompose PRIVATE
  depth_system.cpp
  known_albedo_light.cpp
  refine_aov.cpp
  refine_geometry.cpp
  refine_grid.cpp
  refine_json.cpp
  shading_weights.cpp)
