# facerelight::core — color: OCIO config loading, name resolution, conversions (DESIGN §6).
target_sources(facerelight_core PRIVATE
  color_config.cpp linear_matrix.cpp apply_processor.cpp convert.cpp input_color_space.cpp
  prepare_for_output.cpp color_convert_aov.cpp to_srgb8.cpp session_color.cpp)
