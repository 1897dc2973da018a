// bench_shots: flicker of a decomposed shot with and without the shot-level options of
// --decompose (:identity-out= / :identity=, :smooth=, :geometry=; lib/include/facerelight/shot.h,
// docs/sequences.md), on a synthetic moving head under constant light.
//
//   bench_shots [flicker] [--out DIR] [--frames 48] [--size 512] [--noise-px 1.5] [--smooth 4]
//   bench_shots render --out DIR [--frames N] [--size S] [--noise-px σ] [--static]
//   bench_shots stages AOV_PATTERN FIRST LAST      (mean stage times of decomposed frames)
//   bench_shots measure --out DIR [--frames N] [--static] STEM  (flicker of DIR/work/STEM.#.exr
//                                                    against the shot rendered by flicker)
//
// The shot is rendered with the library itself: the Surrey Face Model with a fixed random
// identity (model_shape/model_mesh), a scaled-orthographic Camera turning the head (yaw ±18°,
// pitch ±6°, roll ±3°, a slow drift), rasterize() for N/P/Z/mask, a procedural albedo attached
// to the surface, and relight() of that synthetic AOV image with one constant scene (a key, a
// fill and ambient, fixed to the camera) in albedo mode: R,G,B = albedo × shading over a grey
// plate, plus sensor noise (σ 0.003). The landmarks are the exact projections of the model's
// landmark vertices (jaw points: vertices of the model contour) plus Gaussian jitter of
// --noise-px per coordinate, as real detections jitter; they are written as .pts files and the
// shot is decomposed by the built `facerelight` host with :landmarks=in.#.pts.
//
// Flicker, per pair of consecutive frames, averaged over the shot:
//   normals   mean angle (degrees) between the fitted mesh's camera-space vertex normals in
//             frame t+1 and those of frame t carried along by the TRUE head motion
//             (R_{t+1}·R_tᵀ): 0 for any fit that is consistent over time, whatever its bias;
//             over the vertices that face the camera (true N.Z > 0.3) in both frames. The fitted
//             mesh is rebuilt from the output's facerelight:fit (shape, expression) and
//             facerelight:camera.
//   pixels    mean angle between N of frame t and t+1 at the pixels inside both mattes, next to
//             the same figure for the true normals (the motion itself).
//   SH        relative change ‖L_{t+1} − L_t‖ / ‖L_t‖ of the 27 coefficients (the light is
//             constant, so any change is flicker).
// Accuracy (mean angle of the fitted vertex normals to the true ones) is printed too, so that
// smoothing is seen not to buy stability with error.
#include <facerelight/aov.h>
#include <facerelight/error.h>
#include <facerelight/face_model.h>
#include <facerelight/fit.h>
#include <facerelight/image_io.h>
#include <facerelight/landmarks.h>
#include <facerelight/lighting.h>
#include <facerelight/rasterize.h>
#include <facerelight/relight.h>

#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <random>
#include <string>
#include <vector>

namespace fs = std::filesystem;
using namespace facerelight;

namespace {

struct Args {
    std::string mode = "flicker";
    std::string out = "bench-shots";
    int frames = 48;
    int size = 512;
    float noise_px = 1.5f;
    int smooth = 4;
    bool still = false;
    std::vector<std::string> rest;
};

std::string model_dir()
{
    if (const char* e = std::getenv("FACERELIGHT_MODEL_DIR")) return e;
    return std::string(FACERELIGHT_SOURCE_DIR) + "/../shared/models/sfm";
}

std::string frame_path(const std::string& dir, const std::string& stem, int f, const char* ext)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, ".%04d.%s", f, ext);
    return dir + "/" + stem + buf;
}

// The true head of frame f (1-based): pose and camera of the synthetic shot.
Camera true_camera(int f, int size, bool still)
{
    const double t = double(f - 1);
    const double pi = 3.14159265358979;
    const float yaw = still ? 8.0f : float(18.0 * std::sin(2 * pi * t / 48.0));
    const float pitch = still ? -3.0f : float(6.0 * std::sin(2 * pi * t / 32.0 + 0.5));
    const float roll = still ? 2.0f : float(3.0 * std::sin(2 * pi * t / 40.0 + 1.0));
    Camera c;
    c.rotation = rotation_from_pose(yaw, pitch, roll);
    c.scale = 0.0034f * float(size);  // a face of ~55% of the frame width
    c.translation = {
        float(0.5 * size + (still ? 0.0 : 0.03 * size * std::sin(2 * pi * t / 60.0))),
        float(0.46 * size + (still ? 0.0 : 0.02 * size * std::sin(2 * pi * t / 44.0)))};
    return c;
}

