# tests of facerelight::decompose — refine (sources are added to test_decompose): synthetic
# heightfields with known truth, and the pipeline end to end on a shared portrait.
target_sources(test_decompose PRIVATE
  test_refine_geometry.cpp
  test_refine_pipeline.cpp)
