# tests of facerelight::decompose — fit (sources are added to test_decompose)
target_sources(test_decompose PRIVATE
  test_camera.cpp
  test_fit_fixed_identity.cpp
  test_fit_real.cpp
  test_fit_synthetic.cpp
  test_nnls.cpp
  test_visibility.cpp)