Eigen::VectorXf true_identity(const FaceModel& model)
{
    std::mt19937 rng(7);
    std::normal_distribution<float> n(0.0f, 0.7f);
    Eigen::VectorXf a(model.num_components());
    for (int k = 0; k < a.size(); ++k) a[k] = n(rng);
    return a;
}

// The model vertex standing for each iBUG landmark: the mapping, the model contour for the jaw
// (8 of the 17 contour vertices per side, temple to chin), the mouth corners for 61 and 65.
std::vector<int> landmark_vertices(const FaceModel& model)
{
    std::vector<int> v(68, -1);
    for (const auto& lv : model.landmark_vertices) v[std::size_t(lv.landmark - 1)] = lv.vertex;
    const auto& right = model.model_contour.right;
    const auto& left = model.model_contour.left;
    for (int k = 0; k < 8 && !right.empty() && !left.empty(); ++k) {
        v[std::size_t(k)] = right[std::size_t(k * (int(right.size()) - 1) / 8)];
        v[std::size_t(16 - k)] = left[std::size_t(k * (int(left.size()) - 1) / 8)];
    }
    if (v[60] < 0) v[60] = v[48];
    if (v[64] < 0) v[64] = v[54];
    for (int& x : v)
        if (x < 0) x = v[30];
    return v;
}

Scene constant_scene()
{
    const std::string json = R"({"name": "bench-shots", "lights": [
        {"type": "directional", "azimuth": 35, "elevation": 25, "intensity": 0.75},
        {"type": "directional", "azimuth": -50, "elevation": 0, "intensity": 0.2},
        {"type": "sh", "sh": [0.886, 0, 0, 0, 0, 0, 0, 0, 0, 0.886, 0, 0, 0, 0, 0, 0, 0, 0,
                              0.886, 0, 0, 0, 0, 0, 0, 0, 0]}]})";
    return parse_scene(json, "bench-shots", ".");
}

float albedo_at(const Eigen::Vector3f& p, int c)
{
    const float base[3] = {0.62f, 0.45f, 0.38f};
    const float m = 1.0f + 0.08f * std::sin(p.x() / 7.0f) * std::sin(p.y() / 9.0f) +
                    0.05f * std::sin(p.x() / 3.1f + p.y() / 4.3f);
    return base[c] * m;
}

// A jaw landmark as a detector places it: on the face's outline (the matte's 0.5 crossing) in
// the row of its model contour vertex, on that vertex's side of the nose.
Eigen::Vector2f on_outline(const RasterResult& r, const Eigen::Vector2f& p,
                           const Eigen::Vector2f& nose)
{
    const int y = int(std::lround(p.y()));
    if (y < 0 || y >= r.height) return p;
    const int dir = p.x() >= nose.x() ? 1 : -1;
    auto m = [&](int x) { return x < 0 || x >= r.width ? 0.0f : r.mask[r.index(x, y)]; };
    int x = int(std::lround(nose.x()));
    if (m(x) < 0.5f) return p;
    while (m(x + dir) >= 0.5f && std::abs(x - int(nose.x())) < r.width) x += dir;
    // Between x (inside) and x + dir (outside): the sub-pixel 0.5 crossing.
    const float a = m(x), b = m(x + dir);
    const float t = a > b ? (a - 0.5f) / (a - b) : 0.0f;
    return {float(x) + dir * t, p.y()};
}

