# facerelight::core — sh: the SH basis of DESIGN §4, projections, rotations, conversions.
target_sources(facerelight_core PRIVATE
  sh_basic.cpp
  sh_directional.cpp
  sh_from_radiance.cpp
  sh_project_latlong.cpp
  sh_rotate.cpp
  sh_shade.cpp)
