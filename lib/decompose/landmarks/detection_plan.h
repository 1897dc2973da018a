// The dlib-free parts of detect(): which scales to scan, and merging the faces of several passes.
#pragma once

#include <facerelight/export.h>
#include <facerelight/landmarks.h>

#include <vector>

namespace facerelight {

/// The scales of detect()'s passes, in order (the ladder documented at DetectOptions): the first
/// is min(1, max_detect_side / longest side); with UpsamplePolicy::Never it is the only one.
/// Throws Error for invalid options.
FACERELIGHT_API std::vector<float> detection_scales(int width, int height,
                                                    const DetectOptions& options);

/// True when two boxes are one face: IoU > 0.5, or 70 % of the smaller box inside the larger.
FACERELIGHT_API bool same_face(const FaceBox& a, const FaceBox& b);

/// Adds one pass's faces to `faces`: a face that is the same_face() as one already there
/// replaces it only if its score is higher; the others are appended.
FACERELIGHT_API void merge_faces(std::vector<DetectedFace>& faces,
                                 const std::vector<DetectedFace>& found);

/// Sorts largest first (DetectedFace::size()), ties by higher score, then by position.
FACERELIGHT_API void sort_faces(std::vector<DetectedFace>& faces);

}  // namespace facerelight
