// TEMPORARY — delete this file when the `sh` branch (lib/core/sh/sh_rotate.cpp,
// sh_project_latlong.cpp) is merged.
//
// sh.h declares sh_rotate_view_axis and sh_project_latlong, which the lighting code calls for
// sh/env lights; their implementations land on another branch. Until then these WEAK definitions
// let the library link; each throws, so nothing silently computes a wrong lighting. The strong
// definitions from lib/core/sh/ replace them at link time with no other change.
#include <facerelight/error.h>
#include <facerelight/sh.h>

namespace facerelight {

__attribute__((weak)) ShLight sh_rotate_view_axis(const ShLight&, float)
{
    throw Error("sh_rotate_view_axis is not available yet (pending: the sh branch)");
}

__attribute__((weak)) ShLight sh_project_latlong(const float*, const float*, const float*, int, int,
                                                 float)
{
    throw Error("sh_project_latlong is not available yet (pending: the sh branch)");
}

}  // namespace facerelight
