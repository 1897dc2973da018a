# tests of facerelight::core — image
target_sources(test_core PRIVATE test_image.cpp test_image_io.cpp test_exr_structure.cpp)
