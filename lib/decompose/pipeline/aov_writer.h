// Writing the layers and attributes of DESIGN §5 for the decomposition pipeline.
#pragma once

#include <facerelight/decompose.h>
#include <facerelight/fit.h>
#include <facerelight/image.h>
#include <facerelight/rasterize.h>

namespace facerelight {

/// R, G, B planes of the photo (a one-channel image gives the same plane three times) and the
/// pixel type they are written with (float if the input was float, else half).
struct PhotoPlanes {
    const float* rgb[3] = {nullptr, nullptr, nullptr};
    const float* alpha = nullptr;
    PixelType type = PixelType::Half;
};

/// Times of the stages shared by all faces of one photo (ms).
struct StageTimes {
    double srgb = 0, predictor_load = 0, detect = 0, landmarks = 0;
};
/// Times of one face's stages (ms).
struct FaceStageTimes {
    StageTimes shared;
    double fit = 0, raster = 0, refine = 0, solve = 0;
};

PhotoPlanes photo_planes(const Image& photo);

/// The output image: the photo's R, G, B (, A) in the working space, its windows and metadata
/// (plate attributes carried through), plus the file-level facerelight attributes.
Image begin_aov_image(const Image& photo, const PhotoPlanes& planes, const ColorConfig& color);

/// Solves lighting and albedo for one face on its rasterised geometry (a crop_to_roi raster that
/// holds the whole face) and writes all of that face's layers and attributes (face 1
/// unprefixed, face N as "faceN."). The layers are windowed channels of the face's box; the
/// raster's planes are taken over (moved from).
void write_face(Image& out, int face, const PhotoPlanes& planes, RasterResult&& raster,
                const FitResult& fit, const Landmarks& landmarks, const DecomposeOptions& options,
                const FaceModel& model, FaceStageTimes times);

/// :geometry=AOV.exr: copies every face's geometry layers and attributes from `geometry` and
/// solves only lighting and albedo on the new photo.
void solve_on_geometry(Image& out, const PhotoPlanes& planes, const Image& geometry,
                       const DecomposeOptions& options, const std::string& name);

/// Adds the whole decomposition's time to every face's facerelight:fit JSON
/// ("timings_ms": {"total": …}).
void add_total_time(Image& out, double total_ms);

}  // namespace facerelight
