// refine_eval: accuracy and cost of the shading-based geometry refinement (refine.h) with the
// REAL pipeline on Extended Yale B (protocol: docs/REFERENCE_FIGURES.md, bench/yale).
//
//   refine_eval [--data DIR] [--threads N] [--repeat N] [--sweep] [--bounds] [--csv FILE]
//               [--portrait FILE]... [--set KEY=VALUE]... [--verbose]
//
// Per subject the frontal image A+000E+00 (PGM / 255, linear) is padded by 60 px of constant 0.5
// and decomposed by facerelight::Decomposer (detection, landmarks, fit, raster, [refine], albedo)
// without and with refinement. Inside the matte (mask.A > 0.5) ∩ PS-valid ∩ source > 0.05:
//   normals  angle between the AOV's N and the photometric-stereo normal (mean, median, degrees);
//   relight  the AOV's albedo × the SH-9 shading of each directional target light of subsets 1–3
//            on the AOV's N, scale-invariant RMSE against the real photo, mean over 28 targets;
//   true-albedo relight  the same with the PS albedo (the "true albedo on this geometry" figure
//            of REFERENCE_FIGURES.md: 0.0819 / 0.0831 / 0.1018 / 0.0872 on the unrefined eos fit).
// --bounds refines the unrefined AOV again with oracle knowledge (the source's true light, the PS
// albedo as a known albedo, both; the best global rotation of the fitted normals first) and
// prints what each would buy — how much of the fit's error the photo can explain at all.
// --sweep varies iterations, solve size and the regularisation weights, prints a Markdown table
// and, with --csv, writes one CSV row per (variant, subject) — the columns are documented in
// docs/refine.md. --portrait FILE (repeatable) times the refinement on a larger face too (time
// per megapixel of face). Times are the refine stage of facerelight:fit's timings_ms, median of
// N decompositions.
#include "yale_protocol.h"

#include <facerelight/aov.h>
#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/parallel.h>
#include <facerelight/refine.h>
#include <facerelight/sh.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

using namespace facerelight;

namespace {

constexpr int kPad = 60;

struct Metrics {
    double normal_mean = 0, normal_median = 0;
    double relight = 0, relight_true_albedo = 0;
    std::size_t pixels = 0;
    double refine_ms = 0, total_ms = 0;
    double face_px = 0;
    double max_change_mm = 0, edge_change_deg = 0, dark_change_deg = 0;
    int grid_step = 1, iterations = 0;
};

Image padded_source(const yale::Subject& s, const std::string& space)
{
    Image im(s.width + 2 * kPad, s.height + 2 * kPad);
    const char* rgb[3] = {"R", "G", "B"};
    const float* src = s.source_image();
    for (const char* c : rgb) {
        float* px = im.add_channel(c, PixelType::Float, 0.5f);
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x)
                px[std::size_t(y + kPad) * im.width() + (x + kPad)] =
                    src[std::size_t(y) * s.width + x];
    }
    im.set_color_space(space);
    return im;
}

double json_number(const nlohmann::json& j, const char* a, const char* b = nullptr)
{
    if (!j.contains(a)) return 0.0;
    const nlohmann::json& v = j[a];
    if (!b) return v.is_number() ? v.get<double>() : 0.0;
    return v.contains(b) && v[b].is_number() ? v[b].get<double>() : 0.0;
}

/// Pairs (Yale pixel, AOV pixel) of the evaluation mask: matte > 0.5 ∩ PS-valid ∩ source > 0.05.
void evaluation_pixels(const yale::Subject& s, const float* mask, int aov_width,
                       std::vector<std::size_t>& in_s, std::vector<std::size_t>& in_aov)
{
    for (int y = 0; y < s.height; ++y)
        for (int x = 0; x < s.width; ++x) {
            const std::size_t i = std::size_t(y) * s.width + x;
            const std::size_t j = std::size_t(y + kPad) * aov_width + (x + kPad);
            if (s.mask[i] > 0.5f && mask[j] > 0.5f) {
                in_s.push_back(i);
                in_aov.push_back(j);
            }
        }
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b)
{
    const double c = a.dot(b) / std::max(a.norm() * b.norm(), 1e-12);
    return std::acos(std::clamp(c, -1.0, 1.0)) * 180.0 / M_PI;
}

