# facerelight::decompose — landmarks: .pts I/O, face detection and the 68 dlib landmarks.
# landmark_detector.cpp is the only translation unit that includes dlib (~18 s, ~730 MiB).
target_sources(facerelight_decompose PRIVATE
  detection_plan.cpp
  landmark_detector.cpp
  landmark_error.cpp
  predictor_cache.cpp
  pts_io.cpp
  resample8.cpp)
