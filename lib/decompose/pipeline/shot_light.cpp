#include "shot_light.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <nlohmann/json.hpp>

namespace facerelight {

void restate_light(Image& out, int face, const ShLight& light)
{
    const char* rgb[3] = {"R", "G", "B"};
    const char* xyz[3] = {"X", "Y", "Z"};
    const float* n[3];
    float* shading[3];
    float* albedo[3];
    for (int c = 0; c < 3; ++c) {
        const Channel* nc = out.find(aov::channel(face, "N", ""), xyz[c]);
        Channel* sc = out.find(aov::channel(face, "shading", ""), rgb[c]);
        Channel* ac = out.find(aov::channel(face, "albedo", ""), rgb[c]);
        if (!nc || !sc || !ac)
            throw Error("restate_light: face " + std::to_string(face) +
                        " has no N, shading or albedo layer");
        n[c] = nc->data();
        shading[c] = sc->mutable_data();
        albedo[c] = ac->mutable_data();
    }
    const std::int64_t count = std::int64_t(out.pixel_count());
    parallel_for(0, count, 16384, [&](std::int64_t b, std::int64_t e) {
        for (std::int64_t i = b; i < e; ++i) {
            const float x = n[0][i], y = n[1][i], z = n[2][i];
            if (x == 0.0f && y == 0.0f && z == 0.0f) continue;  // outside the face
            for (int c = 0; c < 3; ++c) {
                const float s_new = light.shade(c, x, y, z);
                const float s_old = shading[c][i];
                if (s_old > 1e-3f && s_new > 1e-3f) albedo[c][i] *= s_old / s_new;
                shading[c][i] = s_new;
            }
        }
    });
    aov::set_sh(out, face, light);
}

void add_fit_entry(Image& out, int face, const std::string& key, const std::string& json)
{
    const std::string name = aov::attribute(face, "fit");
    nlohmann::ordered_json j = nlohmann::ordered_json::object();
    if (auto s = out.metadata().get_string(name)) j = nlohmann::ordered_json::parse(*s);
    j[key] = nlohmann::ordered_json::parse(json);
    out.metadata().set_string(name, j.dump());
}

}  // namespace facerelight
