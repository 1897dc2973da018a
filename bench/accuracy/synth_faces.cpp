// synth_faces: writes synthetic faces with known everything (synthetic_face.h) for inspection or
// for other tools. For each case NAME:
//   NAME.exr        the synthetic photo (linear Rec.709, float R, G, B, A)
//   NAME.png        an sRGB-encoded 8-bit preview of it
//   NAME.pts        the exact 68 landmarks (300-W .pts, 1-based)
//   NAME_truth.exr  the ground-truth AOVs (albedo, shading, N, P, Z, mask, specular, shadow) with
//                   facerelight:sh, camera, pose, landmarks and the case's description
//
//   synth_faces [--shared DIR] [--out DIR] [--real PHOTO] [NAME=DESCRIPTION ...]
//
// Without cases it writes those of the accuracy sweep (sweep_settings.h). The "real" albedo is
// baked from the default decomposition of PHOTO (default:
// ../shared/data/faces/fr_biden_official.jpg).
#include "albedo_texture.h"
#include "photo_effects.h"
#include "sweep_settings.h"
#include "synthetic_face.h"

#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/landmarks.h>

#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>

using namespace facerelight;
using namespace facerelight::accuracy;

namespace {

std::string default_shared_dir()
{
#ifdef FACERELIGHT_SOURCE_DIR
    return std::string(FACERELIGHT_SOURCE_DIR) + "/../shared";
#else
    return "../shared";
#endif
}

Image srgb_preview(const Image& photo)
{
    Image out(photo.width(), photo.height());
    for (const char* c : {"R", "G", "B"}) {
        const float* src = photo.find(c)->data();
        float* dst = out.add_channel(c, PixelType::UInt8);
        for (std::size_t i = 0; i < photo.pixel_count(); ++i)
            dst[i] = srgb_encode(std::clamp(src[i], 0.0f, 1.0f));
    }
    return out;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string shared = default_shared_dir(), out = "synthetic";
    std::string real_photo;
    std::vector<std::pair<std::string, std::string>> cases;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if ((a == "--shared" || a == "--out" || a == "--real") && i + 1 < argc) {
            (a == "--shared" ? shared : a == "--out" ? out : real_photo) = argv[++i];
        } else if (a.find('=') != std::string::npos && a.rfind("--", 0) != 0) {
            cases.emplace_back(a.substr(0, a.find('=')), a.substr(a.find('=') + 1));
        } else {
            std::fprintf(stderr,
                         "usage: synth_faces [--shared DIR] [--out DIR] [--real PHOTO] "
                         "[NAME=DESCRIPTION ...]\n");
            return 2;
        }
    }
    if (real_photo.empty()) real_photo = shared + "/data/faces/fr_biden_official.jpg";
    if (cases.empty()) cases = sweep_cases();
    try {
        std::filesystem::create_directories(out);
        const ColorConfig color = ColorConfig::load();
        const Decomposer decomposer(shared + "/models/sfm", "");
        std::map<int, AlbedoTexture> procedural;
        std::unique_ptr<AlbedoTexture> real;
        for (const auto& [name, description] : cases) {
            const SyntheticCase c = parse_case(name, description);
            const AlbedoTexture* tex = nullptr;
            if (c.albedo == AlbedoSource::Real) {
                if (!real) {
                    ImageFileInfo info;
                    Image photo = read_image(real_photo, {}, &info);
                    convert_input_to_working_space(photo, color, info);
                    const Image aov = decomposer.decompose(photo, color);
                    const FittedFace f = fitted_face(aov, decomposer.model());
                    real =
                        std::make_unique<AlbedoTexture>(bake_albedo_texture(aov, f.mesh, f.camera));
                }
                tex = real.get();
            } else {
                const int tone = ((c.tone % 3) + 3) % 3;
                if (!procedural.count(tone)) {
                    SkinTextureOptions o;
                    o.seed = std::uint32_t(100 + tone);
                    o.tone = skin_tone(tone);
                    procedural[tone] = procedural_skin_texture(decomposer.model(), o);
                }
                tex = &procedural[tone];
            }
            const SyntheticFace f = render_synthetic_face(decomposer.model(), c, *tex);
            const std::string base = out + "/" + name;
            write_image(base + ".exr", f.photo);
            write_image(base + ".png", srgb_preview(f.photo));
            write_pts(base + ".pts", f.landmarks, 1);
            write_image(base + "_truth.exr", f.truth);
            std::printf("%s: %s -> %s.{exr,png,pts}, %s_truth.exr\n", name.c_str(),
                        description.c_str(), base.c_str(), base.c_str());
        }
    } catch (const Error& e) {
        std::fprintf(stderr, "synth_faces: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