// One frame: the photo (R, G, B, linear) and its noisy landmarks.
void render_frame(const FaceModel& model, const Mesh& mesh, const Camera& cam, int size,
                  const Scene& scene, const std::vector<int>& lm_vertices, float noise_px, int f,
                  const std::string& dir)
{
    RasterOptions ro;
    ro.width = ro.height = size;
    const RasterResult r = rasterize(mesh, cam, ro);
    Image aov(size, size);
    const char* rgb[3] = {"R", "G", "B"};
    const char* xyz[3] = {"X", "Y", "Z"};
    const std::size_t n = std::size_t(size) * std::size_t(size);
    for (int c = 0; c < 3; ++c) {
        std::vector<float> plate(n), albedo(n, 0.0f);
        for (std::size_t i = 0; i < n; ++i) {
            plate[i] = 0.18f * (1.0f + 0.5f * float(i % std::size_t(size)) / float(size));
            if (r.triangle[i] < 0) continue;
            const auto& t = model.triangles[std::size_t(r.triangle[i])];
            const Eigen::Vector3f p = r.bary0[i] * mesh.vertices.col(t[0]) +
                                      r.bary1[i] * mesh.vertices.col(t[1]) +
                                      r.bary2[i] * mesh.vertices.col(t[2]);
            albedo[i] = albedo_at(p, c);
        }
        aov.add_channel(rgb[c], PixelType::Float, std::move(plate));
        aov.add_channel(aov::channel(1, "albedo", rgb[c]), PixelType::Float, std::move(albedo));
        aov.add_channel(aov::channel(1, "shading", rgb[c]), PixelType::Float, 0.0f);
    }
    aov.add_channel("A", PixelType::Float, 1.0f);
    const std::vector<float>* nrm[3] = {&r.normal_x, &r.normal_y, &r.normal_z};
    const std::vector<float>* pos[3] = {&r.position_x, &r.position_y, &r.position_z};
    for (int c = 0; c < 3; ++c) {
        aov.add_channel(aov::channel(1, "N", xyz[c]), PixelType::Float,
                        std::vector<float>(*nrm[c]));
        aov.add_channel(aov::channel(1, "P", xyz[c]), PixelType::Float,
                        std::vector<float>(*pos[c]));
    }
    aov.add_channel("Z", PixelType::Float, std::vector<float>(r.depth));
    aov.add_channel(aov::channel(1, "mask", "A"), PixelType::Float, std::vector<float>(r.mask));
    aov::set_sh(aov, 1, ShLight{});
    aov.set_color_space("Linear Rec.709 (sRGB)");

    RelightOptions opt;
    opt.mode = RelightMode::Albedo;
    opt.strength = 1.0f;
    opt.feather_px = 0.0f;
    opt.use_key_side = false;
    Image lit;
    relight(lit, aov, scene, opt);

    std::mt19937 rng(1000u + unsigned(f));
    std::normal_distribution<float> sensor(0.0f, 0.003f), jitter(0.0f, noise_px);
    Image photo(size, size);
    for (int c = 0; c < 3; ++c) {
        std::vector<float> v(lit.find(rgb[c])->data(), lit.find(rgb[c])->data() + n);
        for (float& x : v) x = std::max(0.0f, x + sensor(rng));
        photo.add_channel(rgb[c], PixelType::Half, std::move(v));
    }
    write_image(frame_path(dir, "in", f, "exr"), photo);

    Landmarks lm;
    for (int l = 0; l < 68; ++l) {
        Eigen::Vector2f p = cam.project(mesh.vertices.col(lm_vertices[std::size_t(l)]));
        if (l < 17 && l != 8) p = on_outline(r, p, cam.project(mesh.vertices.col(lm_vertices[30])));
        lm[std::size_t(l)] = p + Eigen::Vector2f(jitter(rng), jitter(rng));
    }
    write_pts(frame_path(dir, "in", f, "pts"), lm);
}

void render_shot(const FaceModel& model, const Args& a, const std::string& dir)
{
    fs::create_directories(dir);
    const Eigen::VectorXf psi = Eigen::VectorXf::Zero(model.num_expressions());
    const Mesh mesh = model_mesh(model, model_shape(model, true_identity(model), psi));
    const Scene scene = constant_scene();
    const std::vector<int> lmv = landmark_vertices(model);
    for (int f = 1; f <= a.frames; ++f)
        render_frame(model, mesh, true_camera(f, a.size, a.still), a.size, scene, lmv, a.noise_px,
                     f, dir);
}

// ---- measuring ----------------------------------------------------------------------------

struct FrameFit {
    Eigen::Matrix3f rotation;  // fitted model → camera rotation
    Eigen::Matrix3Xf normals;  // fitted camera-space vertex normals
    ShLight light;
    const Channel* n[3] = {nullptr, nullptr, nullptr};
    const Channel* mask = nullptr;
    Image image;
};

