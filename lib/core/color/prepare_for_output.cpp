// The output rule of DESIGN §6: EXR keeps working-space data, 8/16-bit files get the default
// display/view exactly once.
#include "color/color_impl.h"

namespace facerelight {

void prepare_for_output(Image& image, const ColorConfig& config, bool exr_output)
{
    if (exr_output || image.display_referred()) return;
    const std::string from =
        image.color_space().empty() ? config.working_space() : image.color_space();
    if (config.is_data(from)) return;
    const std::string display = config.default_display();
    apply_display_view(image, config, from, display, config.default_view(display));
}

}  // namespace facerelight
