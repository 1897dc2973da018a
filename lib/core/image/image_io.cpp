// File I/O through OpenImageIO (see image_io.h). OIIO converts samples to and from float; we
// de-interleave into planar channels in bands of rows so the interleaved buffer stays small.
#include <facerelight/image_io.h>

#include "image/file_checks.h"
#include "image/orientation.h"
#include "util/atomic_file.h"

#include <facerelight/error.h>
#include <facerelight/files.h>
#include <facerelight/parallel.h>

#include <OpenImageIO/imageio.h>

#include <Imath/half.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#include <immintrin.h>
#endif

namespace fs = std::filesystem;

namespace facerelight {
namespace {

constexpr int kBandRows = 64;
// Bytes of the interleaved float band a read goes through (64 rows of 19 channels at 9 MP's
// 3680 pixels are 18 MB).
constexpr std::int64_t kBandBytes = std::int64_t(32) << 20;
// Rows per write_scanlines call of an EXR: 8 ZIP chunks, which OpenEXR compresses in parallel.
constexpr int kExrBandRows = 128;

// Debian's OIIO prints "OIIO DEBUG:" lines on stderr unless told not to (ENVIRONMENT.md); a
// user who sets $OPENIMAGEIO_DEBUG keeps OIIO's own behaviour.
const bool g_quiet_oiio = [] {
    if (!std::getenv("OPENIMAGEIO_DEBUG")) OIIO::attribute("debug", 0);
    return true;
}();

PixelType pixel_type_of(OIIO::TypeDesc t)
{
    switch (t.basetype) {
        case OIIO::TypeDesc::HALF:
            return PixelType::Half;
        case OIIO::TypeDesc::UINT8:
        case OIIO::TypeDesc::INT8:
            return PixelType::UInt8;
        case OIIO::TypeDesc::UINT16:
        case OIIO::TypeDesc::INT16:
            return PixelType::UInt16;
        default:
            return PixelType::Float;
    }
}

OIIO::TypeDesc oiio_type_of(PixelType t)
{
    switch (t) {
        case PixelType::Half:
            return OIIO::TypeDesc::HALF;
        case PixelType::UInt8:
            return OIIO::TypeDesc::UINT8;
        case PixelType::UInt16:
            return OIIO::TypeDesc::UINT16;
        default:
            return OIIO::TypeDesc::FLOAT;
    }
}

// Attributes that describe how OIIO decoded this particular file rather than the image.
bool is_transient_attribute(const std::string& name)
{
    if (name.rfind("oiio:", 0) == 0) return name != "oiio:ColorSpace";
    return name == "compression" || name == "openexr:chunkCount" || name == "planarconfig";
}

std::string last_oiio_error(const std::string& fallback)
{
    std::string e = OIIO::geterror();
    if (e.empty()) e = fallback;
    // One line only (DESIGN §6): keep the first line of OIIO's message.
    if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
    return e;
}

void metadata_from_spec(const OIIO::ImageSpec& spec, Metadata& md)
{
    for (const auto& p : spec.extra_attribs) {
        const std::string name = p.name().string();
        if (is_transient_attribute(name)) continue;
        Attribute a;
        a.name = name;
        a.type = p.type().c_str();
        if (p.type().basetype == OIIO::TypeDesc::STRING) {
            const auto* us = static_cast<const OIIO::ustring*>(p.data());
            const std::size_t n = std::size_t(p.nvalues()) * p.type().numelements();
            for (std::size_t i = 0; i < n; ++i) a.strings.push_back(us[i].string());
        } else if (p.type().basetype == OIIO::TypeDesc::PTR ||
                   p.type().basetype == OIIO::TypeDesc::UNKNOWN) {
            continue;
        } else {
            const std::size_t n = p.type().size() * std::size_t(p.nvalues());
            a.bytes.assign(static_cast<const unsigned char*>(p.data()),
                           static_cast<const unsigned char*>(p.data()) + n);
        }
        md.set(std::move(a));
    }
}

void metadata_to_spec(const Metadata& md, OIIO::ImageSpec& spec)
{
    for (const auto& a : md.attributes()) {
        if (is_transient_attribute(a.name)) continue;
        const OIIO::TypeDesc t(a.type);
        if (t.basetype == OIIO::TypeDesc::STRING) {
            if (a.strings.size() == 1) {
                spec.attribute(a.name, a.strings[0]);
            } else if (!a.strings.empty()) {
                std::vector<OIIO::ustring> us;
                for (const auto& s : a.strings) us.emplace_back(s);
                spec.attribute(a.name, OIIO::TypeDesc(OIIO::TypeDesc::STRING, int(us.size())),
                               us.data());
            }
        } else if (t.basetype != OIIO::TypeDesc::UNKNOWN && t.size() > 0 &&
                   a.bytes.size() == t.size()) {
            spec.attribute(a.name, t, a.bytes.data());
        }
    }
}

// NaN → 0, ±Inf → ±limit (finite values are kept, however large). Returns the samples changed.
std::size_t make_finite(float* v, std::size_t n, float limit)
{
    std::size_t changed = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const float x = v[i];
        if (std::isnan(x)) {
            v[i] = 0.0f;
            ++changed;
        } else if (std::isinf(x)) {
            v[i] = std::copysign(limit, x);
            ++changed;
        }
    }
    return changed;
}

// Names of the float/double attributes with a NaN or Inf element.
std::vector<std::string> non_finite_attributes(const Metadata& md)
{
    std::vector<std::string> names;
    for (const auto& a : md.attributes()) {
        const OIIO::TypeDesc t(a.type);
        if (t.basetype != OIIO::TypeDesc::FLOAT && t.basetype != OIIO::TypeDesc::DOUBLE &&
            t.basetype != OIIO::TypeDesc::HALF)
            continue;
        if (t.size() == 0 || a.bytes.size() != t.size()) continue;
        const std::size_t n = t.numelements() * t.aggregate;
        bool finite = true;
        for (std::size_t i = 0; i < n && finite; ++i) {
            if (t.basetype == OIIO::TypeDesc::DOUBLE) {
                double d;
                std::memcpy(&d, a.bytes.data() + 8 * i, 8);
                finite = std::isfinite(d);
            } else if (t.basetype == OIIO::TypeDesc::FLOAT) {
                float f;
                std::memcpy(&f, a.bytes.data() + 4 * i, 4);
                finite = std::isfinite(f);
            } else {
                float f = 0.0f;
                OIIO::convert_pixel_values(OIIO::TypeDesc::HALF, a.bytes.data() + 2 * i,
                                           OIIO::TypeFloat, &f, 1);
                finite = std::isfinite(f);
            }
        }
        if (!finite) names.push_back(a.name);
    }
    return names;
}

/// float → half bits, rounding to nearest even (the conversion of Imath's half(float)).
void to_half_scalar(std::uint16_t* dst, const float* src, std::size_t n)
{
    for (std::size_t i = 0; i < n; ++i) dst[i] = imath_float_to_half(src[i]);
}

#if defined(__x86_64__) || defined(__i386__)
/// The same with the F16C instruction (8 values at a time), where the CPU has it: Debian builds
/// for plain x86-64, so it is chosen at run time.
__attribute__((target("avx,f16c"))) void to_half_f16c(std::uint16_t* dst, const float* src,
                                                      std::size_t n)
{
    std::size_t i = 0;
    for (; i + 8 <= n; i += 8) {
        const __m256 v = _mm256_loadu_ps(src + i);
        _mm_storeu_si128(reinterpret_cast<__m128i*>(dst + i),
                         _mm256_cvtps_ph(v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC));
    }
    for (; i < n; ++i) dst[i] = imath_float_to_half(src[i]);
}
#endif

using ToHalf = void (*)(std::uint16_t*, const float*, std::size_t);

ToHalf to_half_function()
{
#if defined(__x86_64__) || defined(__i386__)
    // F16C from CPUID leaf 1 (clang 14 has no "f16c" for __builtin_cpu_supports); "avx" also
    // checks that the OS saves the YMM registers.
    unsigned eax = 0, ebx = 0, ecx = 0, edx = 0;
    if (__get_cpuid(1, &eax, &ebx, &ecx, &edx) && (ecx & bit_F16C) && __builtin_cpu_supports("avx"))
        return to_half_f16c;
#endif
    return to_half_scalar;
}

/// Rows [y0, y1) of the EXR channels in the file's native layout: per pixel, each channel in
/// its own type (half or float), in channel order.
/// Non-finite and out-of-range samples met while writing one channel (DESIGN §5: every written
/// sample is finite; NaN is written as 0, a magnitude above the type's largest finite value is
/// clamped to it).
struct SampleCounts {
    std::atomic<std::size_t> nan{0}, clamped{0};
};

/// Copies `n` samples into `dst` made finite for a type whose largest value is `limit`, counting.
void finite_copy(float* dst, const float* src, std::size_t n, float limit, SampleCounts& counts)
{
    std::size_t nan = 0, clamped = 0;
    for (std::size_t i = 0; i < n; ++i) {
        float v = src[i];
        if (std::isnan(v)) {
            v = 0.0f;
            ++nan;
        } else if (std::fabs(v) > limit) {
            v = std::copysign(limit, v);
            ++clamped;
        }
        dst[i] = v;
    }
    if (nan) counts.nan += nan;
    if (clamped) counts.clamped += clamped;
}

/// Writes `n` samples of `src` (made finite) into the interleaved slots `out`, `out + stride`, …
/// as half or float.
void pack_samples(unsigned char* out, std::size_t stride, const float* src, std::size_t n,
                  bool is_float, SampleCounts& counts, std::vector<float>& clean,
                  std::vector<std::uint16_t>& halves)
{
    static const ToHalf to_half = to_half_function();
    clean.resize(n);
    finite_copy(clean.data(), src, n, is_float ? FLT_MAX : kHalfMax, counts);
    if (is_float) {
        for (std::size_t x = 0; x < n; ++x) std::memcpy(out + x * stride, clean.data() + x, 4);
    } else {
        halves.resize(n);
        to_half(halves.data(), clean.data(), n);
        for (std::size_t x = 0; x < n; ++x) std::memcpy(out + x * stride, halves.data() + x, 2);
    }
}

void pack_native_rows(unsigned char* dst, const std::vector<const Channel*>& chans,
                      const std::vector<bool>& is_float, std::size_t pixel_bytes, int width, int y0,
                      int y1, std::vector<SampleCounts>& counts)
{
    const std::size_t w = std::size_t(width);
    std::vector<std::uint16_t> halves;
    std::vector<float> clean;
    // A windowed channel's outside, as one sample of its file type (packed once per row span).
    std::vector<float> outside(w);
    for (int y = y0; y < y1; ++y) {
        unsigned char* row = dst + std::size_t(y - y0) * w * pixel_bytes;
        std::size_t offset = 0;
        for (std::size_t c = 0; c < chans.size(); ++c) {
            unsigned char* out = row + offset;
            const bool f = is_float[c];
            offset += f ? 4 : 2;
            // A windowed channel (a face layer) is read from its box; its outside is never
            // materialised.
            if (const ChannelWindow* win = chans[c]->window()) {
                const Box2i& b = win->box;
                std::fill(outside.begin(), outside.end(), win->outside);
                if (b.empty() || y < b.ymin || y > b.ymax) {
                    pack_samples(out, pixel_bytes, outside.data(), w, f, counts[c], clean, halves);
                    continue;
                }
                const std::size_t x0 = std::size_t(b.xmin), bw = std::size_t(b.width());
                pack_samples(out, pixel_bytes, outside.data(), x0, f, counts[c], clean, halves);
                pack_samples(out + x0 * pixel_bytes, pixel_bytes,
                             win->pixels.get() + std::size_t(y - b.ymin) * bw, bw, f, counts[c],
                             clean, halves);
                pack_samples(out + (x0 + bw) * pixel_bytes, pixel_bytes, outside.data(),
                             w - x0 - bw, f, counts[c], clean, halves);
                continue;
            }
            pack_samples(out, pixel_bytes, chans[c]->data() + std::size_t(y) * w, w, f, counts[c],
                         clean, halves);
        }
    }
}

}  // namespace