FrameFit load_fit(const FaceModel& model, const std::string& path)
{
    FrameFit f;
    f.image = read_image(path);
    const auto fit = nlohmann::json::parse(*f.image.metadata().get_string("facerelight:fit"));
    std::vector<float> shape = fit.at("shape").get<std::vector<float>>();
    std::vector<float> expr = fit.at("expression").get<std::vector<float>>();
    const Eigen::VectorXf s =
        model_shape(model, Eigen::Map<Eigen::VectorXf>(shape.data(), Eigen::Index(shape.size())),
                    Eigen::Map<Eigen::VectorXf>(expr.data(), Eigen::Index(expr.size())));
    const std::vector<float> m = f.image.metadata().get_floats("facerelight:camera").value();
    Eigen::Vector3f r1(m[0], m[1], m[2]), r2(-m[4], -m[5], -m[6]), r3(m[8], m[9], m[10]);
    const float scale = r1.norm();
    f.rotation.row(0) = r1.transpose() / scale;
    f.rotation.row(1) = r2.transpose() / scale;
    f.rotation.row(2) = r3.transpose() / scale;
    f.normals = f.rotation * vertex_normals(model_mesh(model, s));
    f.light = aov::get_sh(f.image, 1);
    const char* xyz[3] = {"X", "Y", "Z"};
    for (int c = 0; c < 3; ++c) f.n[c] = f.image.find("N", xyz[c]);
    f.mask = f.image.find("mask", "A");
    return f;
}

double angle_deg(const Eigen::Vector3f& a, const Eigen::Vector3f& b)
{
    const double c = double(a.normalized().dot(b.normalized()));
    return std::acos(std::max(-1.0, std::min(1.0, c))) * 180.0 / 3.14159265358979;
}

struct Flicker {
    double normals = 0, pixels = 0, pixels_true = 0, sh = 0, accuracy = 0, seconds = 0;
};

Flicker measure(const FaceModel& model, const Args& a, const std::string& pattern_dir,
                const std::string& stem)
{
    const Eigen::VectorXf psi = Eigen::VectorXf::Zero(model.num_expressions());
    const Mesh truth = model_mesh(model, model_shape(model, true_identity(model), psi));
    const Eigen::Matrix3Xf true_model_normals = vertex_normals(truth);
    Flicker out;
    FrameFit prev;
    Eigen::Matrix3f prev_true;
    RasterResult prev_raster;
    int pairs = 0;
    for (int f = 1; f <= a.frames; ++f) {
        FrameFit cur = load_fit(model, frame_path(pattern_dir, stem, f, "exr"));
        const Camera cam = true_camera(f, a.size, a.still);
        const Eigen::Matrix3Xf true_n = cam.rotation * true_model_normals;
        RasterOptions ro;
        ro.width = ro.height = a.size;
        RasterResult raster = rasterize(truth, cam, ro);
        double acc = 0;
        int count = 0;
        for (int v = 0; v < true_n.cols(); ++v)
            if (true_n(2, v) > 0.3f) {
                acc += angle_deg(cur.normals.col(v), true_n.col(v));
                ++count;
            }
        out.accuracy += acc / std::max(1, count);
        if (f > 1) {
            const Eigen::Matrix3f motion = cam.rotation * prev_true.transpose();
            const Eigen::Matrix3Xf prev_true_n = prev_true * true_model_normals;
            double sum = 0;
            int k = 0;
            for (int v = 0; v < true_n.cols(); ++v)
                if (true_n(2, v) > 0.3f && prev_true_n(2, v) > 0.3f) {
                    sum += angle_deg(cur.normals.col(v), motion * prev.normals.col(v));
                    ++k;
                }
            out.normals += sum / std::max(1, k);
            double ps = 0, pt = 0;
            std::size_t np = 0;
            for (std::size_t i = 0; i < cur.image.pixel_count(); ++i) {
                if (cur.mask->data()[i] < 0.5f || prev.mask->data()[i] < 0.5f) continue;
                if (raster.mask[i] < 0.5f || prev_raster.mask[i] < 0.5f) continue;
                const Eigen::Vector3f a0(prev.n[0]->data()[i], prev.n[1]->data()[i],
                                         prev.n[2]->data()[i]);
                const Eigen::Vector3f a1(cur.n[0]->data()[i], cur.n[1]->data()[i],
                                         cur.n[2]->data()[i]);
                const Eigen::Vector3f t0(prev_raster.normal_x[i], prev_raster.normal_y[i],
                                         prev_raster.normal_z[i]);
                const Eigen::Vector3f t1(raster.normal_x[i], raster.normal_y[i],
                                         raster.normal_z[i]);
                ps += angle_deg(a0, a1);
                pt += angle_deg(t0, t1);
                ++np;
            }
            out.pixels += ps / double(std::max<std::size_t>(1, np));
            out.pixels_true += pt / double(std::max<std::size_t>(1, np));
            double d = 0, l = 0;
            for (std::size_t c = 0; c < 27; ++c) {
                d += double(cur.light.c[c] - prev.light.c[c]) * (cur.light.c[c] - prev.light.c[c]);
                l += double(prev.light.c[c]) * prev.light.c[c];
            }
            out.sh += std::sqrt(d / std::max(1e-30, l));
            ++pairs;
        }
        prev = std::move(cur);
        prev_true = cam.rotation;
        prev_raster = std::move(raster);
    }
    out.normals /= pairs;
    out.pixels /= pairs;
    out.pixels_true /= pairs;
    out.sh /= pairs;
    out.accuracy /= a.frames;
    return out;
}

