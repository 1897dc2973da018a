# facerelight::core — lighting: lights, scenes, styles (DESIGN §7), their JSON files and the
# style library.
target_sources(facerelight_core PRIVATE
  env_map.cpp
  find_style.cpp
  json_reader.cpp
  parse_scene.cpp
 
  save_style.cpp
  scene_to_sh.cpp
  transform_scene.cpp)
