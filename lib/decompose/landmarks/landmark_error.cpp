// Normalised mean landmark error (300-W inter-ocular normalisation).
#include <facerelight/error.h>
#include <facerelight/landmarks.h>

namespace facerelight {

double landmark_error(const Landmarks& points, const Landmarks& reference)
{
    // Outer eye corners: points 37 and 46 of the 1-based markup.
    const double iod = (reference[36] - reference[45]).cast<double>().norm();
    if (!(iod > 0.0))
        throw Error("landmark_error: the reference's outer eye corners (points 37, 46) coincide");
    double sum = 0.0;
    for (int i = 0; i < kLandmarkCount; ++i)
        sum += (points[std::size_t(i)] - reference[std::size_t(i)]).cast<double>().norm();
    return sum / kLandmarkCount / iod;
}

}  // namespace facerelight
