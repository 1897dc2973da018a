// yale_eval: accuracy and cost of the albedo + lighting methods on Extended Yale B with
// photometric-stereo normals (protocol: docs/REFERENCE_FIGURES.md, yale_protocol.h): the albedo
// solver alone, on exact geometry. The same protocol through the whole pipeline (fitted geometry,
// relight()) is yale_pipeline.h, run by bench/accuracy/accuracy_sweep.
//
//   yale_eval [--data DIR] [--threads N] [--repeat N]
//
// DIR defaults to ../shared/data/multilight beside the source tree. Prints Markdown: the protocol
// table (to compare with REFERENCE_FIGURES.md), an ablation of the default method's ideas, and
// the conditioning of each solve. Times are the median of N runs of one RGB solve (the grey
// image is fed as R = G = B) on this machine, with N threads.
#include "yale_protocol.h"

#include <facerelight/albedo.h>
#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace facerelight;

namespace {

struct Run {
    std::vector<float> albedo[3], shading[3], confidence;
    AlbedoResult result;
    double ms = 0;
};

Run run(const yale::Subject& s, const AlbedoOptions& options, int repeats)
{
    Run r;
    const std::size_t n = s.count();
    AlbedoOutputs dst;
    for (int c = 0; c < 3; ++c) {
        r.albedo[c].assign(n, 0.0f);
        r.shading[c].assign(n, 0.0f);
        dst.albedo[c] = r.albedo[c].data();
        dst.shading[c] = r.shading[c].data();
    }
    r.confidence.assign(n, 0.0f);
    dst.confidence = r.confidence.data();
    AlbedoInputs src;
    for (int c = 0; c < 3; ++c) {
        src.rgb[c] = s.source_image();
    }
    src.normal[0] = s.nx.data();
    src.normal[1] = s.ny.data();
    src.normal[2] = s.nz.data();
    src.mask = s.mask.data();
    src.count = n;
    src.width = s.width;
    src.height = s.height;
    std::vector<double> times;
    for (int k = 0; k < std::max(repeats, 1); ++k) {
        r.result = estimate_albedo(dst, src, options);
        times.push_back(r.result.timings.total_ms);
    }
    std::sort(times.begin(), times.end());
    r.ms = times[times.size() / 2];
    return r;
}

struct Variant {
    std::string name;
    AlbedoOptions options;
};

std::vector<Variant> ablation()
{
    AlbedoOptions plain;  // the robust pipeline with every idea switched off
    plain.nonnegative_light = false;
    plain.median_window = 0.0f;
    plain.robust_iterations = 0;
    plain.highlight_sigma = 0.0f;
    plain.stride = 1;
    std::vector<Variant> v;
    AlbedoOptions thesis;
    thesis.method = AlbedoMethod::Thesis;
    v.push_back({"thesis Algorithm 1 (2 iterations)", thesis});
    v.push_back({"least squares, exclusions only", plain});
    AlbedoOptions o = plain;
    o.nonnegative_light = true;
    v.push_back({"+ non-negative light", o});
    o.robust_iterations = AlbedoOptions{}.robust_iterations;
    v.push_back({"+ Tukey IRLS", o});
    o.highlight_sigma = AlbedoOptions{}.highlight_sigma;
    v.push_back({"+ highlight clamp (stride 1)", o});
    v.push_back({"**default** (+ auto stride)", AlbedoOptions{}});
    AlbedoOptions d;
    d.median_window = 0.14f;
    v.push_back({"default + median prefilter 0.14", d});
    d.highlight_sigma = 2.5f;
    v.push_back({"earlier default (median 0.14, clamp 2.5σ)", d});
    d = {};
    d.nonnegative_light = false;
    v.push_back({"default without non-negative light", d});
    d = {};
    d.robust_iterations = 0;
    v.push_back({"default without IRLS", d});
    d = {};
    d.highlight_sigma = 0.0f;
    v.push_back({"default without highlight clamp", d});
    for (int stride : {1, 2, 4, 6}) {
        d = {};
        d.stride = stride;
        v.push_back({"default, stride " + std::to_string(stride), d});
    }
    d = {};
    d.order = 1;
    v.push_back({"default, SH order 1", d});
    d = {};
    d.fallback = AlbedoOptions::Fallback::Tikhonov;
    d.max_condition = 1e3;
    v.push_back({"default, Tikhonov to condition 1e3", d});
    return v;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string data = yale::default_data_dir();
    int threads = 0, repeats = 5;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--data" && i + 1 < argc)
            data = argv[++i];
        else if (a == "--threads" && i + 1 < argc)
            threads = std::atoi(argv[++i]);
        else if (a == "--repeat" && i + 1 < argc)
            repeats = std::atoi(argv[++i]);
        else {
            std::fprintf(stderr, "usage: yale_eval [--data DIR] [--threads N] [--repeat N]\n");
            return 2;
        }
    }
    try {
        set_thread_count(threads);
        const std::vector<yale::Light> lights = yale::read_lights(data + "/lights.csv");
        const char* names[] = {"yaleB01", "yaleB02", "yaleB22", "yaleB28"};
        std::vector<yale::Subject> subjects;
        for (const char* name : names) subjects.push_back(yale::load_subject(data, name, lights));

        std::printf("## Extended Yale B, PS normals (%d thread(s), median of %d runs)\n\n",
                    thread_count(), repeats);
        std::printf(
            "| subject | mask px | identity | Alg.1 SH-9 | Alg.1 exact | Alg.1, 1 it. "
            "(ref. script) | naive ratio | PS albedo SH-9 | PS albedo exact (oracle) | "
            "default SH-9 | default exact | Alg.1 ms | default ms |\n");
        std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        AlbedoOptions thesis;
        thesis.method = AlbedoMethod::Thesis;
        AlbedoOptions thesis1 = thesis;
        thesis1.iterations = 1;
        std::vector<std::string> diagnostics, stages;
        for (const yale::Subject& s : subjects) {
            const Run t = run(s, thesis, repeats);
            const Run t1 = run(s, thesis1, 1);
            const Run d = run(s, AlbedoOptions{}, repeats);
            const yale::RelightError et = yale::relight_error(s, t.albedo[0].data());
            const yale::RelightError et1 = yale::relight_error(s, t1.albedo[0].data());
            const yale::RelightError ed = yale::relight_error(s, d.albedo[0].data());
            const yale::RelightError eps = yale::relight_error(s, s.ps_albedo.data());
            std::printf(
                "| %s | %zu | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | "
                "%.4f | %.2f | %.2f |\n",
                s.name.c_str(), s.mask_pixels, yale::identity_error(s), et.sh9, et.exact, et1.sh9,
                yale::ratio_error(s, t.shading[0].data()), eps.sh9, eps.exact, ed.sh9, ed.exact,
                t.ms, d.ms);
            // Why the naive ratio is erratic: the pixels where Algorithm 1's shading nears 0.
            double mean_s = 0, min_s = 1e30;
            std::size_t near_zero = 0;
            for (std::size_t i = 0; i < s.count(); ++i)
                if (s.mask[i] > 0.5f) {
                    mean_s += t.shading[0][i];
                    min_s = std::min(min_s, double(std::abs(t.shading[0][i])));
                }
            mean_s /= double(s.mask_pixels);
            for (std::size_t i = 0; i < s.count(); ++i)
                if (s.mask[i] > 0.5f && t.shading[0][i] < 0.05 * mean_s) ++near_zero;
            char line[512];
            std::snprintf(line, sizeof line,
                          "| %s | %.3g | %.3g | %zu | %.2g | %d | %zu | %s | %s |", s.name.c_str(),
                          t.result.worst_condition, d.result.worst_condition, near_zero,
                          min_s / mean_s, d.result.stride, d.result.solve_pixels,
                          t.result.warning.empty() ? "—" : t.result.warning.c_str(),
                          d.result.warning.empty() ? "—" : d.result.warning.c_str());
            diagnostics.push_back(line);
            const AlbedoTimings& tm = d.result.timings;
            std::snprintf(line, sizeof line, "| %s | %.2f | %.2f | %.2f | %.2f | %.2f | %.2f |",
                          s.name.c_str(), tm.prepare_ms, tm.grid_ms, tm.lighting_ms, tm.albedo_ms,
                          tm.confidence_ms, tm.total_ms);
            stages.push_back(line);
        }

        std::printf("\n## Ablation of the default (SH-9 targets; mean of the 4 subjects)\n\n");
        std::printf("| variant | yaleB01 | yaleB02 | yaleB22 | yaleB28 | mean | ms (B01) |\n");
        std::printf("|---|---|---|---|---|---|---|\n");
        for (const Variant& v : ablation()) {
            double sum = 0;
            double ms = 0;
            std::string cells;
            for (std::size_t k = 0; k < subjects.size(); ++k) {
                const Run r = run(subjects[k], v.options, k == 0 ? repeats : 1);
                if (k == 0) ms = r.ms;
                const double e = yale::relight_error(subjects[k], r.albedo[0].data()).sh9;
                sum += e;
                char cell[32];
                std::snprintf(cell, sizeof cell, " %.4f |", e);
                cells += cell;
            }
            std::printf("| %s |%s %.4f | %.2f |\n", v.name.c_str(), cells.c_str(),
                        sum / double(subjects.size()), ms);
        }
        // The lighting bound: the source's own light known exactly (albedo = I / s_src, SH-9).
        {
            double sum = 0;
            std::string cells;
            for (const yale::Subject& s : subjects) {
                const ShLight src = sh_directional(s.lights[std::size_t(s.source)].direction);
                std::vector<float> rho(s.count(), 0.0f);
                for (std::size_t i = 0; i < s.count(); ++i) {
                    const float sh = src.shade(0, s.nx[i], s.ny[i], s.nz[i]);
                    if (s.mask[i] > 0.5f && sh > 1e-6f) rho[i] = s.source_image()[i] / sh;
                }
                const double e = yale::relight_error(s, rho.data()).sh9;
                sum += e;
                char cell[32];
                std::snprintf(cell, sizeof cell, " %.4f |", e);
                cells += cell;
            }
            std::printf("| (bound) source light known: I / s_src | %s %.4f | — |\n", cells.c_str(),
                        sum / double(subjects.size()));
        }

        std::printf("\n## Conditioning (worst channel of BᵀWB of the final solve)\n\n");
        std::printf(
            "| subject | Alg.1 condition | default condition | Alg.1 px with s < 0.05·mean | Alg.1 "
            "min abs(s) / mean | default stride | default solve px | Alg.1 warning | default "
            "warning |\n|---|---|---|---|---|---|---|---|---|\n");
        for (const std::string& l : diagnostics) std::printf("%s\n", l.c_str());
        std::printf(
            "\n## Stages of the default (ms, last run)\n\n| subject | prepare | grid + median "
            "| lighting | albedo + shading | confidence | total "
            "|\n|---|---|---|---|---|---|---|\n");
        for (const std::string& l : stages) std::printf("%s\n", l.c_str());
    } catch (const Error& e) {
        std::fprintf(stderr, "yale_eval: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
