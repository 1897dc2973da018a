# tests of facerelight::decompose — pipeline
target_sources(test_decompose PRIVATE test_placeholder.cpp)
