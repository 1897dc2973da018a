#include "aov_writer.h"
#include "refine/refine_json.h"

#include <facerelight/aov.h>
#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/sh.h>
#include <facerelight/version.h>

#include <nlohmann/json.hpp>

#include <chrono>

namespace facerelight {
namespace {

using Clock = std::chrono::steady_clock;
using Json = nlohmann::ordered_json;

double ms_since(Clock::time_point t0)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
}

const char* kRGB[3] = {"R", "G", "B"};
const char* kXYZ[3] = {"X", "Y", "Z"};

// Solves lighting + albedo for one face whose normals and mask are already in `out`, and writes
// albedo, shading, confidence, facerelight:sh and facerelight:shCondition. Returns the result.
AlbedoResult solve_face(Image& out, int face, const PhotoPlanes& planes,
                        const DecomposeOptions& options)
{
    const aov::FaceLayers g = aov::face_layers(out, face, aov::kNormals | aov::kMask);
    AlbedoInputs in;
    for (int c = 0; c < 3; ++c) {
        in.rgb[c] = planes.rgb[c];
        in.normal[c] = g.normal[c];
    }
    in.mask = g.mask;
    in.count = out.pixel_count();
    in.width = out.width();
    in.height = out.height();
    AlbedoOutputs dst;
    for (int c = 0; c < 3; ++c) {
        dst.albedo[c] = out.add_channel(aov::channel(face, "albedo", kRGB[c]), PixelType::Half);
        dst.shading[c] = out.add_channel(aov::channel(face, "shading", kRGB[c]), PixelType::Half);
    }
    dst.confidence = out.add_channel(aov::channel(face, "confidence", "Y"), PixelType::Half);
    const AlbedoResult r = estimate_albedo(dst, in, options.albedo);
    aov::set_sh(out, face, r.light);
    out.metadata().set_float(aov::attribute(face, "shCondition"), float(r.worst_condition));
    return r;
}

Json albedo_json(const AlbedoResult& r, const DecomposeOptions& options)
{
    Json a;
    a["method"] = albedo_method_name(options.albedo.method);
    a["order"] = options.albedo.order;
    a["order_used"] = r.order_used;
    a["iterations"] = r.iterations;
    a["condition"] = r.condition;
    a["fallback"] = r.fallback_used;
    if (!r.warning.empty()) a["warning"] = r.warning;
    a["stride"] = r.stride;
    a["face_pixels"] = r.face_pixels;
    a["solve_pixels"] = r.solve_pixels;
    return a;
}

}  // namespace

PhotoPlanes photo_planes(const Image& photo)
{
    PhotoPlanes p;
    const Channel* rgb[3] = {photo.find("", "R"), photo.find("", "G"), photo.find("", "B")};
    if (rgb[0] && rgb[1] && rgb[2]) {
        for (int c = 0; c < 3; ++c) p.rgb[c] = rgb[c]->data();
        p.type = rgb[0]->type() == PixelType::Float ? PixelType::Float : PixelType::Half;
    } else {
        const Channel* y = photo.find("Y");
        if (!y && photo.channels().size() == 1) y = &photo.channels().front();
        if (!y)
            throw Error(aov::display_name(photo) +
                        ": needs R, G, B channels (or one grey channel)");
        for (auto& c : p.rgb) c = y->data();
        p.type = y->type() == PixelType::Float ? PixelType::Float : PixelType::Half;
    }
    if (const Channel* a = photo.find("", "A")) p.alpha = a->data();
    return p;
}

Image begin_aov_image(const Image& photo, const PhotoPlanes& planes, const ColorConfig& color)
{
    const Box2i dw = photo.data_window();
    Image out(photo.width(), photo.height(), dw.xmin, dw.ymin);
    out.set_display_window(photo.display_window());
    out.metadata() = photo.metadata();
    // The beauty shares the photo's pixels (copy-on-write): nothing is copied here.
    const Channel* rgb[3] = {photo.find("", "R"), photo.find("", "G"), photo.find("", "B")};
    const Channel* grey = photo.find("Y");
    if (!grey && photo.channels().size() == 1) grey = &photo.channels().front();
    for (int c = 0; c < 3; ++c) {
        out.add_channel(kRGB[c], rgb[0] && rgb[1] && rgb[2] ? *rgb[c] : *grey);
        out.find(kRGB[c])->set_type(planes.type);
    }
    if (const Channel* a = photo.find("", "A")) {
        out.add_channel("A", *a);
        out.find("A")->set_type(PixelType::Half);
    } else {
        out.add_channel("A", PixelType::Half, 1.0f);
    }

    const std::string ws =
        photo.color_space().empty() ? color.working_space() : photo.color_space();
    Metadata& md = out.metadata();
    md.set_int("facerelight:aovVersion", aov::kVersion);
    md.set_string("facerelight:shBasis", kShBasisName);
    md.set_string("facerelight:workingSpace", ws);
    md.set_string("facerelight:version", version_string());
    if (auto chroma = color.chromaticities(ws)) md.set_floats("chromaticities", chroma->data(), 8);
    out.set_color_space(ws);
    out.set_source_path(photo.source_path());
    return out;
}

