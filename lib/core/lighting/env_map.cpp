#include "lighting/env_map.h"

#include <facerelight/error.h>
#include <facerelight/image_io.h>

namespace facerelight::lighting_detail {

ShLight load_env_sh(const std::string& path, float rotate_deg)
{
    const Image map = read_image(path);
    const Channel* r = map.find("", "R");
    const Channel* g = map.find("", "G");
    const Channel* b = map.find("", "B");
    if (!r || !g || !b) {
        // A grey map: one channel (Y, or the only one) for all three.
        const Channel* y = map.find("", "Y");
        if (!y && map.channels().size() == 1) y = &map.channels().front();
        if (!y) throw Error(path + ": an environment map needs channels R, G, B (or one channel)");
        r = g = b = y;
    }
    if (map.width() < 2 || map.height() < 2)
        throw Error(path + ": an environment map needs at least 2x2 pixels");
    return sh_project_latlong(r->data(), g->data(), b->data(), map.width(), map.height(),
                              rotate_deg);
}

}  // namespace facerelight::lighting_detail
