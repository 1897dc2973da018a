# facerelight::decompose — fit: camera, identity, expression and contour fit to landmarks.
target_sources(facerelight_decompose PRIVATE
  contour_correspondences.cpp
  depth_buffer.cpp
  estimate_camera.cpp
  fit_face_model.cpp
  fit_json.cpp
  nnls.cpp
  pose_angles.cpp)