Metrics evaluate(const yale::Subject& s, const Image& aov)
{
    Metrics m;
    const aov::FaceLayers f = aov::face_layers(aov, 1, aov::kNormals | aov::kAlbedo | aov::kMask);
    std::vector<std::size_t> in_aov, in_s;
    evaluation_pixels(s, f.mask, aov.width(), in_s, in_aov);
    m.pixels = in_s.size();
    std::vector<double> angles;
    for (std::size_t k = 0; k < in_s.size(); ++k) {
        const std::size_t i = in_s[k], j = in_aov[k];
        angles.push_back(angle_deg(Eigen::Vector3d(f.normal[0][j], f.normal[1][j], f.normal[2][j]),
                                   Eigen::Vector3d(s.nx[i], s.ny[i], s.nz[i])));
    }
    if (!angles.empty()) {
        double sum = 0;
        for (double v : angles) sum += v;
        m.normal_mean = sum / double(angles.size());
        std::nth_element(angles.begin(), angles.begin() + angles.size() / 2, angles.end());
        m.normal_median = angles[angles.size() / 2];
    }
    int targets = 0;
    for (std::size_t t = 0; t < s.lights.size(); ++t) {
        if (int(t) == s.source) continue;
        const ShLight sh = sh_directional(s.lights[t].direction);
        std::vector<double> a, at, b;
        for (std::size_t k = 0; k < in_s.size(); ++k) {
            const std::size_t i = in_s[k], j = in_aov[k];
            const double shade = sh.shade(0, f.normal[0][j], f.normal[1][j], f.normal[2][j]);
            a.push_back(f.albedo[0][j] * shade);
            at.push_back(s.ps_albedo[i] * shade);
            b.push_back(s.images[t][i]);
        }
        m.relight += yale::si_rmse(a, b);
        m.relight_true_albedo += yale::si_rmse(at, b);
        ++targets;
    }
    if (targets) {
        m.relight /= targets;
        m.relight_true_albedo /= targets;
    }
    for (std::size_t j = 0; j < aov.pixel_count(); ++j) m.face_px += f.mask[j] > 0.0f ? 1 : 0;
    if (auto fit = aov.metadata().get_string("facerelight:fit")) {
        const nlohmann::json j = nlohmann::json::parse(*fit);
        m.refine_ms = json_number(j, "timings_ms", "refine");
        m.total_ms = json_number(j, "timings_ms", "total");
        if (j.contains("refine")) {
            const nlohmann::json& r = j["refine"];
            m.max_change_mm = json_number(r, "max_change_mm");
            m.edge_change_deg = json_number(r, "edge_normal_change_deg");
            m.dark_change_deg = json_number(r, "dark_normal_change_deg");
            m.grid_step = int(json_number(r, "step"));
            m.iterations = int(json_number(r, "iterations"));
        }
    }
    return m;
}

/// What the data can and cannot say (--bounds): the mean normal error of the fit after two
/// oracle corrections that use the photometric-stereo normals themselves.
struct OracleBounds {
    double rotation = 0;  // the best single rotation of all fitted normals (Kabsch), applied
    double rotation_deg = 0;
    Eigen::Vector3d axis = Eigen::Vector3d::UnitX();  // its axis (camera space)
    double slant = 0;  // the PS slant (angle to the view axis) with the fitted azimuth
    Eigen::Matrix3d R = Eigen::Matrix3d::Identity();  // that rotation
};

