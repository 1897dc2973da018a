# tests of facerelight::decompose — landmarks (sources are added to test_decompose)
target_sources(test_decompose PRIVATE
  test_detection_plan.cpp
  test_landmark_detector.cpp
  test_predictor_cache.cpp
  test_pts_io.cpp
  test_resample8.cpp)
