// Refinement of one face of an AOV image in place (refine.h, refine_aov).
#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/rasterize.h>
#include <facerelight/refine.h>

#include <cmath>

namespace facerelight {

RefineResult refine_aov(Image& aov, int face, const RefineOptions& options, float scale)
{
    const std::string name = aov::display_name(aov);
    aov::face_layers(aov, face, aov::kBeauty | aov::kNormals | aov::kPosition | aov::kMask);
    if (scale <= 0.0f) {
        const auto cam = aov.metadata().get_floats(aov::attribute(face, "camera"));
        if (!cam || cam->size() != 12)
            throw Error(name + ": no " + aov::attribute(face, "camera") +
                        " (float[12]) to take the face's scale from");
        const float* m = cam->data();
        scale = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    }
    const std::string depth_name = aov::layer_prefix(face) + "Z";
    if (!aov.find(depth_name)) aov.add_channel(depth_name, PixelType::Float, kRasterFarDepth);

    // Writable planes first (detaching shared pixels), then the inputs: N and P.Z are refined in
    // place, which refine_geometry allows.
    const std::string n_layer = aov::channel(face, "N", ""), p_layer = aov::channel(face, "P", "");
    RefineOutputs dst;
    RefineInputs src;
    const char* xyz[3] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c) {
        dst.normal[c] = aov.find(n_layer, xyz[c])->mutable_data();
        src.normal[c] = dst.normal[c];
    }
    dst.position_z = aov.find(p_layer, "Z")->mutable_data();
    src.position_z = dst.position_z;
    dst.depth = aov.find(depth_name)->mutable_data();
    const aov::FaceLayers in = aov::face_layers(aov, face, aov::kBeauty | aov::kMask);
    for (int c = 0; c < 3; ++c) src.rgb[c] = in.rgb[c];
    src.mask = in.mask;
    src.width = aov.width();
    src.height = aov.height();
    src.scale = scale;
    return refine_geometry(dst, src, options);
}

}  // namespace facerelight