OracleBounds oracle_bounds(const yale::Subject& s, const Image& aov)
{
    const aov::FaceLayers f = aov::face_layers(aov, 1, aov::kNormals | aov::kMask);
    std::vector<std::size_t> in_s, in_aov;
    evaluation_pixels(s, f.mask, aov.width(), in_s, in_aov);
    OracleBounds b;
    if (in_s.empty()) return b;
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (std::size_t k = 0; k < in_s.size(); ++k) {
        const Eigen::Vector3d a(f.normal[0][in_aov[k]], f.normal[1][in_aov[k]],
                                f.normal[2][in_aov[k]]);
        const Eigen::Vector3d p(s.nx[in_s[k]], s.ny[in_s[k]], s.nz[in_s[k]]);
        cov += p * a.transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(cov, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d d = Eigen::Matrix3d::Identity();
    d(2, 2) = (svd.matrixU() * svd.matrixV().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R = svd.matrixU() * d * svd.matrixV().transpose();
    const Eigen::AngleAxisd aa(R);
    b.rotation_deg = aa.angle() * 180.0 / M_PI;
    b.axis = aa.axis();
    b.R = R;
    for (std::size_t k = 0; k < in_s.size(); ++k) {
        const Eigen::Vector3d a(f.normal[0][in_aov[k]], f.normal[1][in_aov[k]],
                                f.normal[2][in_aov[k]]);
        const Eigen::Vector3d p(s.nx[in_s[k]], s.ny[in_s[k]], s.nz[in_s[k]]);
        b.rotation += angle_deg(R * a, p);
        const double az = std::atan2(a.y(), a.x());
        const double sl = std::acos(std::clamp(p.z() / std::max(p.norm(), 1e-12), -1.0, 1.0));
        const Eigen::Vector3d m(std::sin(sl) * std::cos(az), std::sin(sl) * std::sin(az),
                                std::cos(sl));
        b.slant += angle_deg(m, p);
    }
    b.rotation /= double(in_s.size());
    b.slant /= double(in_s.size());
    return b;
}

/// The AOV with its normals turned by R (the oracle pose correction; P.Z is left alone, which the
/// refinement reads only as the height it adds its change to).
Image rotate_normals(const Image& aov, const Eigen::Matrix3d& R)
{
    Image out = aov;
    const char* xyz[3] = {"X", "Y", "Z"};
    float* n[3];
    for (int c = 0; c < 3; ++c) n[c] = out.find("N", xyz[c])->mutable_data();
    const float* mask = out.find("mask", "A")->data();
    for (std::size_t i = 0; i < out.pixel_count(); ++i) {
        if (!(mask[i] > 0.0f)) continue;
        const Eigen::Vector3d v = R * Eigen::Vector3d(n[0][i], n[1][i], n[2][i]);
        for (int c = 0; c < 3; ++c) n[c][i] = float(v[c]);
    }
    return out;
}

/// Refines the unrefined AOV `aov` (a copy) with oracle knowledge: the source's true light (the
/// directional A+000E+00 light as SH-9, intensity 1) and/or the PS albedo as a known albedo.
Image refine_with_oracle(const yale::Subject& s, const Image& aov, const RefineOptions& base,
                         bool known_light, bool known_albedo)
{
    Image out = aov;
    RefineOptions o = base;
    if (known_light) o.known_light = sh_directional(s.lights[std::size_t(s.source)].direction);
    std::vector<float> albedo;
    if (known_albedo) {
        albedo.assign(out.pixel_count(), 0.0f);
        for (int y = 0; y < s.height; ++y)
            for (int x = 0; x < s.width; ++x) {
                const std::size_t i = std::size_t(y) * s.width + x;
                if (s.ps_valid[i] > 0.5f)
                    albedo[std::size_t(y + kPad) * out.width() + (x + kPad)] = s.ps_albedo[i];
            }
    }
    if (!known_albedo) {
        refine_aov(out, 1, o);
        return out;
    }
    const auto cam = out.metadata().get_floats("facerelight:camera");
    const float* m = cam->data();
    RefineOutputs dst;
    RefineInputs src;
    const char* xyz[3] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c) {
        dst.normal[c] = out.find("N", xyz[c])->mutable_data();
        src.normal[c] = dst.normal[c];
        src.albedo[c] = albedo.data();
    }
    dst.position_z = out.find("P", "Z")->mutable_data();
    src.position_z = dst.position_z;
    const aov::FaceLayers in = aov::face_layers(out, 1, aov::kBeauty | aov::kMask);
    for (int c = 0; c < 3; ++c) src.rgb[c] = in.rgb[c];
    src.mask = in.mask;
    src.width = out.width();
    src.height = out.height();
    src.scale = std::sqrt(m[0] * m[0] + m[1] * m[1] + m[2] * m[2]);
    refine_geometry(dst, src, o);
    return out;
}

/// The options the --bounds table also runs with: more rounds, a wider albedo and a weaker pull
/// toward the fit (the best of a hand search on these subjects; see docs/refine.md).
RefineOptions loose_options(RefineOptions o)
{
    o.iterations = 8;
    o.fidelity = 0.02f;
    o.albedo_sigma = 0.06f;
    o.smoothness = 8e-4f;
    return o;
}

struct Variant {
    std::string name;
    bool refine = true;
    RefineOptions options;
};

std::vector<Variant> sweep_variants()
{
    std::vector<Variant> v;
    v.push_back({"fit only (no refine)", false, {}});
    v.push_back({"default", true, {}});
    for (int it : {1, 2, 4, 6}) {
        Variant x{"iterations " + std::to_string(it), true, {}};
        x.options.iterations = it;
        v.push_back(x);
    }
    for (int steps : {2, 3}) {
        Variant x{"depth steps " + std::to_string(steps), true, {}};
        x.options.depth_steps = steps;
        v.push_back(x);
    }
    for (int size : {40, 80, 120}) {
        Variant x{"solve size " + std::to_string(size), true, {}};
        x.options.solve_size = size;
        v.push_back(x);
    }
    for (float f : {0.25f, 4.0f}) {
        Variant x{"smoothness x" + std::to_string(f).substr(0, 4), true, {}};
        x.options.smoothness *= f;
        v.push_back(x);
    }
    for (float f : {0.25f, 4.0f}) {
        Variant x{"fidelity x" + std::to_string(f).substr(0, 4), true, {}};
        x.options.fidelity *= f;
        v.push_back(x);
    }
    for (float sg : {0.015f, 0.08f}) {
        Variant x{"albedo sigma " + std::to_string(sg).substr(0, 5), true, {}};
        x.options.albedo_sigma = sg;
        v.push_back(x);
    }
    {
        Variant x{"no robust weight", true, {}};
        x.options.robust_scale = 0;
        v.push_back(x);
        Variant y{"no albedo-edge weight", true, {}};
        y.options.edge_scale = 0;
        v.push_back(y);
        Variant z{"robust floor 0.05", true, {}};
        z.options.robust_floor = 0.05f;
        v.push_back(z);
        Variant c{"no confidence weight", true, {}};
        c.options.confidence_power = 0;
        v.push_back(c);
    }
    return v;
}

/// Sets one RefineOptions field from "key=value" (the names of refine_json's "parameters").
void set_option(RefineOptions& o, const std::string& kv)
{
    const std::size_t eq = kv.find('=');
    if (eq == std::string::npos) throw Error("--set wants key=value, got '" + kv + "'");
    const std::string k = kv.substr(0, eq);
    const double v = std::atof(kv.c_str() + eq + 1);
    if (k == "iterations")
        o.iterations = int(v);
    else if (k == "depth_steps")
        o.depth_steps = int(v);
    else if (k == "solve_size")
        o.solve_size = int(v);
    else if (k == "smoothness")
        o.smoothness = float(v);
    else if (k == "fidelity")
        o.fidelity = float(v);
    else if (k == "damping")
        o.damping = float(v);
    else if (k == "albedo_sigma")
        o.albedo_sigma = float(v);
    else if (k == "robust_scale")
        o.robust_scale = float(v);
    else if (k == "robust_floor")
        o.robust_floor = float(v);
    else if (k == "edge_scale")
        o.edge_scale = float(v);
    else if (k == "confidence_power")
        o.confidence_power = float(v);
    else if (k == "edge_band")
        o.edge_band = float(v);
    else if (k == "max_change_mm")
        o.max_change_mm = float(v);
    else
        throw Error("--set: unknown refine option '" + k + "'");
}

}  // namespace

int main(int argc, char** argv)
{
    std::string data = yale::default_data_dir(), csv_path;
    std::vector<std::string> portraits;
    int threads = 0, repeats = 3;
    bool sweep = false, verbose = false, bounds = false;
    std::vector<std::string> sets;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--data" && i + 1 < argc)
            data = argv[++i];
        else if (a == "--threads" && i + 1 < argc)
            threads = std::atoi(argv[++i]);
        else if (a == "--repeat" && i + 1 < argc)
            repeats = std::max(1, std::atoi(argv[++i]));
        else if (a == "--csv" && i + 1 < argc)
            csv_path = argv[++i];
        else if (a == "--portrait" && i + 1 < argc)
            portraits.push_back(argv[++i]);
        else if (a == "--sweep")
            sweep = true;
        else if (a == "--verbose")
            verbose = true;
        else if (a == "--bounds")
            bounds = true;
        else if (a == "--set" && i + 1 < argc)
            sets.push_back(argv[++i]);
        else {
            std::fprintf(stderr,
                         "usage: refine_eval [--data DIR] [--threads N] [--repeat N] [--sweep] "
                         "[--bounds] [--csv FILE] [--portrait FILE]... [--set KEY=VALUE]...\n");
            return 2;
        }
    }
    try {
        RefineOptions base;
        for (const std::string& kv : sets) set_option(base, kv);
        set_thread_count(threads);
        const ColorConfig color = ColorConfig::load();
        const Decomposer decomposer("", "");
        const std::vector<yale::Light> lights = yale::read_lights(data + "/lights.csv");
        const char* names[] = {"yaleB01", "yaleB02", "yaleB22", "yaleB28"};
        const double reference_true_albedo[] = {0.0819, 0.0831, 0.1018, 0.0872};
        std::vector<yale::Subject> subjects;
        std::vector<Image> photos;
        for (const char* name : names) {
            subjects.push_back(yale::load_subject(data, name, lights));
            photos.push_back(padded_source(subjects.back(), color.working_space()));
        }
        auto run_aov = [&](std::size_t k) {
            DecomposeOptions o;
            o.refine = false;
            return decomposer.decompose(photos[k], color, o);
        };
        auto run = [&](std::size_t k, const Variant& v, int reps) {
            DecomposeOptions o;
            o.refine = v.refine;
            o.refine_options = v.options;
            std::vector<double> times;
            Metrics m;
            for (int r = 0; r < reps; ++r) {
                const Image aov = decomposer.decompose(photos[k], color, o);
                const Metrics x = evaluate(subjects[k], aov);
                if (verbose && r == 0 && v.refine)
                    std::fprintf(stderr, "%s %s: %s\n", subjects[k].name.c_str(), v.name.c_str(),
                                 nlohmann::json::parse(
                                     *aov.metadata().get_string("facerelight:fit"))["refine"]
                                     .dump()
                                     .c_str());
                times.push_back(x.refine_ms);
                if (r == 0) m = x;
            }
            std::sort(times.begin(), times.end());
            m.refine_ms = times[times.size() / 2];
            return m;
        };

        std::printf(
            "## Extended Yale B, the real pipeline, without and with refine (%d thread(s))\n\n",
            thread_count());
        std::printf(
            "| subject | px | normals vs PS, fit (mean / median °) | refined | change | relight "
            "si-RMSE, fit | refined | true albedo on fit | on refined | reference: true "
            "albedo on eos fit | refine ms |\n|---|---|---|---|---|---|---|---|---|---|---|\n");
        double sums[6] = {0, 0, 0, 0, 0, 0};
        Variant off{"fit", false, base}, on{"refined", true, base};
        for (std::size_t k = 0; k < subjects.size(); ++k) {
            const Metrics a = run(k, off, 1), b = run(k, on, repeats);
            std::printf(
                "| %s | %zu | %.2f / %.2f | %.2f / %.2f | %+.1f%% | %.4f | %.4f | %.4f | %.4f | "
                "%.4f | %.1f |\n",
                subjects[k].name.c_str(), b.pixels, a.normal_mean, a.normal_median, b.normal_mean,
                b.normal_median, 100.0 * (b.normal_mean / a.normal_mean - 1.0), a.relight,
                b.relight, a.relight_true_albedo, b.relight_true_albedo, reference_true_albedo[k],
                b.refine_ms);
            const double v[6] = {a.normal_mean, b.normal_mean,         a.relight,
                                 b.relight,     a.relight_true_albedo, b.relight_true_albedo};
            for (int i = 0; i < 6; ++i) sums[i] += v[i] / double(subjects.size());
        }
        std::printf("| mean | | %.2f | %.2f | %+.1f%% | %.4f | %.4f | %.4f | %.4f | 0.0885 | |\n",
                    sums[0], sums[1], 100.0 * (sums[1] / sums[0] - 1.0), sums[2], sums[3], sums[4],
                    sums[5]);

        if (bounds) {
            std::printf(
                "\n## What the data allow: the fit, refined as shipped, and with oracle knowledge "
                "(mean normal error vs PS, °)\n\n"
                "| subject | fit | refine | refine, true light | refine, true albedo | refine, "
                "true light + albedo | same 4 with loose options | oracle: best global rotation "
                "of the fit (angle about the axis x, y, z) | oracle rotation, then refine with "
                "true light + albedo | "
                "oracle: PS slant, fitted azimuth |\n"
                "|---|---|---|---|---|---|---|---|---|---|\n");
            double sum[12] = {};
            const RefineOptions loose = loose_options(base);
            for (std::size_t k = 0; k < subjects.size(); ++k) {
                const Image aov = run_aov(k);
                const OracleBounds ob = oracle_bounds(subjects[k], aov);
                double e[10];
                e[0] = evaluate(subjects[k], aov).normal_mean;
                int n = 1;
                for (const RefineOptions* o : {static_cast<const RefineOptions*>(&base), &loose})
                    for (int mode = 0; mode < 4; ++mode)
                        e[n++] = evaluate(subjects[k], refine_with_oracle(subjects[k], aov, *o,
                                                                          mode & 1, mode & 2))
                                     .normal_mean;
                const double posed =
                    evaluate(subjects[k], refine_with_oracle(subjects[k], rotate_normals(aov, ob.R),
                                                             base, true, true))
                        .normal_mean;
                std::printf(
                    "| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f / %.2f / %.2f / %.2f "
                    "| %.2f (%.1f° about %+.2f, %+.2f, %+.2f) | %.2f | %.2f |\n",
                    subjects[k].name.c_str(), e[0], e[1], e[2], e[3], e[4], e[5], e[6], e[7], e[8],
                    ob.rotation, ob.rotation_deg, ob.axis.x(), ob.axis.y(), ob.axis.z(), posed,
                    ob.slant);
                for (int i = 0; i < 9; ++i) sum[i] += e[i] / double(subjects.size());
                sum[9] += ob.rotation / double(subjects.size());
                sum[10] += ob.slant / double(subjects.size());
                sum[11] += posed / double(subjects.size());
            }
            auto pct = [&](double v) { return 100.0 * (v / sum[0] - 1.0); };
            std::printf(
                "| mean | %.2f | %.2f (%+.1f%%) | %.2f (%+.1f%%) | %.2f (%+.1f%%) | %.2f "
                "(%+.1f%%) | %.2f / %.2f / %.2f / %.2f (%+.1f%% / %+.1f%% / %+.1f%% / "
                "%+.1f%%) | %.2f (%+.1f%%) | %.2f (%+.1f%%) | %.2f (%+.1f%%) |\n",
                sum[0], sum[1], pct(sum[1]), sum[2], pct(sum[2]), sum[3], pct(sum[3]), sum[4],
                pct(sum[4]), sum[5], sum[6], sum[7], sum[8], pct(sum[5]), pct(sum[6]), pct(sum[7]),
                pct(sum[8]), sum[9], pct(sum[9]), sum[11], pct(sum[11]), sum[10], pct(sum[10]));
        }

        if (sweep) {
            std::FILE* csv = nullptr;
            if (!csv_path.empty()) {
                csv = std::fopen(csv_path.c_str(), "w");
                if (!csv) throw Error("cannot write " + csv_path);
                std::fprintf(csv,
                             "dataset,subject,variant,refine,iterations,depth_steps,solve_size,"
                             "grid_step,smoothness,fidelity,albedo_sigma,robust_scale,edge_scale,"
                             "face_px,refine_ms,refine_ms_per_face_mp,normal_err_mean_deg,"
                             "normal_err_median_deg,relight_si_rmse,relight_true_albedo_si_rmse,"
                             "max_change_mm,edge_normal_change_deg\n");
            }
            std::printf(
                "\n## Sweep (mean of the 4 subjects; time: median of %d runs, B01..B28 summed "
                "/ face px)\n\n| variant | normals mean ° | relight | true albedo | refine ms "
                "(mean) | ms / face MP |\n|---|---|---|---|---|---|\n",
                repeats);
            for (const Variant& v : sweep_variants()) {
                double nm = 0, rl = 0, ta = 0, ms = 0, px = 0;
                for (std::size_t k = 0; k < subjects.size(); ++k) {
                    const Metrics m = run(k, v, v.refine ? repeats : 1);
                    nm += m.normal_mean / 4;
                    rl += m.relight / 4;
                    ta += m.relight_true_albedo / 4;
                    ms += m.refine_ms / 4;
                    px += m.face_px / 4;
                    if (csv) {
                        const RefineOptions& o = v.options;
                        std::fprintf(csv,
                                     "yale,%s,%s,%d,%d,%d,%d,%d,%g,%g,%g,%g,%g,%.0f,%.3f,%.1f,%.4f,"
                                     "%.4f,%.5f,%.5f,%.3f,%.2f\n",
                                     subjects[k].name.c_str(), v.name.c_str(), v.refine ? 1 : 0,
                                     v.refine ? o.iterations : 0, o.depth_steps, o.solve_size,
                                     m.grid_step, o.smoothness, o.fidelity, o.albedo_sigma,
                                     o.robust_scale, o.edge_scale, m.face_px, m.refine_ms,
                                     m.face_px > 0 ? m.refine_ms / (m.face_px * 1e-6) : 0.0,
                                     m.normal_mean, m.normal_median, m.relight,
                                     m.relight_true_albedo, m.max_change_mm, m.edge_change_deg);
                    }
                }
                std::printf("| %s | %.2f | %.4f | %.4f | %.1f | %.0f |\n", v.name.c_str(), nm, rl,
                            ta, ms, px > 0 ? ms / (px * 1e-6) : 0.0);
            }
            if (csv) std::fclose(csv);
        }

        if (!portraits.empty()) {
            std::printf(
                "\n## Cost on larger faces (median of %d runs)\n\n| portrait | face px | solve "
                "size | grid step | refine ms | ms / face MP | decompose total ms |\n"
                "|---|---|---|---|---|---|---|\n",
                repeats);
            for (const std::string& path : portraits) {
                ImageFileInfo info;
                Image photo = read_image(path, {}, &info);
                convert_input_to_working_space(photo, color, info);
                for (int size : {40, 80, 160, 320, 0}) {
                    DecomposeOptions o;
                    o.refine = true;
                    o.refine_options.solve_size = size;
                    std::vector<double> ms, total;
                    double face = 0;
                    int step = 1;
                    for (int r = 0; r < repeats; ++r) {
                        const Image aov = decomposer.decompose(photo, color, o);
                        const nlohmann::json j =
                            nlohmann::json::parse(*aov.metadata().get_string("facerelight:fit"));
                        ms.push_back(json_number(j, "timings_ms", "refine"));
                        total.push_back(json_number(j, "timings_ms", "total"));
                        step = int(json_number(j["refine"], "step"));
                        face = json_number(j["refine"], "pixels");
                    }
                    std::sort(ms.begin(), ms.end());
                    std::sort(total.begin(), total.end());
                    std::printf("| %s | %.0f | %d | %d | %.1f | %.0f | %.1f |\n",
                                path.substr(path.find_last_of('/') + 1).c_str(), face, size, step,
                                ms[ms.size() / 2], ms[ms.size() / 2] / (face * 1e-6),
                                total[total.size() / 2]);
                }
            }
        }
    } catch (const Error& e) {
        std::fprintf(stderr, "refine_eval: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
