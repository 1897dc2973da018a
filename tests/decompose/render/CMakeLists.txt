#tests of facerelight::decompose — render(sources are added to test_decompose)
target_sources(
    test_decompose PRIVATE test_rasterize.cpp test_rasterize_sphere.cpp test_vertex_normals.cpp)
