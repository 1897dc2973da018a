# facerelight::decompose — pipeline
target_sources(facerelight_decompose PRIVATE placeholder.cpp)