bool is_exr_path(const std::string& path)
{
    std::string ext = fs::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext == ".exr" || ext == ".sxr" || ext == ".mxr";
}

Image read_image(const std::string& path, const ReadOptions& options, ImageFileInfo* info)
{
    // Only regular files: a FIFO would block every open below (and is opened several times), a
    // device such as /dev/zero never ends.
    check_regular_file(path);
    if (const std::string why = image_detail::png_structure_problem(path); !why.empty())
        throw Error("cannot read " + path + ": " + why);
    image_detail::ExrFacts exr;
    if (const std::string why = image_detail::exr_structure_problem(path, options.max_pixels,
                                                                    options.max_samples, &exr);
        !why.empty())
        throw Error("cannot read " + path + ": " + why);
    auto in = OIIO::ImageInput::open(path);
    if (!in) throw Error("cannot read " + path + ": " + last_oiio_error("unknown format"));
    const OIIO::ImageSpec spec = in->spec();
    if (spec.width <= 0 || spec.height <= 0 || spec.nchannels <= 0)
        throw Error("cannot read " + path + ": empty image");
    if (spec.depth > 1) throw Error("cannot read " + path + ": volume images are not supported");
    const std::int64_t npix = std::int64_t(spec.width) * std::int64_t(spec.height);
    if (npix > options.max_pixels)
        throw Error("cannot read " + path + ": " + std::to_string(spec.width) + "x" +
                    std::to_string(spec.height) + " pixels is above the limit of " +
                    std::to_string(options.max_pixels) + " pixels");
    if (spec.nchannels > 1024) throw Error("cannot read " + path + ": too many channels");
    if (npix > options.max_samples / spec.nchannels)
        throw Error("cannot read " + path + ": " + std::to_string(spec.width) + "x" +
                    std::to_string(spec.height) + " pixels of " + std::to_string(spec.nchannels) +
                    " channels is above the limit of " + std::to_string(options.max_samples) +
                    " samples");
    std::vector<std::string> warnings;
    if (exr.parts > 1)
        warnings.push_back(path + ": a multi-part OpenEXR file of " + std::to_string(exr.parts) +
                           " parts: only its first part is read");

    Image img(spec.width, spec.height, spec.x, spec.y);
    std::vector<std::size_t> non_finite(std::size_t(spec.nchannels), 0);
    img.set_display_window({spec.full_x, spec.full_y, spec.full_x + spec.full_width - 1,
                            spec.full_y + spec.full_height - 1});
    std::vector<float*> planes;
    for (int c = 0; c < spec.nchannels; ++c) {
        std::string name = c < int(spec.channelnames.size()) ? spec.channelnames[c]
                                                             : "channel" + std::to_string(c);
        if (img.find(name)) name += "_" + std::to_string(c);
        planes.push_back(img.add_channel(name, pixel_type_of(spec.channelformat(c))));
    }
    metadata_from_spec(spec, img.metadata());

    const int nch = spec.nchannels;
    // Tiled files are read in whole rows of tiles: OIIO 2.4's read_scanlines on a tiled EXR
    // dies of SIGFPE. A band may end at the image's end, tile-aligned or not.
    const bool tiled = spec.tile_width > 0;
    if (tiled && (spec.tile_height <= 0 || spec.tile_depth > 1))
        throw Error("cannot read " + path + ": corrupt tile size");
    // The band never has more rows than the image (a 986881 × 1 file of 19 channels must not
    // ask for 64 rows, 4.8 GB, of it: found by fuzz_aov_exr), and no more than kBandBytes
    // unless one row (one row of tiles) is larger.
    const std::int64_t row_bytes = std::int64_t(spec.width) * nch * std::int64_t(sizeof(float));
    const int want_rows = int(std::clamp<std::int64_t>(kBandBytes / row_bytes, 1, kBandRows));
    const int band_rows =
        tiled ? int(std::min<std::int64_t>(
                    spec.height,
                    std::max<std::int64_t>(
                        1, (want_rows + std::int64_t(spec.tile_height) - 1) / spec.tile_height) *
                        spec.tile_height))
              : std::min(want_rows, spec.height);
    std::vector<float> band(std::size_t(band_rows) * spec.width * nch);
    for (int y0 = 0; y0 < spec.height; y0 += band_rows) {
        const int y1 = std::min(spec.height, y0 + band_rows);
        const bool ok =
            tiled ? in->read_tiles(0, 0, spec.x, spec.x + spec.width, spec.y + y0, spec.y + y1,
                                   spec.z, spec.z + 1, 0, nch, OIIO::TypeFloat, band.data())
                  : in->read_scanlines(0, 0, spec.y + y0, spec.y + y1, 0, 0, nch, OIIO::TypeFloat,
                                       band.data());
        if (!ok)
            throw Error("cannot read " + path + ": " + [&] {
                std::string e = in->geterror();
                if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
                return e.empty() ? std::string("truncated or corrupt pixel data") : e;
            }());
        const std::size_t rowpix = std::size_t(spec.width);
        for (int c = 0; c < nch; ++c) {
            float* dst = planes[std::size_t(c)] + std::size_t(y0) * rowpix;
            const float* src = band.data() + c;
            const std::size_t n = std::size_t(y1 - y0) * rowpix;
            for (std::size_t i = 0; i < n; ++i) dst[i] = src[i * std::size_t(nch)];
            if (options.replace_non_finite)
                non_finite[std::size_t(c)] += make_finite(dst, n, kHalfMax);
        }
    }
    in->close();
    std::size_t replaced = 0;
    std::string replaced_in;
    for (int c = 0; c < nch; ++c)
        if (non_finite[std::size_t(c)]) {
            replaced += non_finite[std::size_t(c)];
            replaced_in +=
                (replaced_in.empty() ? "" : ", ") + img.channels()[std::size_t(c)].name();
        }
    if (replaced)
        warnings.push_back(path + ": " + std::to_string(replaced) + " non-finite samples in " +
                           replaced_in + " replaced (NaN -> 0, +-Inf -> +-65504)");
    if (options.replace_non_finite) {
        std::string dropped;
        for (const std::string& name : non_finite_attributes(img.metadata())) {
            img.metadata().erase(name);
            // Cameras write unknown EXIF rationals as 0/0 (Exif:LensSpecification of most
            // phones): normal, and nothing reads them, so they go without a word.
            if (name.rfind("Exif:", 0) == 0 || name.rfind("GPS:", 0) == 0) continue;
            dropped += (dropped.empty() ? "" : ", ") + name;
        }
        if (!dropped.empty())
            warnings.push_back(path + ": attribute(s) " + dropped +
                               " dropped: they hold a NaN or an Inf");
    }
    // A phone photo taken sideways stores its pixels turned and says so in EXIF: the face
    // detector needs it upright.
    const int orientation = img.metadata().get_int("Orientation").value_or(1);
    if (options.auto_orient && orientation >= 2 && orientation <= 8) {
        const Box2i dw = img.data_window();
        if (dw == img.display_window() && dw.xmin == 0 && dw.ymin == 0) {
            img = image_detail::apply_orientation(img, orientation);
            img.metadata().set_int("Orientation", 1);
        } else {
            warnings.push_back(path + ": EXIF Orientation " + std::to_string(orientation) +
                               " not applied: the data window is not the whole image");
        }
    }

    if (info) {
        info->format = in->format_name();
        info->type = pixel_type_of(spec.format);
        info->is_float = spec.format.is_floating_point();
        info->bits_per_sample =
            spec.get_int_attribute("oiio:BitsPerSample", int(spec.format.size() * 8));
        info->nchannels = nch;
        info->data_window = img.data_window();
        info->display_window = img.display_window();
        info->pixel_aspect = spec.get_float_attribute("PixelAspectRatio", 1.0f);
        info->non_finite_samples = replaced;
        info->warnings = std::move(warnings);
    }
    img.set_source_path(path);
    return img;
}

