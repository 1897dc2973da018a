// The input colour-space rule of DESIGN §6 and the conversion of a read image to the working space.
#include "color/color_impl.h"

namespace facerelight {

std::string input_color_space(const ColorConfig& config, const Image& image,
                              const ImageFileInfo& info, const std::string& override_space)
{
    if (!override_space.empty()) return config.canonical_name(override_space);
    for (const char* attribute : {"facerelight:workingSpace", "oiio:ColorSpace"})
        if (const auto named = image.metadata().get_string(attribute))
            if (config.has_space(*named)) return config.canonical_name(*named);
    return info.is_float ? config.working_space() : config.srgb_texture_space();
}

void convert_input_to_working_space(Image& image, const ColorConfig& config,
                                    const ImageFileInfo& info, const InputColorOptions& options)
{
    const std::string space = input_color_space(config, image, info, options.color_space);
    if (!options.auto_convert || config.is_data(space)) {
        color_detail::set_color_space_label(image, space);
        return;
    }
    convert(image, config, space, config.working_space());
}

}  // namespace facerelight
