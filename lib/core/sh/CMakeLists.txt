# facerelight::core — sh: the SH basis of DESIGN §4, projections, rotations, conversions.
target_sources(facerelight_core PRIVATE
  sh_basic.cpp
  sh_basis_map.cpp
  sh_convert_deep3d.cpp
  sh_convert_dpr.cpp
  sh_convert_order1.cpp
  sh_convert_sfsnet.cpp
  sh_directional.cpp
  sh_from_radiance.cpp
  sh_project_latlong.cpp
  sh_rotate.cpp
  sh_shade.cpp
  sh_thesis_table1.cpp)
