// accuracy_sweep: what accuracy costs in time (DESIGN §9). For every setting of sweep_settings.h
// it runs the real pipeline on
//   - Extended Yale B (yale_pipeline.h: given-light and learned-light relighting, normals vs PS),
//   - synthetic faces with known everything (synthetic_eval.h, the cases of sweep_cases()),
//   - the annotated portraits of ../shared/data/faces (landmark NME, and the decomposition's
//     cost at real photo sizes: the time axis),
// and writes into --out: sweep.csv (every metric and stage time), sweep.md (the tables),
// yale.md (the per-subject Yale table), synthetic.md (per-case errors of the default and the
// thesis), sweep.dat + sweep_front.dat + sweep.gp (the gnuplot input of the plot).
//
//   accuracy_sweep [--shared DIR] [--out DIR] [--repeat N] [--threads N] [--only N,M,…]
//
// Times are in-process wall-clock milliseconds, per face, the median of N runs of each
// decomposition (default 3); the machine's other load is not controlled.
#include "accuracy_report.h"
#include "albedo_texture.h"
#include "portrait_eval.h"
#include "sweep_settings.h"
#include "synthetic_eval.h"
#include "yale_pipeline.h"

#include <facerelight/albedo.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/parallel.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>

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

double seconds_since(std::chrono::steady_clock::time_point t0)
{
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// The albedo texture baked from the decomposition of a real frontal portrait.
AlbedoTexture real_texture(const Decomposer& decomposer, const ColorConfig& color,
                           const std::string& path)
{
    ImageFileInfo info;
    Image photo = read_image(path, {}, &info);
    convert_input_to_working_space(photo, color, info);
    const Image aov = decomposer.decompose(photo, color);
    const FittedFace f = fitted_face(aov, decomposer.model());
    return bake_albedo_texture(aov, f.mesh, f.camera);
}

bool same_detection(const DetectOptions& a, const DetectOptions& b)
{
    return a.max_detect_side == b.max_detect_side && a.upsample == b.upsample &&
           a.min_face_size == b.min_face_size && a.max_upsample == b.max_upsample &&
           a.max_pass_pixels == b.max_pass_pixels && a.half_step == b.half_step &&
           a.score_threshold == b.score_threshold;
}

// The albedo solver alone on the subject's photometric-stereo normals (yale_protocol.h): the
// relight error of REFERENCE_FIGURES.md's first table.
double ps_normals_error(const yale::Subject& s, const AlbedoOptions& options)
{
    return yale::relight_error(s, yale::albedo_on_ps_normals(s, options).data()).sh9;
}

}  // namespace

