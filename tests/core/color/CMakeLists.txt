# tests of facerelight::core — color
target_sources(test_core PRIVATE test_color_config.cpp test_color_convert.cpp
  test_color_convert_aov.cpp)
