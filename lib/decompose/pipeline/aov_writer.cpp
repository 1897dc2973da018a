#include "aov_writer.h"
#include "refine/refine_json.h"

#include <facerelight/aov.h>
#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/sh.h>
#include <facerelight/version.h>

#include <nlohmann/json.hpp>

#include <facerelight/parallel.h>

#include <algorithm>
#include <chrono>
#include <limits>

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

// The part of the frame a face's solve works on: image box and row-major planes of it.
struct FaceCrop {
    Box2i box;  // image coordinates
    const float* normal[3] = {nullptr, nullptr, nullptr};
    const float* mask = nullptr;
    std::size_t count() const { return std::size_t(box.width()) * std::size_t(box.height()); }
};

/// Rows of `box` of a full-frame plane (`image_width` wide) into a row-major copy.
std::shared_ptr<float> copy_box(const float* full, int image_width, const Box2i& box)
{
    const std::size_t w = std::size_t(box.width());
    std::shared_ptr<float> out = allocate_pixels(w * std::size_t(box.height()));
    float* dst = out.get();
    parallel_for(box.ymin, box.ymax + 1, 64, [&](std::int64_t y0, std::int64_t y1) {
        for (std::int64_t y = y0; y < y1; ++y)
            std::copy_n(full + std::size_t(y) * std::size_t(image_width) + std::size_t(box.xmin), w,
                        dst + std::size_t(y - box.ymin) * w);
    });
    return out;
}

/// A windowed layer of `out` (Channel: only `box` is stored; `outside` elsewhere) that takes
/// over `pixels`, a row-major plane of the box.
void add_window(Image& out, const std::string& name, PixelType type, const Box2i& box,
                std::shared_ptr<const float> pixels, float outside = 0.0f)
{
    ChannelWindow w;
    w.box = box;  // buffer coordinates, as the raster's and the crop's
    w.frame_width = out.width();
    w.frame_height = out.height();
    w.outside = outside;
    w.pixels = std::move(pixels);
    out.add_channel(name, Channel(name, type, std::move(w)));
}

/// A vector's pixels as a shared plane, without a copy.
std::shared_ptr<const float> share(std::vector<float>&& v)
{
    auto holder = std::make_shared<std::vector<float>>(std::move(v));
    return std::shared_ptr<const float>(holder, holder->data());
}

// Solves lighting + albedo for one face on `crop` (which holds every pixel of its mask) and
// writes albedo, shading, confidence, facerelight:sh and facerelight:shCondition. Outside the
// crop the layers are 0, and are never written (Image::add_channel with 0: untouched pages).
AlbedoResult solve_face(Image& out, int face, const PhotoPlanes& planes,
                        const DecomposeOptions& options, const FaceCrop& crop)
{
    const int width = out.width();
    const std::size_t n = crop.count();
    AlbedoInputs in;
    std::shared_ptr<float> rgb[3];
    for (int c = 0; c < 3; ++c) {
        rgb[c] = c > 0 && planes.rgb[c] == planes.rgb[0] ? rgb[0]
                                                         : copy_box(planes.rgb[c], width, crop.box);
        in.rgb[c] = rgb[c].get();
        in.normal[c] = crop.normal[c];
    }
    in.mask = crop.mask;
    in.count = n;
    in.width = crop.box.width();
    in.height = crop.box.height();
    in.x0 = crop.box.xmin;
    in.y0 = crop.box.ymin;
    AlbedoOutputs dst;
    std::shared_ptr<float> planes_out[7];
    for (auto& p : planes_out) p = allocate_pixels(n);
    for (int c = 0; c < 3; ++c) {
        dst.albedo[c] = planes_out[c].get();
        dst.shading[c] = planes_out[3 + c].get();
    }
    dst.confidence = planes_out[6].get();
    const AlbedoResult r = estimate_albedo(dst, in, options.albedo);
    // The solve's planes become the face's layers (windowed channels: nothing is copied).
    for (int c = 0; c < 3; ++c) {
        add_window(out, aov::channel(face, "albedo", kRGB[c]), PixelType::Half, crop.box,
                   planes_out[c]);
        add_window(out, aov::channel(face, "shading", kRGB[c]), PixelType::Half, crop.box,
                   planes_out[3 + c]);
    }
    add_window(out, aov::channel(face, "confidence", "Y"), PixelType::Half, crop.box,
               planes_out[6]);
    aov::set_sh(out, face, r.light);
    out.metadata().set_float(aov::attribute(face, "shCondition"), float(r.worst_condition));
    return r;
}

