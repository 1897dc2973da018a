// Colour-space and display/view conversion of an image's R,G,B (see color.h).
#include "color/color_impl.h"

#include <facerelight/error.h>

#include <algorithm>
#include <cctype>

namespace facerelight {
namespace {

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string join(const std::vector<std::string>& names)
{
    std::string out;
    for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
    return out;
}

// The config's spelling of `name` among `valid`, or "".
std::string match(const std::vector<std::string>& valid, const std::string& name)
{
    for (const auto& v : valid)
        if (lower(v) == lower(name)) return v;
    return {};
}

}  // namespace

void convert(Image& image, const ColorConfig& config, const std::string& from,
             const std::string& to)
{
    const std::string f = config.canonical_name(from), t = config.canonical_name(to);
    const auto planes = color_detail::top_level_planes(image);
    const auto processor = config.impl().config->getProcessor(f.c_str(), t.c_str());
    color_detail::apply_processor(processor, planes, image.width(), image.height());
    color_detail::set_color_space_label(image, t);
}

void apply_display_view(Image& image, const ColorConfig& config, const std::string& from,
                        const std::string& display, const std::string& view)
{
    const std::string f = config.canonical_name(from);
    const std::string d = match(config.displays(), display);
    if (d.empty())
        throw Error("unknown display '" + display + "' (valid: " + join(config.displays()) + ")");
    const auto views = config.views(d);
    const std::string v = match(views, view);
    if (v.empty())
        throw Error("unknown view '" + view + "' of display '" + d + "' (valid: " + join(views) +
                    ")");
    const auto& ocio = *config.impl().config;
    auto transform = OCIO::DisplayViewTransform::Create();
    transform->setSrc(f.c_str());
    transform->setDisplay(d.c_str());
    transform->setView(v.c_str());
    const auto planes = color_detail::top_level_planes(image);
    color_detail::apply_processor(ocio.getProcessor(transform), planes, image.width(),
                                  image.height());

    // The view's colour space names the result ("<USE_DISPLAY_NAME>" stands for the display).
    std::string space = ocio.getDisplayViewColorSpaceName(d.c_str(), v.c_str());
    if (space.empty() || space == "<USE_DISPLAY_NAME>" || !config.has_space(space))
        space = d;
    else
        space = config.canonical_name(space);
    color_detail::set_color_space_label(image, space);
    image.set_display_referred(true);
}

}  // namespace facerelight
