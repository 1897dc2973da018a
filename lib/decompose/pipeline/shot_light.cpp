#include "shot_light.h"

#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <nlohmann/json.hpp>

namespace facerelight {

namespace {

/// shading ← B(n)·L, albedo ← albedo · s_old / s_new (where both are above 1e-3), over `count`
/// pixels; pixels whose normal is (0, 0, 0) are outside the face and left alone.
void restate_pixels(const float* const* n, float* const* shading, float* const* albedo,
                    std::int64_t count, const ShLight& light)
{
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
}

}  // namespace

void restate_light(Image& out, int face, const ShLight& light)
{
    const char* rgb[3] = {"R", "G", "B"};
    const char* xyz[3] = {"X", "Y", "Z"};
    const Channel* nc[3];
    Channel* sc[3];
    Channel* ac[3];
    bool windowed = true;
    for (int c = 0; c < 3; ++c) {
        nc[c] = out.find(aov::channel(face, "N", ""), xyz[c]);
        sc[c] = out.find(aov::channel(face, "shading", ""), rgb[c]);
        ac[c] = out.find(aov::channel(face, "albedo", ""), rgb[c]);
        if (!nc[c] || !sc[c] || !ac[c])
            throw Error("restate_light: face " + std::to_string(face) +
                        " has no N, shading or albedo layer");
        for (const Channel* ch :
             {nc[c], static_cast<const Channel*>(sc[c]), static_cast<const Channel*>(ac[c])})
            windowed = windowed && ch->window() && ch->window()->outside == 0.0f &&
                       ch->window()->box == nc[0]->window()->box;
    }
    if (!windowed) {
        const float* n[3];
        float* shading[3];
        float* albedo[3];
        for (int c = 0; c < 3; ++c) {
            n[c] = nc[c]->data();
            shading[c] = sc[c]->mutable_data();
            albedo[c] = ac[c]->mutable_data();
        }
        restate_pixels(n, shading, albedo, std::int64_t(out.pixel_count()), light);
        aov::set_sh(out, face, light);
        return;
    }
    // A fresh decomposition's layers are windows of one box (Channel): the same per-pixel
    // update on the box's copies, stored as new windows (the outside is 0 and stays 0).
    const ChannelWindow& box = *nc[0]->window();
    const std::size_t count = std::size_t(box.box.width()) * std::size_t(box.box.height());
    const float* n[3];
    std::shared_ptr<float> planes[6];
    float* shading[3];
    float* albedo[3];
    for (int c = 0; c < 3; ++c) {
        n[c] = nc[c]->window()->pixels.get();
        for (int k = 0; k < 2; ++k) {
            const Channel* from = k == 0 ? sc[c] : ac[c];
            planes[2 * c + k] = allocate_pixels(count);
            std::copy_n(from->window()->pixels.get(), count, planes[2 * c + k].get());
        }
        shading[c] = planes[2 * c].get();
        albedo[c] = planes[2 * c + 1].get();
    }
    restate_pixels(n, shading, albedo, std::int64_t(count), light);
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 2; ++k) {
            Channel* ch = k == 0 ? sc[c] : ac[c];
            ChannelWindow w = *ch->window();
            w.pixels = planes[2 * c + k];
            *ch = Channel(ch->name(), ch->type(), std::move(w));
        }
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
