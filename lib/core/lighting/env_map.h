// Env lights: a lat-long map file projected to this project's SH basis.
#pragma once

#include <facerelight/sh.h>

#include <string>

namespace facerelight::lighting_detail {

/// Reads the lat-long map at `path` (any format read_image reads; R,G,B or a single channel) and
/// returns its irradiance SH (sh_project_latlong) after turning it by `rotate_deg` about +y.
/// Throws Error naming the file.
ShLight load_env_sh(const std::string& path, float rotate_deg);

}  // namespace facerelight::lighting_detail
