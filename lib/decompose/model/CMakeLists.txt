# facerelight::decompose — model: the Surrey Face Model (eos format) and its companion files.
target_sources(facerelight_decompose PRIVATE
  binary_reader.cpp
  edge_topology_from_triangles.cpp
  face_model.cpp
  json_file.cpp
  load_face_model.cpp
  read_blendshapes.cpp
  read_edge_topology.cpp
  read_landmark_mapping.cpp
  read_model_contour.cpp
  read_morphable_model.cpp
  toml_lite.cpp)