void write_face(Image& out, int face, const PhotoPlanes& planes, RasterResult&& raster,
                const FitResult& fit, const Landmarks& landmarks, const DecomposeOptions& options,
                const FaceModel& model, FaceStageTimes times)
{
    out.add_channel(aov::channel(face, "N", "X"), PixelType::Half, std::move(raster.normal_x));
    out.add_channel(aov::channel(face, "N", "Y"), PixelType::Half, std::move(raster.normal_y));
    out.add_channel(aov::channel(face, "N", "Z"), PixelType::Half, std::move(raster.normal_z));
    out.add_channel(aov::channel(face, "P", "X"), PixelType::Float, std::move(raster.position_x));
    out.add_channel(aov::channel(face, "P", "Y"), PixelType::Float, std::move(raster.position_y));
    out.add_channel(aov::channel(face, "P", "Z"), PixelType::Float, std::move(raster.position_z));
    out.add_channel(aov::channel(face, "Z", ""), PixelType::Float, std::move(raster.depth));
    out.add_channel(aov::channel(face, "mask", "A"), PixelType::Half, std::move(raster.mask));

    RefineResult refined;
    if (options.refine) {
        const auto t = Clock::now();
        refined = refine_aov(out, face, options.refine_options, fit.camera.scale);
        times.refine = ms_since(t);
    }

    const auto t = Clock::now();
    const AlbedoResult r = solve_face(out, face, planes, options);
    times.solve = ms_since(t);

    Metadata& md = out.metadata();
    const Eigen::Matrix<float, 3, 4> m = fit.camera.matrix();
    float cam[12];
    for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 4; ++j) cam[i * 4 + j] = m(i, j);
    md.set_floats(aov::attribute(face, "camera"), cam, 12);
    float lm[2 * kLandmarkCount];
    for (int i = 0; i < kLandmarkCount; ++i) {
        lm[2 * i] = landmarks[std::size_t(i)].x();
        lm[2 * i + 1] = landmarks[std::size_t(i)].y();
    }
    md.set_floats(aov::attribute(face, "landmarks"), lm, 2 * kLandmarkCount);
    md.set_floats(aov::attribute(face, "pose"), fit.pose.data(), 3);

    Json j = Json::parse(fit_json(fit, options.fit, model));
    j["fit_detail_ms"] = j["timings_ms"];
    j["timings_ms"] = {{"srgb", times.shared.srgb},
                       {"detect", times.shared.detect},
                       {"landmarks", times.shared.landmarks},
                       {"fit", times.fit},
                       {"raster", times.raster},
                       {"solve", times.solve}};
    if (options.refine) {
        j["timings_ms"]["refine"] = times.refine;
        j["refine"] = refine_json(refined, options.refine_options);
    }
    j["albedo"] = albedo_json(r, options);
    j["landmarks_source"] = options.landmarks_file.empty() ? "dlib" : options.landmarks_file;
    md.set_string(aov::attribute(face, "fit"), j.dump());
}

void solve_on_geometry(Image& out, const PhotoPlanes& planes, const Image& geometry,
                       const DecomposeOptions& options, const std::string& name)
{
    const std::string gname = aov::display_name(geometry);
    if (geometry.width() != out.width() || geometry.height() != out.height())
        throw Error("--decompose:geometry=" + gname + " is " + std::to_string(geometry.width()) +
                    "x" + std::to_string(geometry.height()) + ", " + name + " is " +
                    std::to_string(out.width()) + "x" + std::to_string(out.height()));
    const int faces = aov::face_count(geometry);
    if (faces == 0) aov::face_layers(geometry, 1, aov::kNormals);  // throws: names the layer
    for (int face = 1; face <= faces; ++face) {
        aov::face_layers(geometry, face, aov::kNormals | aov::kPosition | aov::kDepth | aov::kMask);
        for (int c = 0; c < 3; ++c) {
            out.add_channel(aov::channel(face, "N", kXYZ[c]),
                            *geometry.find(aov::channel(face, "N", ""), kXYZ[c]));
            out.add_channel(aov::channel(face, "P", kXYZ[c]),
                            *geometry.find(aov::channel(face, "P", ""), kXYZ[c]));
        }
        out.add_channel(aov::channel(face, "Z", ""), *geometry.find(aov::channel(face, "Z", "")));
        out.add_channel(aov::channel(face, "mask", "A"),
                        *geometry.find(aov::channel(face, "mask", ""), "A"));
        for (const char* a : {"camera", "landmarks", "pose", "fit"})
            if (const Attribute* attr = geometry.metadata().find(aov::attribute(face, a))) {
                out.metadata().set(*attr);
            }
        const auto t = Clock::now();
        const AlbedoResult r = solve_face(out, face, planes, options);
        const double solve_ms = ms_since(t);
        Json j = Json::object();
        if (auto fit = out.metadata().get_string(aov::attribute(face, "fit"))) {
            try {
                j = Json::parse(*fit);
            } catch (const std::exception&) {
            }
        }
        for (const char* key : {"rms_px", "iterations", "lambda"})
            if (!j.contains(key)) j[key] = 0;
        for (const char* key : {"shape", "expression"})
            if (!j.contains(key)) j[key] = Json::array();
        j["geometry_from"] = gname;
        j["timings_ms"] = {{"solve", solve_ms}};
        j["albedo"] = albedo_json(r, options);
        out.metadata().set_string(aov::attribute(face, "fit"), j.dump());
    }
}

void add_total_time(Image& out, double total_ms)
{
    const int faces = std::max(1, aov::face_count(out));
    for (int face = 1; face <= faces; ++face) {
        const std::string key = aov::attribute(face, "fit");
        auto s = out.metadata().get_string(key);
        if (!s) continue;
        Json j = Json::parse(*s);
        j["timings_ms"]["total"] = total_ms;
        out.metadata().set_string(key, j.dump());
    }
}

}  // namespace facerelight
