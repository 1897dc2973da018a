// The "refine" entry of facerelight:fit (DESIGN §5): the refinement's parameters and result.
#pragma once

#include <facerelight/refine.h>

#include <nlohmann/json.hpp>

namespace facerelight {

/// {"parameters": {...every RefineOptions field...}, "grid": [w, h], "step", "unknowns",
/// "iterations", "solver", "pixels", change and normal-change statistics, residuals,
/// "timings_ms": {...}, "warning" (when set)}.
nlohmann::ordered_json refine_json(const RefineResult& result, const RefineOptions& options);

}  // namespace facerelight
