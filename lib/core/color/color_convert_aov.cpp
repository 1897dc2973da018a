// --colorconvert on an AOV image (DESIGN §5, §6; see color.h).
//
// Between linear spaces every colour layer (R,G,B, albedo, shading and their faceN. copies) is
// multiplied by the same 3×3 primaries matrix M, and every SH lighting L (3×9, rows R,G,B) becomes
// M·L (DESIGN §4), so that shading = B(n)·L stays consistent with the shading layer. Data layers
// (N, P, Z, mask, confidence) are never touched.
#include "color/color_impl.h"

#include <facerelight/error.h>
#include <facerelight/sh.h>

#include <algorithm>
#include <cctype>
#include <set>

namespace facerelight {
namespace {

bool all_digits(const std::string& s)
{
    return !s.empty() &&
           std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

// "albedo", "shading", "faceN.albedo", "faceN.shading" layers present in the image.
std::set<std::string> colour_layers(const Image& image)
{
    std::set<std::string> out;
    for (const auto& c : image.channels()) {
        const std::string& name = c.name();
        const auto dot = name.rfind('.');
        if (dot == std::string::npos) continue;
        const std::string layer = name.substr(0, dot);
        const auto first = layer.find('.');
        const std::string base = first == std::string::npos ? layer : layer.substr(first + 1);
        if (base != "albedo" && base != "shading") continue;
        if (first != std::string::npos) {
            const std::string face = layer.substr(0, first);
            if (face.compare(0, 4, "face") != 0 || !all_digits(face.substr(4))) continue;
        }
        out.insert(layer);
    }
    return out;
}

// facerelight:sh and facerelight:faceN:sh.
bool is_sh_attribute(const std::string& name)
{
    const std::string prefix = "facerelight:";
    if (name == prefix + "sh") return true;
    if (name.compare(0, prefix.size() + 4, prefix + "face") != 0) return false;
    if (name.size() < prefix.size() + 4 + 3 || name.compare(name.size() - 3, 3, ":sh") != 0)
        return false;
    return all_digits(name.substr(prefix.size() + 4, name.size() - prefix.size() - 4 - 3));
}

bool has_facerelight_attributes(const Metadata& md)
{
    return std::any_of(md.attributes().begin(), md.attributes().end(),
                       [](const Attribute& a) { return a.name.rfind("facerelight:", 0) == 0; });
}

std::string image_name(const Image& image)
{
    return image.source_path().empty() ? std::string("image") : image.source_path();
}

}  // namespace

void color_convert_aov(Image& image, const ColorConfig& config, const std::string& from,
                       const std::string& to)
{
    auto& md = image.metadata();
    const auto recorded = md.get_string("facerelight:workingSpace");
    std::string f;
    if (!from.empty())
        f = config.canonical_name(from);
    else if (!image.color_space().empty())
        f = config.canonical_name(image.color_space());
    else if (recorded && config.has_space(*recorded))
        f = config.canonical_name(*recorded);
    else
        f = config.working_space();
    const std::string t = config.canonical_name(to);
    for (const auto& s : {f, t})
        if (config.is_data(s))
            throw Error("--colorconvert " + f + " to " + t + ": " + s + " is a data space");
    if (recorded && config.has_space(*recorded) && config.canonical_name(*recorded) != f)
        throw Error(image_name(image) + ": --colorconvert from " + f +
                    " but its facerelight:workingSpace is " + config.canonical_name(*recorded));

    if (!config.is_linear(f) || !config.is_linear(t)) {
        // An output conversion: the beauty only; the AOVs keep their (old) working space.
        convert(image, config, f, t);
        image.set_display_referred(!config.is_linear(t));
        return;
    }

    const Eigen::Matrix3f m = config.linear_matrix(f, t);
    const auto processor = config.impl().config->getProcessor(f.c_str(), t.c_str());
    const auto top = color_detail::top_level_planes(image);
    color_detail::apply_processor(processor, top, image.width(), image.height());
    for (const auto& layer : colour_layers(image)) {
        const auto planes = color_detail::layer_planes(image, layer);
        if (planes.r)
            color_detail::apply_processor(processor, planes, image.width(), image.height());
    }

    std::vector<std::string> sh_names;
    for (const auto& a : md.attributes())
        if (is_sh_attribute(a.name)) sh_names.push_back(a.name);
    for (const auto& name : sh_names) {
        const auto values = md.get_floats(name);
        if (!values || values->size() != 27)
            throw Error(image_name(image) + ": " + name + " is not 27 floats");
        ShLight light;
        std::copy(values->begin(), values->end(), light.c.begin());
        const ShLight converted = sh_color_transform(light, m);
        md.set_floats(name, converted.c.data(), converted.c.size());
    }

    color_detail::set_color_space_label(image, t);
    if (recorded || has_facerelight_attributes(md)) md.set_string("facerelight:workingSpace", t);
    if (const auto xy = config.chromaticities(t))
        md.set_floats("chromaticities", xy->data(), 8);
    else
        md.erase("chromaticities");
}

}  // namespace facerelight
