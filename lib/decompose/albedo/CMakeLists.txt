# facerelight::decompose — albedo: lighting + albedo estimation (thesis Algorithm 1 and the robust
# default) and photometric stereo (the reference normals of the multi-light evaluation).
target_sources(facerelight_decompose PRIVATE
  albedo_common.cpp
  albedo_confidence.cpp
  albedo_robust.cpp
  albedo_thesis.cpp
  estimate_albedo.cpp
  nnls.cpp
  photometric_stereo.cpp
  sh_normal_equations.cpp)
