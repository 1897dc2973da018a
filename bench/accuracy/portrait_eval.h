// Real portraits with human landmarks (the .pts images of ../shared/data/faces): the landmark
// NME of the detector, and the cost of a whole decomposition at the photos' own sizes
// (412 × 600 to 1920 × 1080) — the time axis of the sweep.
#pragma once

#include "yale_pipeline.h"

#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/image.h>
#include <facerelight/landmarks.h>

#include <cstdint>
#include <string>
#include <vector>

namespace facerelight::accuracy {

struct Portrait {
    std::string name;
    Image photo;                     // working space (linear)
    std::vector<std::uint8_t> srgb;  // the detector's 8-bit copy
    Landmarks truth{};               // the .pts, read 1-based (300-W)
};

/// The images of `dir` with a 300-W .pts file of the same name (human annotations; the 0-based
/// machine landmarks of the voc_* files are not ground truth and are left out).
std::vector<Portrait> load_portraits(const std::string& dir, const ColorConfig& color);

struct PortraitScore {
    double nme = 0;          // mean over the portraits whose face was found
    int found = 0;           // faces found near the annotated one
    int decomposed = 0;      // decompositions that succeeded
    yale::StageTimes times;  // mean over the portraits of the median over the repeats (ms)
};

/// NME of detect() (with options.detect) against the annotations — the detected face nearest to
/// the annotated one, missed if none lies within one inter-ocular distance — and the stage times
/// of `repeats` decompositions of each portrait. Without `measure_nme` only the times.
PortraitScore evaluate_portraits(const Decomposer& decomposer, const ColorConfig& color,
                                 const std::vector<Portrait>& portraits,
                                 const DecomposeOptions& options, int repeats,
                                 bool measure_nme = true);

}  // namespace facerelight::accuracy
