# tests of facerelight::decompose — albedo (sources are added to test_decompose). The Yale data test
# shares the protocol code of bench/yale.
target_sources(test_decompose PRIVATE
  test_albedo_edge_cases.cpp
  test_albedo_robust.cpp
  test_albedo_thesis.cpp
  test_photometric_stereo.cpp
  test_sh_normal_equations.cpp
  test_yale.cpp
  ${PROJECT_SOURCE_DIR}/bench/yale/yale_protocol.cpp)
target_include_directories(test_decompose PRIVATE ${PROJECT_SOURCE_DIR}/bench/yale)
