// Parsing of a synthetic case's description, and its lighting before effects (synthetic_face.h).
#include "synthetic_face.h"

#include <facerelight/error.h>

#include <cmath>
#include <random>
#include <sstream>
#include <vector>

namespace facerelight::accuracy {
namespace {

std::vector<std::string> split(const std::string& s, char sep)
{
    std::vector<std::string> out;
    std::string cell;
    std::stringstream ss(s);
    while (std::getline(ss, cell, sep)) out.push_back(cell);
    return out;
}

float number(const std::string& name, const std::string& key, const std::string& value)
{
    try {
        std::size_t used = 0;
        const float v = std::stof(value, &used);
        if (used != value.size() || !std::isfinite(v)) throw std::invalid_argument(value);
        return v;
    } catch (const std::exception&) {
        throw Error(name + ": " + key + "=" + value + ": expected a number");
    }
}

Light directional(float azimuth, float elevation, float intensity, const Eigen::Vector3f& color,
                  const std::string& name)
{
    Light l;
    l.type = LightType::Directional;
    l.name = name;
    l.direction = direction_from_azimuth_elevation(azimuth, elevation);
    l.intensity = intensity;
    l.color = color;
    return l;
}

Light ambient(float level, const std::string& name)
{
    Light l;
    l.type = LightType::Sh;
    l.name = name;
    for (int c = 0; c < 3; ++c) l.sh.at(c, 0) = level / kShK0;  // shading `level` everywhere
    return l;
}

}  // namespace

SyntheticCase parse_case(const std::string& name, const std::string& description)
{
    SyntheticCase c;
    c.name = name;
    c.description = description;
    for (const std::string& item : split(description, ':')) {
        if (item.empty()) continue;
        const std::size_t eq = item.find('=');
        if (eq == std::string::npos && c.light == LightSource::Style && c.style.empty()) {
            c.style = item;  // "light=style:NAME" was split at its ':'
            continue;
        }
        if (eq == std::string::npos) throw Error(name + ": '" + item + "' is not key=value");
        const std::string key = item.substr(0, eq);
        std::string value = item.substr(eq + 1);
        auto num = [&] { return number(name, key, value); };
        if (key == "seed") {
            c.seed = std::uint32_t(num());
        } else if (key == "size") {
            c.size = int(num());
            if (c.size < 64 || c.size > 4096) throw Error(name + ": size must be in [64, 4096]");
        } else if (key == "face") {
            c.face_px = num();
        } else if (key == "yaw") {
            c.yaw = num();
        } else if (key == "pitch") {
            c.pitch = num();
        } else if (key == "roll") {
            c.roll = num();
        } else if (key == "shape") {
            c.shape_sigma = num();
        } else if (key == "expression") {
            c.expression = num();
        } else if (key == "albedo") {
            if (value == "procedural")
                c.albedo = AlbedoSource::Procedural;
            else if (value == "real")
                c.albedo = AlbedoSource::Real;
            else if (value == "flat")
                c.albedo = AlbedoSource::Flat;
            else
                throw Error(name + ": albedo=" + value + ": expected procedural, real or flat");
        } else if (key == "tone") {
            c.tone = int(num());
        } else if (key == "light") {
            if (value == "sh") {
                c.light = LightSource::RandomSh;
            } else if (value == "rig") {
                c.light = LightSource::RandomRig;
            } else if (value == "style") {
                c.light = LightSource::Style;  // the name is the next item
                c.style.clear();
            } else {
                throw Error(name + ": light=" + value + ": expected style:NAME, sh or rig");
            }
        } else if (key == "key") {
            const std::vector<std::string> v = split(value, ',');
            if (v.size() != 2) throw Error(name + ": key=" + value + ": expected AZ,EL");
            c.key = Eigen::Vector2f(number(name, key, v[0]), number(name, key, v[1]));
        } else if (key == "exact") {
            c.exact = num() != 0.0f;
        } else if (key == "shadows") {
            if (value != "off") c.shadows = num();
        } else if (key == "specular") {
            c.specular = num();
        } else if (key == "roughness") {
            c.roughness = num();
        } else if (key == "cast") {
            const std::vector<std::string> v = split(value, ',');
            if (v.size() != 3) throw Error(name + ": cast=" + value + ": expected R,G,B");
            c.cast = Eigen::Vector3f(number(name, key, v[0]), number(name, key, v[1]),
                                     number(name, key, v[2]));
        } else if (key == "saturation") {
            c.saturation = num();
        } else if (key == "noise") {
            c.noise = num();
        } else if (key == "jpeg") {
            c.jpeg = int(num());
            if (c.jpeg < 0 || c.jpeg > 100) throw Error(name + ": jpeg must be in [0, 100]");
        } else {
            throw Error(name + ": unknown key '" + key + "'");
        }
    }
    if (c.light == LightSource::Style && c.style.empty())
        throw Error(name + ": light=style needs a style name (light=style:NAME)");
    return c;
}

Scene case_lighting(const SyntheticCase& c)
{
    // A generator separate from the geometry's, so that changing the light keeps the face.
    std::mt19937 rng(c.seed * 2654435761u + 17u);
    std::uniform_real_distribution<float> U(0.0f, 1.0f);
    auto uniform = [&](float a, float b) { return a + (b - a) * U(rng); };
    auto near_white = [&] {
        return Eigen::Vector3f(uniform(0.9f, 1.1f), uniform(0.9f, 1.1f), uniform(0.9f, 1.1f));
    };
    Scene s;
    switch (c.light) {
        case LightSource::Style: {
            if (c.style.empty()) throw Error(c.name + ": light=style needs a style name");
            s = find_style(c.style).scene;
            break;
        }
        case LightSource::RandomSh: {
            Light l = ambient(uniform(0.1f, 0.3f), "sh");
            const int n = 1 + int(U(rng) * 3.0f) % 3;
            for (int k = 0; k < n; ++k) {
                const Eigen::Vector3f d = direction_from_azimuth_elevation(uniform(-80.0f, 80.0f),
                                                                           uniform(-30.0f, 60.0f));
                l.sh += sh_directional(d, near_white(), k == 0 ? 1.0f : uniform(0.2f, 0.6f));
            }
            s.name = "random-sh";
            s.lights.push_back(l);
            break;
        }
        case LightSource::RandomRig: {
            const float az = uniform(-70.0f, 70.0f), el = uniform(-10.0f, 50.0f);
            const float key_az = c.key ? c.key->x() : az;
            s.lights.push_back(
                directional(key_az, c.key ? c.key->y() : el, 1.0f, near_white(), "key"));
            const int fills = int(U(rng) * 3.0f) % 3;
            for (int k = 0; k < fills; ++k)
                s.lights.push_back(directional(-std::copysign(uniform(20.0f, 80.0f), key_az),
                                               uniform(-20.0f, 30.0f), uniform(0.1f, 0.4f),
                                               near_white(), "fill" + std::to_string(k + 1)));
            s.lights.push_back(ambient(uniform(0.03f, 0.12f), "ambient"));
            s.name = "random-rig";
            break;
        }
    }
    if (s.name.empty()) s.name = c.style;
    return s;
}

}  // namespace facerelight::accuracy
