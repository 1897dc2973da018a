#tests of facerelight::decompose — refine(sources are added to test_decompose).The Yale data
#test shares the protocol code of bench / yale(added by tests / decompose / albedo).
target_sources(test_decompose PRIVATE test_refine_geometry.cpp)
