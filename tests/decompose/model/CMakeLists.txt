# tests of facerelight::decompose — model (sources are added to test_decompose)
target_sources(test_decompose PRIVATE test_face_model.cpp test_model_files.cpp test_toml_lite.cpp)
