# tests of facerelight::decompose — pipeline (sources are added to test_decompose)
target_sources(test_decompose PRIVATE test_shot_state.cpp test_shot_identity.cpp)
