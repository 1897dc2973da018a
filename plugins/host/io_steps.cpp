// Reading inputs and writing outputs of the command line (DESIGN §3, §6).
#include "runner.h"

#include <facerelight/error.h>
#include <facerelight/image_io.h>

#include <cmath>

namespace facerelight::host {

std::shared_ptr<Image> read_input(Session& session, const Step& step, bool autocc)
{
    (void)autocc;
    const std::string& path = step.args[0];
    ImageFileInfo info;
    auto img = std::make_shared<Image>(read_image(path, {}, &info));
    if (std::fabs(info.pixel_aspect - 1.0f) > 1e-4f)
        throw Error(path + ": non-square pixels (pixelAspectRatio " +
                    std::to_string(info.pixel_aspect) + ") are not supported");
    session.info("read " + path + " (" + std::to_string(img->width()) + "x" +
                 std::to_string(img->height()) + ", " + info.format + ")");
    return img;
}

void write_output(Session& session, const Step& step, const Image& image,
                  const std::vector<std::string>& protected_paths)
{
    const std::string& path = step.args[0];
    WriteOptions wo;
    wo.compression = step.options.count("compression") ? step.options.at("compression") : "";
    wo.bits = step.options.count("bits") ? std::stoi(step.options.at("bits")) : 0;
    wo.protected_paths = protected_paths;
    write_image(path, image, wo);
    session.info("wrote " + path);
}

}  // namespace facerelight::host