int main(int argc, char** argv)
{
    std::string shared = default_shared_dir(), out = "accuracy";
    int repeats = 3, threads = 0;
    bool yale_only = false;
    std::set<int> only;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw std::runtime_error("missing value after " + a);
            return argv[++i];
        };
        try {
            if (a == "--shared")
                shared = next();
            else if (a == "--out")
                out = next();
            else if (a == "--repeat")
                repeats = std::stoi(next());
            else if (a == "--threads")
                threads = std::stoi(next());
            else if (a == "--yale-only")
                yale_only = true;
            else if (a == "--only") {
                std::stringstream ss(next());
                std::string cell;
                while (std::getline(ss, cell, ',')) only.insert(std::stoi(cell));
            } else
                throw std::runtime_error("unknown argument " + a);
        } catch (const std::exception& e) {
            std::fprintf(stderr,
                         "accuracy_sweep: %s\nusage: accuracy_sweep [--shared DIR] [--out DIR] "
                         "[--repeat N] [--threads N] [--only N,M]\n",
                         e.what());
            return 2;
        }
    }
    try {
        const auto t_start = std::chrono::steady_clock::now();
        set_thread_count(threads);
        std::filesystem::create_directories(out + "/synthetic");
        const ColorConfig color = ColorConfig::load();
        const Decomposer decomposer(shared + "/models/sfm", "");

        // Extended Yale B.
        const std::string yale_dir = shared + "/data/multilight";
        const std::vector<yale::Light> lights = yale::read_lights(yale_dir + "/lights.csv");
        std::vector<yale::Subject> subjects;
        for (const char* name : {"yaleB01", "yaleB02", "yaleB22", "yaleB28"})
            subjects.push_back(yale::load_subject(yale_dir, name, lights));

        // Annotated portraits and synthetic faces.
        std::vector<Portrait> portraits;
        SyntheticSet synthetic;
        if (!yale_only) {
            portraits = load_portraits(shared + "/data/faces", color);
            std::map<int, AlbedoTexture> procedural;
            for (int tone = 0; tone < 3; ++tone) {
                SkinTextureOptions o;
                o.seed = std::uint32_t(100 + tone);
                o.tone = skin_tone(tone);
                procedural[tone] = procedural_skin_texture(decomposer.model(), o);
            }
            const AlbedoTexture real =
                real_texture(decomposer, color, shared + "/data/faces/fr_biden_official.jpg");
            std::vector<SyntheticFace> faces;
            for (const auto& [name, description] : sweep_cases()) {
                const SyntheticCase c = parse_case(name, description);
                const AlbedoTexture& tex =
                    c.albedo == AlbedoSource::Real ? real : procedural[((c.tone % 3) + 3) % 3];
                faces.push_back(render_synthetic_face(decomposer.model(), c, tex));
            }
            synthetic = make_synthetic_set(std::move(faces), out + "/synthetic");
        }
        std::fprintf(stderr, "accuracy_sweep: data ready in %.1f s\n", seconds_since(t_start));

        const std::vector<Setting> settings = sweep_settings();
        std::vector<SweepRow> rows;
        for (std::size_t si = 0; si < settings.size(); ++si) {
            if (!only.empty() && !only.count(int(si)) && si != 0 && si != 1) continue;
            const Setting& st = settings[si];
            const auto t0 = std::chrono::steady_clock::now();
            SweepRow row;
            row.index = int(si);
            row.name = st.name;
            row.knob = st.knob;
            std::vector<yale::Decomposition> decs;
            for (const yale::Subject& s : subjects) {
                decs.push_back(
                    yale::decompose_frontal(decomposer, color, s, st.decompose, repeats));
                const yale::PipelineErrors e =
                    yale::evaluate(s, decs.back(), st.relight, st.shadows);
                row.yale.push_back(
                    {s.name, e, 0.0, ps_normals_error(s, st.decompose.albedo), decs.back().times});
            }
            if (yale_only) {
                std::fprintf(stderr, "  %s: %.4f %.4f %.4f %.4f mean %.4f | PS normals %.4f\n",
                             st.name.c_str(), row.yale[0].errors.relit, row.yale[1].errors.relit,
                             row.yale[2].errors.relit, row.yale[3].errors.relit, row.yale_relit(),
                             row.yale_ps_relit());
                rows.push_back(std::move(row));
                continue;
            }
            const double t_yale = seconds_since(t0);
            // Relight-only knobs leave the decomposition as it is: its cost, landmarks and learned
            // lights (SH lights, neither exact nor shadowed) are the default's.
            const bool relight_only = st.knob == "relight shading" || st.knob == "shadow quality";
            const bool same_detect =
                !rows.empty() && same_detection(st.decompose.detect, settings[0].decompose.detect);
            if (relight_only && !rows.empty()) {
                for (std::size_t k = 0; k < subjects.size(); ++k)
                    row.yale[k].learned = rows.front().yale[k].learned;
            } else if (st.knob == "detection scale" || st.knob == "raster") {
                for (YaleRow& y : row.yale) y.learned = std::nan("");  // not measured
            } else {
                std::vector<std::vector<ShLight>> learned;
                for (std::size_t k = 0; k < subjects.size(); ++k)
                    learned.push_back(
                        yale::learn_lights(decomposer, color, subjects[k], decs[k], st.decompose));
                for (std::size_t k = 0; k < subjects.size(); ++k)
                    row.yale[k].learned =
                        yale::learned_light_error(subjects[k], decs[k], learned, k, st.relight);
            }
            const double t_learned = seconds_since(t0);
            row.synthetic = evaluate_synthetic(decomposer, color, synthetic, st.decompose,
                                               st.relight, st.shadows);
            const double t_synth = seconds_since(t0);
            if (relight_only && !rows.empty()) {
                row.portraits = rows.front().portraits;
            } else {
                row.portraits = evaluate_portraits(decomposer, color, portraits, st.decompose,
                                                   repeats, !same_detect);
                if (same_detect) {
                    row.portraits.nme = rows.front().portraits.nme;
                    row.portraits.found = rows.front().portraits.found;
                }
            }
            rows.push_back(std::move(row));
            std::fprintf(stderr,
                         "accuracy_sweep: [%zu/%zu] %s: yale %.4f, synthetic %.4f, %.0f ms/face "
                         "(yale %.1f s, learned %.1f s, synthetic %.1f s, portraits %.1f s)\n",
                         si + 1, settings.size(), st.name.c_str(), rows.back().yale_relit(),
                         rows.back().synthetic.mean.relit, rows.back().time_ms(), t_yale,
                         t_learned - t_yale, t_synth - t_learned, seconds_since(t0) - t_synth);
        }
        charge_times(rows);
        mark_pareto(rows);
        ReportContext ctx;
        ctx.repeats = repeats;
        ctx.threads = thread_count();
        ctx.portraits = int(portraits.size());
        ctx.synthetic_cases = int(synthetic.faces.size());
        for (const SyntheticFace& f : synthetic.faces) ctx.case_names.push_back(f.spec.name);
        ctx.seconds = seconds_since(t_start);
        write_reports(out, rows, ctx);
        std::fprintf(stderr, "accuracy_sweep: wrote %s in %.1f s\n", out.c_str(), ctx.seconds);
    } catch (const Error& e) {
        std::fprintf(stderr, "accuracy_sweep: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