double run_host(const std::string& args)
{
    const std::string cmd =
        "OPENIMAGEIO_DEBUG=0 '" + std::string(FACERELIGHT_HOST) + "' -q " + args;
    const auto t0 = std::chrono::steady_clock::now();
    const int st = std::system(cmd.c_str());
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (st != 0) throw Error("facerelight failed (" + std::to_string(st) + "): " + cmd);
    return s;
}

void print_row(const char* name, const Flicker& f, const Flicker& base)
{
    auto cut = [](double v, double b) { return b > 0 ? 100.0 * (1.0 - v / b) : 0.0; };
    std::printf("| %-34s | %6.3f (%+4.0f%%) | %6.3f / %5.3f | %7.4f (%+4.0f%%) | %6.3f | %6.1f |\n",
                name, f.normals, -cut(f.normals, base.normals), f.pixels, f.pixels_true, f.sh,
                -cut(f.sh, base.sh), f.accuracy, f.seconds);
}

int flicker(const Args& a)
{
    const FaceModel model = load_face_model(model_dir());
    const std::string dir = fs::absolute(a.out).string();
    const std::string in = dir + "/in", w = dir + "/work";
    fs::remove_all(dir);
    fs::create_directories(w);
    Args moving = a;
    moving.still = false;
    render_shot(model, moving, in);
    const std::string frames = "--frames 1-" + std::to_string(a.frames) + " ";
    const std::string src = in + "/in.#.exr ";
    const std::string lm = "--decompose:landmarks=" + in + "/in.#.pts";
    const std::string sm = ":smooth=" + std::to_string(a.smooth);
    auto out_of = [&](const std::string& stem) { return " -o " + w + "/" + stem + ".#.exr"; };

    std::printf("moving head, %d frames of %dx%d, landmark jitter σ = %.1f px, smooth = %d\n\n",
                a.frames, a.size, a.size, a.noise_px, a.smooth);
    std::printf(
        "| variant | vertex-normal flicker (°) | pixel flicker (°) fitted / true | SH "
        "flicker | normal error (°) | s |\n|---|---|---|---|---|---|\n");
    const double t_base = run_host(frames + src + lm + out_of("base"));
    Flicker base = measure(model, a, w, "base");
    base.seconds = t_base;
    print_row("per frame (baseline)", base, base);

    // Two passes: the shot identity from every 6th frame, then every frame with it.
    const double t_id = run_host("--frames 1-" + std::to_string(a.frames) + "x6 " + src + lm +
                                 ":identity-out=" + w + "/shot.json");
    const std::string id = ":identity=" + w + "/shot.json";
    auto variant = [&](const char* name, const std::string& stem, const std::string& opts,
                       double extra_s) {
        const double s = run_host(frames + src + lm + opts + out_of(stem));
        Flicker f = measure(model, a, w, stem);
        f.seconds = s + extra_s;
        print_row(name, f, base);
        return f;
    };
    variant(":identity= (shot identity, 2 passes)", "id", id, t_id);
    variant(":smooth=", "sm", sm, 0.0);
    const Flicker shot = variant(":identity= + :smooth=", "shot", id + sm, t_id);

    // The same shot in chunks of 12 frames, as farm tasks run it: without and with --preroll.
    auto chunked = [&](const char* name, const std::string& stem, const std::string& extra) {
        double s = 0;
        for (int first = 1; first <= a.frames; first += 12)
            s += run_host(
                "--frames 1-" + std::to_string(a.frames) + " --farm-slice " +
                std::to_string(first - 1) + ":" + std::to_string(std::min(a.frames, first + 11)) +
                ":" + std::to_string(a.frames) + " " + extra + src + lm + id + sm + out_of(stem));
        Flicker f = measure(model, a, w, stem);
        f.seconds = s + t_id;
        print_row(name, f, base);
        return f;
    };
    chunked("  in chunks of 12, no preroll", "chunk", "");
    const Flicker pre = chunked("  in chunks of 12, --preroll 2N", "chunkpre",
                                "--preroll " + std::to_string(2 * a.smooth) + " ");
    std::printf("\nchunks with --preroll 2N vs one run: SH flicker %s, normal flicker %s\n",
                pre.sh == shot.sh ? "identical" : "DIFFERENT",
                pre.normals == shot.normals ? "identical" : "DIFFERENT");

    // A locked camera and a still head: one fit reused (:geometry=) vs a fit per frame.
    Args still = a;
    still.still = true;
    const std::string sin = dir + "/still";
    render_shot(model, still, sin);
    const std::string ssrc = sin + "/in.#.exr ", slm = "--decompose:landmarks=" + sin + "/in.#.pts";
    std::printf("\nstill head, locked camera (sensor noise and landmark jitter only)\n\n");
    std::printf(
        "| variant | vertex-normal flicker (°) | pixel flicker (°) fitted / true | SH "
        "flicker | normal error (°) | s |\n|---|---|---|---|---|---|\n");
    const double t_still = run_host(frames + ssrc + slm + out_of("still"));
    Flicker sbase = measure(model, still, w, "still");
    sbase.seconds = t_still;
    print_row("per frame (baseline)", sbase, sbase);
    for (const auto& [name, opts] : std::vector<std::pair<const char*, std::string>>{
             {":geometry=frame 1", ":geometry=" + w + "/still.0001.exr"},
             {":geometry=frame 1 + :smooth=", ":geometry=" + w + "/still.0001.exr" + sm}}) {
        const std::string stem =
            std::string("geo") + (opts.find("smooth") != std::string::npos ? "s" : "");
        const double s = run_host(frames + ssrc + "--decompose" + opts + out_of(stem));
        Flicker f = measure(model, still, w, stem);
        f.seconds = s;
        print_row(name, f, sbase);
    }
    return 0;
}

