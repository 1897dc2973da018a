# tests of facerelight::core — lighting (sources are added to test_core)
target_sources(test_core PRIVATE
  test_lighting_parse.cpp
  test_lighting_transform.cpp
  test_style_library.cpp)
