// The settings of the accuracy/cost sweep: every knob that trades accuracy for time (DESIGN §9),
// each moved alone away from the library's defaults.
#pragma once

#include <facerelight/decompose.h>
#include <facerelight/relight.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace facerelight::accuracy {

struct Setting {
    std::string name;  // "fit iterations 2", …
    std::string knob;  // the knob it moves ("default" for the defaults)
    DecomposeOptions decompose;
    RelightOptions relight;
    /// Relight the targets with cast shadows of this softness (px); nullopt: no shadows.
    std::optional<float> shadows;
};

/// The defaults first, then the thesis's Algorithm 1, then each knob's values.
std::vector<Setting> sweep_settings();

/// The synthetic cases the sweep scores (name, description of synthetic_face.h): a clean face,
/// then each effect alone, a random SH light, a style, a dark skin tone, the real albedo, and
/// everything at once.
std::vector<std::pair<std::string, std::string>> sweep_cases();

}  // namespace facerelight::accuracy
