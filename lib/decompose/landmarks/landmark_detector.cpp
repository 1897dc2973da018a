// LandmarkDetector: dlib's HOG face detector and 68-point shape predictor behind a small
// interface. This is the only translation unit that includes dlib (it alone costs ~18 s and
// ~730 MiB to compile): keep it that way.
#include <facerelight/error.h>
#include <facerelight/landmarks.h>
#include <facerelight/parallel.h>
#include <facerelight/paths.h>

#include "detection_plan.h"
#include "resample8.h"

#include <dlib/image_processing.h>
#include <dlib/image_processing/frontal_face_detector.h>
#include <dlib/image_transforms/image_pyramid.h>
#include <dlib/serialize.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>

namespace fs = std::filesystem;

namespace facerelight {

namespace {

/// A read-only RGB view on our 8-bit buffers in dlib's generic image interface (no copy).
struct RgbView {
    const std::uint8_t* data = nullptr;
    long width = 0, height = 0;
    long stride = 0;  // bytes
};

long num_rows(const RgbView& v)
{
    return v.height;
}
long num_columns(const RgbView& v)
{
    return v.width;
}
const void* image_data(const RgbView& v)
{
    return v.data;
}
long width_step(const RgbView& v)
{
    return v.stride;
}

static_assert(sizeof(dlib::rgb_pixel) == 3, "dlib::rgb_pixel must be 3 packed bytes (R, G, B)");

}  // namespace
}  // namespace facerelight

namespace dlib {
template <>
struct image_traits<facerelight::RgbView> {
    using pixel_type = rgb_pixel;
};
}  // namespace dlib

namespace facerelight {

namespace {

using Clock = std::chrono::steady_clock;
double ms_since(Clock::time_point t)
{
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

using HogDetector = dlib::frontal_face_detector;
using Pyramid = dlib::pyramid_down<6>;

/// Passes smaller than this run as one dlib call; larger ones split the image pyramid in two
/// halves scanned in parallel (levels 0–1 hold ~52 % of the pyramid's pixels, 2… the rest).
/// Measured on an idle 2-core machine: a 1024² pass takes 98 ms on one thread, 53 ms on two.
constexpr long kSplitPixels = 100000;
constexpr unsigned long kSplitLevels = 2;

RgbView rgb_view(const ImageView8& v)
{
    return {v.data, long(v.width), long(v.height), long(v.stride())};
}

void check_image(const ImageView8& v)
{
    if (!v.data || v.width <= 0 || v.height <= 0 || (v.channels != 1 && v.channels != 3) ||
        v.stride() < std::ptrdiff_t(v.width) * v.channels)
        throw Error("face detection: invalid 8-bit image (" + std::to_string(v.width) + "x" +
                    std::to_string(v.height) + ", " + std::to_string(v.channels) +
                    " channels; expected 1 or 3 with a row stride of at least width × channels)");
}

/// dlib's rectangle in a pass image (inclusive pixel indices) → full-resolution box edges.
FaceBox to_full(const dlib::rectangle& r, double sx, double sy)
{
    FaceBox b;
    b.left = float(double(r.left()) / sx - 0.5);
    b.right = float(double(r.right() + 1) / sx - 0.5);
    b.top = float(double(r.top()) / sy - 0.5);
    b.bottom = float(double(r.bottom() + 1) / sy - 0.5);
    return b;
}

/// Full-resolution box edges → dlib's inclusive rectangle at full resolution.
dlib::rectangle to_dlib(const FaceBox& b)
{
    const long l = std::lround(b.left + 0.5f), t = std::lround(b.top + 0.5f);
    const long r = std::lround(b.right + 0.5f) - 1, bo = std::lround(b.bottom + 0.5f) - 1;
    return dlib::rectangle(l, t, std::max(l, r), std::max(t, bo));
}

/// dlib's built-in HOG detector, the same for every model: built once per process (~0.3 s,
/// decompressing and deserialising dlib's embedded string) on first use.
struct HogPrototypes {
    HogDetector whole;  // the whole pyramid
    HogDetector top;    // only levels 0 .. kSplitLevels − 1

    HogPrototypes() : whole(dlib::get_frontal_face_detector())
    {
        dlib::scan_fhog_pyramid<Pyramid> scanner;
        scanner.copy_configuration(whole.get_scanner());
        scanner.set_max_pyramid_levels(kSplitLevels);
        std::vector<HogDetector::feature_vector_type> w;
        for (unsigned long i = 0; i < whole.num_detectors(); ++i) w.push_back(whole.get_w(i));
        top = HogDetector(scanner, whole.get_overlap_tester(), w);
    }
};

const HogPrototypes& hog()
{
    static const HogPrototypes prototypes;
    return prototypes;
}

}  // namespace

struct LandmarkDetector::Impl {
    std::string path;
    double load_ms = 0;
    dlib::shape_predictor predictor;

