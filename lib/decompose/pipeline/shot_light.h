// Applying a shot's smoothed light to a decomposed frame (shot.h, item 2).
#pragma once

#include <facerelight/image.h>
#include <facerelight/sh.h>

#include <string>

namespace facerelight {

/// Replaces face `face`'s lighting in the AOV image `out` by `light`: facerelight:sh, the
/// shading layer re-evaluated on the face's normals, and the albedo rescaled by
/// shading_old / shading_new per pixel and channel where both exceed 1e-3 (elsewhere — attached
/// shadow, outside — it is kept), so that albedo · shading is unchanged.
void restate_light(Image& out, int face, const ShLight& light);

/// Adds `key`: `json` (a JSON value) to face `face`'s facerelight:fit object.
void add_fit_entry(Image& out, int face, const std::string& key, const std::string& json);

}  // namespace facerelight