int stages(const Args& a)
{
    if (a.rest.size() != 3) throw Error("usage: bench_shots stages AOV_PATTERN FIRST LAST");
    const int first = std::atoi(a.rest[1].c_str()), last = std::atoi(a.rest[2].c_str());
    std::map<std::string, double> sum;
    int n = 0;
    for (int f = first; f <= last; ++f) {
        std::string path = a.rest[0];
        const auto h = path.find('#');
        char num[16];
        std::snprintf(num, sizeof num, "%04d", f);
        if (h != std::string::npos) path.replace(h, 1, num);
        const Image img = read_image(path);
        const auto j = nlohmann::json::parse(*img.metadata().get_string("facerelight:fit"));
        for (const auto& [k, v] : j.at("timings_ms").items()) sum[k] += v.get<double>();
        ++n;
    }
    for (const auto& [k, v] : sum) std::printf("%s %.1f\n", k.c_str(), v / n);
    return 0;
}

Args parse_args(int argc, char** argv)
{
    Args a;
    int i = 1;
    if (argc > 1 && argv[1][0] != '-') a.mode = argv[i++];
    for (; i < argc; ++i) {
        const std::string s = argv[i];
        auto next = [&]() -> std::string {
            if (i + 1 >= argc) throw Error(s + " needs a value");
            return argv[++i];
        };
        if (s == "--out")
            a.out = next();
        else if (s == "--frames")
            a.frames = std::atoi(next().c_str());
        else if (s == "--size")
            a.size = std::atoi(next().c_str());
        else if (s == "--noise-px")
            a.noise_px = float(std::atof(next().c_str()));
        else if (s == "--smooth")
            a.smooth = std::atoi(next().c_str());
        else if (s == "--static")
            a.still = true;
        else
            a.rest.push_back(s);
    }
    if (a.frames < 2 || a.size < 64) throw Error("need --frames >= 2 and --size >= 64");
    return a;
}

}  // namespace

int main(int argc, char** argv)
{
    try {
        const Args a = parse_args(argc, argv);
        if (a.mode == "render") {
            render_shot(load_face_model(model_dir()), a, a.out);
            return 0;
        }
        if (a.mode == "stages") return stages(a);
        if (a.mode == "measure") {
            if (a.rest.size() != 1) throw Error("usage: bench_shots measure --out DIR STEM");
            const std::string w = fs::absolute(a.out).string() + "/work";
            const Flicker f = measure(load_face_model(model_dir()), a, w, a.rest[0]);
            print_row(a.rest[0].c_str(), f, f);
            return 0;
        }
        return flicker(a);
    } catch (const std::exception& e) {
        std::fprintf(stderr, "bench_shots: %s\n", e.what());
        return 1;
    }
}