    /// Raw detections of one pass image (dlib's own non-maximum suppression applied).
    std::vector<dlib::rect_detection> scan(const RgbView& img, double threshold) const;
};

std::vector<dlib::rect_detection> LandmarkDetector::Impl::scan(const RgbView& img,
                                                               double threshold) const
{
    // object_detector::operator() is not const (it loads the image into its scanner): every
    // call works on a copy of the prototype, which costs ~0.05 ms.
    std::vector<dlib::rect_detection> dets;
    if (img.width * img.height < kSplitPixels) {
        HogDetector det = hog().whole;
        det(img, dets, threshold);
        return dets;
    }
    std::vector<dlib::rect_detection> parts[2];
    parallel_for(0, 2, 1, [&](std::int64_t b0, std::int64_t b1) {
        for (std::int64_t b = b0; b < b1; ++b) {
            if (b == 0) {
                HogDetector det = hog().top;
                det(img, parts[0], threshold);
                continue;
            }
            // Levels kSplitLevels… of dlib's pyramid are the pyramid of the image reduced
            // kSplitLevels times (create_fhog_pyramid builds each level from the previous).
            Pyramid pyr;
            dlib::array2d<dlib::rgb_pixel> a, c;
            pyr(img, a);
            for (unsigned long l = 1; l < kSplitLevels; ++l) {
                pyr(a, c);
                dlib::swap(a, c);
            }
            HogDetector det = hog().whole;
            det(a, parts[1], threshold);
            for (auto& d : parts[1])
                d.rect = dlib::rectangle(pyr.rect_up(dlib::drectangle(d.rect), kSplitLevels));
        }
    });
    // Non-maximum suppression across the halves, as object_detector does within one call.
    dets = parts[0];
    dets.insert(dets.end(), parts[1].begin(), parts[1].end());
    std::stable_sort(dets.begin(), dets.end(),
                     [](const dlib::rect_detection& a, const dlib::rect_detection& b) {
                         return a.detection_confidence > b.detection_confidence;
                     });
    const dlib::test_box_overlap& overlaps = hog().whole.get_overlap_tester();
    std::vector<dlib::rect_detection> kept;
    for (const auto& d : dets) {
        bool suppressed = false;
        for (const auto& k : kept)
            if (overlaps(d.rect, k.rect)) {
                suppressed = true;
                break;
            }
        if (!suppressed) kept.push_back(d);
    }
    return kept;
}

LandmarkDetector::LandmarkDetector(const std::string& model_path) : m_impl(std::make_unique<Impl>())
{
    const auto t0 = Clock::now();
    m_impl->path = model_path;
    std::error_code ec;
    if (model_path.empty()) throw Error("landmark model: no file given");
    if (!fs::is_regular_file(model_path, ec))
        throw Error("landmark model " + model_path + ": no such file");

    // The predictor (~100 MB) and, the first time, the detector are independent: load them
    // side by side.
    std::string failure;
    std::mutex failure_mutex;
    parallel_for(0, 2, 1, [&](std::int64_t b0, std::int64_t b1) {
        for (std::int64_t b = b0; b < b1; ++b) {
            try {
                if (b == 0) {
                    std::ifstream in(model_path, std::ios::binary);
                    if (!in) throw Error("landmark model " + model_path + ": cannot open");
                    dlib::deserialize(m_impl->predictor, in);
                } else {
                    hog();
                }
            } catch (const Error& e) {
                std::lock_guard<std::mutex> lock(failure_mutex);
                failure = e.what();
            } catch (const std::exception& e) {
                std::lock_guard<std::mutex> lock(failure_mutex);
                std::string what = e.what();
                what = what.substr(0, what.find('\n'));
                failure = "landmark model " + model_path + ": not a dlib shape predictor file (" +
                          what + ")";
            }
        }
    });
    if (!failure.empty()) throw Error(failure);
    if (m_impl->predictor.num_parts() != std::size_t(kLandmarkCount))
        throw Error("landmark model " + model_path + ": predicts " +
                    std::to_string(m_impl->predictor.num_parts()) + " points, expected " +
                    std::to_string(kLandmarkCount));
    m_impl->load_ms = ms_since(t0);
}

LandmarkDetector::~LandmarkDetector() = default;
LandmarkDetector::LandmarkDetector(LandmarkDetector&&) noexcept = default;
LandmarkDetector& LandmarkDetector::operator=(LandmarkDetector&&) noexcept = default;

const LandmarkDetector& LandmarkDetector::shared(const std::string& model_path)
{
    const std::string path = model_path.empty() ? default_landmark_model() : model_path;
    if (path.empty())
        throw Error(
            "no 68-point landmark model found: set FACERELIGHT_LANDMARK_MODEL or install "
            "libdlib-data (/usr/share/dlib/shape_predictor_68_face_landmarks.dat)");
    std::error_code ec;
    fs::path key = fs::weakly_canonical(path, ec);
    if (ec) key = path;

    static std::mutex mutex;
    static std::map<std::string, std::unique_ptr<LandmarkDetector>> cache;
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key.string());
    if (it != cache.end()) return *it->second;
    auto detector = std::make_unique<LandmarkDetector>(path);
    return *cache.emplace(key.string(), std::move(detector)).first->second;
}

const std::string& LandmarkDetector::model_path() const
{
    return m_impl->path;
}
double LandmarkDetector::load_ms() const
{
    return m_impl->load_ms;
}

Landmarks LandmarkDetector::predict(const ImageView8& image, const FaceBox& box) const
{
    check_image(image);
    if (!(std::isfinite(box.left) && std::isfinite(box.top) && std::isfinite(box.right) &&
          std::isfinite(box.bottom)) ||
        !(box.width() > 0.0f && box.height() > 0.0f))
        throw Error("landmark prediction: invalid face box");
    Image8 rgb;
    RgbView view = rgb_view(image);
    if (image.channels == 1) {
        copy_to_rgb8(rgb, image);
        view = rgb_view(rgb.view());
    }
    // dlib returns whole-pixel positions (full_object_detection stores integer points).
    const dlib::full_object_detection shape = m_impl->predictor(view, to_dlib(box));
    Landmarks points{};
    for (int i = 0; i < kLandmarkCount; ++i) {
        const dlib::point& p = shape.part(unsigned(i));
        points[std::size_t(i)] = Eigen::Vector2f(float(p.x()), float(p.y()));
    }
    return points;
}

std::vector<DetectedFace> LandmarkDetector::detect(const ImageView8& image,
                                                   const DetectOptions& options,
                                                   DetectStats* stats) const
{
    const auto t_total = Clock::now();
    check_image(image);
    const std::vector<float> scales = detection_scales(image.width, image.height, options);

    // The detector and predictor read RGB: a grey input is expanded once (the HOG features of
    // an RGB pixel take the channel with the strongest gradient, the same for R = G = B).
    Image8 expanded;
    ImageView8 full = image;
    if (image.channels == 1) {
        copy_to_rgb8(expanded, image);
        full = expanded.view();
    }

    DetectStats local;
    std::vector<DetectedFace> faces;
    for (std::size_t si = 0; si < scales.size(); ++si) {
        const float s = scales[si];
        DetectionPass pass;
        pass.scale = s;
        pass.width = std::max(1, int(std::lround(double(full.width) * s)));
        pass.height = std::max(1, int(std::lround(double(full.height) * s)));
        Image8 scaled;
        ImageView8 src = full;
        if (pass.width != full.width || pass.height != full.height) {
            const auto t = Clock::now();
            resample_image8(scaled, full, pass.width, pass.height);
            src = scaled.view();
            pass.resample_ms = ms_since(t);
        }
        const double sx = double(pass.width) / full.width;
        const double sy = double(pass.height) / full.height;

        const auto t = Clock::now();
        const std::vector<dlib::rect_detection> dets =
            m_impl->scan(rgb_view(src), options.score_threshold);
        pass.detect_ms = ms_since(t);
        pass.faces = int(dets.size());
        local.passes.push_back(pass);

        std::vector<DetectedFace> found;
        for (const auto& d : dets) {
            DetectedFace f;
            f.box = to_full(d.rect, sx, sy);
            f.score = float(d.detection_confidence);
            f.scale = s;
            f.view = int(d.weight_index);
            if (f.size() >= options.min_face_size) found.push_back(f);
        }
        merge_faces(faces, found);
        // The half step (the only scale below the first) belongs to the first pass: both run.
        const bool first_group = si == 0 && scales.size() > 1 && scales[1] < scales[0];
        if (!faces.empty() && options.upsample != UpsamplePolicy::Always && !first_group) break;
    }

    const auto t_lm = Clock::now();
    const RgbView view = rgb_view(full);
    parallel_for(0, std::int64_t(faces.size()), 1, [&](std::int64_t b0, std::int64_t b1) {
        for (std::int64_t i = b0; i < b1; ++i) {
            DetectedFace& f = faces[std::size_t(i)];
            const dlib::full_object_detection shape = m_impl->predictor(view, to_dlib(f.box));
            for (int k = 0; k < kLandmarkCount; ++k) {
                const dlib::point& p = shape.part(unsigned(k));
                f.landmarks[std::size_t(k)] = Eigen::Vector2f(float(p.x()), float(p.y()));
            }
        }
    });
    local.landmarks_ms = ms_since(t_lm);
    sort_faces(faces);
    local.total_ms = ms_since(t_total);
    if (stats) *stats = std::move(local);
    return faces;
}

}  // namespace facerelight