WriteReport write_image(const std::string& path, const Image& image, const WriteOptions& options)
{
    WriteReport report;
    refuse_overwriting_inputs(path, options.protected_paths);
    if (image.pixel_count() == 0 || image.channels().empty())
        throw Error("cannot write " + path + ": the image is empty");
    // The temporary is made (and the destination checked) before OIIO picks the format.
    detail::AtomicFile file(path);

    auto out = OIIO::ImageOutput::create(path);
    if (!out) throw Error("cannot write " + path + ": " + last_oiio_error("unknown file format"));
    const bool exr = std::string(out->format_name()) == "openexr";

    // Which channels go to the file.
    std::vector<const Channel*> chans;
    if (exr) {
        for (const auto& c : image.channels()) chans.push_back(&c);
    } else {
        for (const char* comp : {"R", "G", "B"})
            if (const Channel* c = image.find("", comp)) chans.push_back(c);
        if (chans.empty()) chans.push_back(&image.channels().front());
        if (chans.size() == 2) chans.resize(1);
        if (out->supports("alpha"))
            if (const Channel* a = image.find("", "A")) {
                const float* p = a->data();
                const bool opaque =
                    std::all_of(p, p + a->size(), [](float v) { return v == 1.0f; });
                if (!opaque) chans.push_back(a);
            }
    }
    const int nch = int(chans.size());

    OIIO::ImageSpec spec;
    spec.width = image.width();
    spec.height = image.height();
    spec.nchannels = nch;
    if (exr) {
        const Box2i dw = image.data_window(), disp = image.display_window();
        spec.x = dw.xmin;
        spec.y = dw.ymin;
        spec.full_x = disp.xmin;
        spec.full_y = disp.ymin;
        spec.full_width = disp.width();
        spec.full_height = disp.height();
        spec.format = OIIO::TypeDesc::HALF;
        for (const Channel* c : chans) {
            spec.channelnames.push_back(c->name());
            spec.channelformats.push_back(
                oiio_type_of(c->type() == PixelType::Float ? PixelType::Float : PixelType::Half));
        }
        metadata_to_spec(image.metadata(), spec);
        // ZIP at zlib level 1 by default: a 19-channel 9 MP AOV file writes in ~30 % less CPU
        // time than at OpenEXR's level 4 for a file ~6 % larger (bench_exr_write).
        spec.attribute("compression", options.compression.empty() ? "zip:1" : options.compression);
    } else {
        spec.full_width = spec.width;
        spec.full_height = spec.height;
        int bits = options.bits;
        if (bits == 0) bits = 8;
        spec.format = bits > 8 ? OIIO::TypeDesc::UINT16 : OIIO::TypeDesc::UINT8;
        for (const Channel* c : chans) spec.channelnames.push_back(c->name());
        if (nch == 4) spec.alpha_channel = 3;
        for (const auto& a : image.metadata().attributes())
            if (a.name == "ImageDescription" || a.name == "Artist" || a.name == "Copyright")
                if (a.strings.size() == 1) spec.attribute(a.name, a.strings[0]);
    }

    auto fail = [&](const std::string& why) {
        out.reset();
        file.fail(why);
    };
    // OIIO writes through the temporary's own descriptor (AtomicFile::open_path).
    if (!out->open(file.open_path(), spec)) {
        std::string e = out->geterror();
        if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
        fail(e.empty() ? "cannot create the file" : e);
    }
    std::vector<SampleCounts> counts(static_cast<std::size_t>(nch));
    if (exr) {
        // EXR channels are converted to their file types here (in parallel, with F16C where
        // the CPU has it) and handed to OIIO in the native layout: OIIO's own per-channel
        // conversion of mixed half/float channels costs more than compressing them.
        std::vector<bool> is_float;
        std::size_t pixel_bytes = 0;
        for (const Channel* c : chans) {
            is_float.push_back(c->type() == PixelType::Float);
            pixel_bytes += is_float.back() ? 4 : 2;
        }
        const std::size_t row_bytes = std::size_t(image.width()) * pixel_bytes;
        const std::size_t band_floats = (std::size_t(kExrBandRows) * row_bytes + 3) / 4;
        const std::shared_ptr<float> band = allocate_pixels(band_floats);
        auto* bytes = reinterpret_cast<unsigned char*>(band.get());
        for (int y0 = 0; y0 < image.height(); y0 += kExrBandRows) {
            const int y1 = std::min(image.height(), y0 + kExrBandRows);
            parallel_for(y0, y1, 16, [&](std::int64_t a, std::int64_t b) {
                pack_native_rows(bytes + std::size_t(a - y0) * row_bytes, chans, is_float,
                                 pixel_bytes, image.width(), int(a), int(b), counts);
            });
            if (!out->write_scanlines(spec.y + y0, spec.y + y1, 0, OIIO::TypeUnknown, bytes)) {
                std::string e = out->geterror();
                if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
                fail(e.empty() ? "write failed" : e);
            }
        }
    }
    std::vector<float> band(exr ? 0 : std::size_t(kBandRows) * image.width() * nch);
    std::vector<float> clean(exr ? 0 : std::size_t(kBandRows) * image.width());
    const std::size_t rowpix = std::size_t(image.width());
    for (int y0 = 0; !exr && y0 < image.height(); y0 += kBandRows) {
        const int y1 = std::min(image.height(), y0 + kBandRows);
        const std::size_t n = std::size_t(y1 - y0) * rowpix;
        for (int c = 0; c < nch; ++c) {
            const float* src = chans[std::size_t(c)]->data() + std::size_t(y0) * rowpix;
            float* dst = band.data() + c;
            // Every written sample is finite (DESIGN §5); 8/16-bit files quantise anyway.
            finite_copy(clean.data(), src, n, kHalfMax, counts[std::size_t(c)]);
            for (std::size_t i = 0; i < n; ++i) dst[i * std::size_t(nch)] = clean[i];
        }
        if (!out->write_scanlines(spec.y + y0, spec.y + y1, 0, OIIO::TypeFloat, band.data())) {
            std::string e = out->geterror();
            if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
            fail(e.empty() ? "write failed" : e);
        }
    }
    if (!out->close()) {
        std::string e = out->geterror();
        if (auto nl = e.find('\n'); nl != std::string::npos) e.resize(nl);
        fail(e.empty() ? "write failed" : e);
    }
    out.reset();
    file.commit();
    if (file.swept())
        report.warnings.push_back(path + ": removed " + std::to_string(file.swept()) +
                                  (file.swept() == 1 ? " stale temporary" : " stale temporaries") +
                                  " of it that an interrupted run left (untouched for an hour)");
    std::string clamped_in, nan_in;
    for (int c = 0; c < nch; ++c) {
        const SampleCounts& k = counts[std::size_t(c)];
        report.clamped_samples += k.clamped;
        report.nan_samples += k.nan;
        if (k.clamped)
            clamped_in += (clamped_in.empty() ? "" : ", ") + chans[std::size_t(c)]->name();
        if (k.nan) nan_in += (nan_in.empty() ? "" : ", ") + chans[std::size_t(c)]->name();
    }
    if (report.clamped_samples)
        report.warnings.push_back(path + ": " + std::to_string(report.clamped_samples) +
                                  " samples of " + clamped_in +
                                  " beyond the largest finite value of their type clamped "
                                  "(half: +-65504)");
    if (report.nan_samples)
        report.warnings.push_back(path + ": " + std::to_string(report.nan_samples) +
                                  " NaN samples of " + nan_in + " written as 0");
    return report;
}

}  // namespace facerelight