/// Bounding box of the pixels with mask > 0 (empty when there are none).
Box2i matte_box(const aov::FaceLayers& g, int width, int height)
{
    struct Rows {
        int xmin = std::numeric_limits<int>::max(), xmax = -1, ymin = -1, ymax = -1;
    };
    const Rows r = parallel_reduce(
        0, height, 64, Rows{},
        [&](std::int64_t y0, std::int64_t y1) {
            Rows k;
            for (std::int64_t y = y0; y < y1; ++y) {
                const float* m = g.mask + std::size_t(y) * std::size_t(width);
                int a = -1, b = -1;
                for (int x = 0; x < width; ++x)
                    if (m[x] > 0.0f) {
                        if (a < 0) a = x;
                        b = x;
                    }
                if (a < 0) continue;
                k.xmin = std::min(k.xmin, a);
                k.xmax = std::max(k.xmax, b);
                if (k.ymin < 0) k.ymin = int(y);
                k.ymax = int(y);
            }
            return k;
        },
        [](Rows& acc, const Rows& k) {
            if (k.ymin < 0) return;
            acc.xmin = std::min(acc.xmin, k.xmin);
            acc.xmax = std::max(acc.xmax, k.xmax);
            if (acc.ymin < 0) acc.ymin = k.ymin;
            acc.ymax = k.ymax;
        });
    if (r.ymin < 0) return {};
    return {r.xmin, r.ymin, r.xmax, r.ymax};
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
        // Opaque: a window of nothing with 1 outside, so the constant costs no memory.
        add_window(out, "A", PixelType::Half, Box2i{}, nullptr, 1.0f);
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
    // The raster covers the face's region only: its planes become windowed layers (the box
    // stored, 0 — or kRasterFarDepth for Z — outside), taken over without a copy.
    const Box2i box{raster.x0, raster.y0, raster.x0 + raster.width - 1,
                    raster.y0 + raster.height - 1};
    const int width = out.width();
    struct Layer {
        const char* layer;
        const char* comp;
        PixelType type;
        std::vector<float>* pixels;
        float outside;
    };
    Layer layers[] = {
        {"N", "X", PixelType::Half, &raster.normal_x, 0.0f},
        {"N", "Y", PixelType::Half, &raster.normal_y, 0.0f},
        {"N", "Z", PixelType::Half, &raster.normal_z, 0.0f},
        {"P", "X", PixelType::Float, &raster.position_x, 0.0f},
        {"P", "Y", PixelType::Float, &raster.position_y, 0.0f},
        {"P", "Z", PixelType::Float, &raster.position_z, 0.0f},
        {"Z", "", PixelType::Float, &raster.depth, kRasterFarDepth},
        {"mask", "A", PixelType::Half, &raster.mask, 0.0f},
    };
    std::shared_ptr<const float> geometry[8];
    for (std::size_t i = 0; i < 8; ++i) {
        const Layer& l = layers[i];
        geometry[i] = share(std::move(*l.pixels));
        add_window(out, aov::channel(face, l.layer, l.comp), l.type, box, geometry[i], l.outside);
    }

    RefineResult refined;
    if (options.refine) {
        const auto t = Clock::now();
        refined = refine_aov(out, face, options.refine_options, fit.camera.scale);
        times.refine = ms_since(t);
    }

    const auto t = Clock::now();
    FaceCrop crop;
    crop.box = box;
    crop.normal[0] = geometry[0].get();
    crop.normal[1] = geometry[1].get();
    crop.normal[2] = geometry[2].get();
    crop.mask = geometry[7].get();
    std::shared_ptr<float> refined_normals[3];
    if (options.refine) {
        // The solve sees the refined normals (refine_aov rewrote N in `out`), not the raster's.
        const aov::FaceLayers g = aov::face_layers(out, face, aov::kNormals);
        for (int c = 0; c < 3; ++c) {
            refined_normals[c] = copy_box(g.normal[c], width, box);
            crop.normal[c] = refined_normals[c].get();
        }
    }
    const AlbedoResult r = solve_face(out, face, planes, options, crop);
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
                       {"predictor_load", times.shared.predictor_load},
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
        // The solve runs on the box of the face's matte (mask > 0, or a normal where there is
        // no mask), as it does on a fresh decomposition.
        const aov::FaceLayers g = aov::face_layers(out, face, aov::kNormals | aov::kMask);
        FaceCrop crop;
        crop.box = matte_box(g, out.width(), out.height());
        std::shared_ptr<float> copies[4];
        if (crop.box.empty()) crop.box = {0, 0, 0, 0};
        for (int c = 0; c < 3; ++c) {
            copies[c] = copy_box(g.normal[c], out.width(), crop.box);
            crop.normal[c] = copies[c].get();
        }
        copies[3] = copy_box(g.mask, out.width(), crop.box);
        crop.mask = copies[3].get();
        const AlbedoResult r = solve_face(out, face, planes, options, crop);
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
