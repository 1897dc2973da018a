// The `decompose` plugin (DESIGN §6): --decompose turns a photo into the AOV image of DESIGN §5.
// It is the only plugin that links facerelight::decompose (and so dlib and the face model).
#include <facerelight/aov.h>
#include <facerelight/color.h>
#include <facerelight/decompose.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/plugin.h>

namespace facerelight {
namespace {

DecomposeOptions parse_options(CommandContext& ctx)
{
    const Options& o = ctx.options();
    DecomposeOptions d;
    d.landmarks_file = o.get("landmarks");
    if (!d.landmarks_file.empty()) ctx.session().add_input_path(d.landmarks_file);
    d.landmarks_base = o.get_int("landmarks-base", 1, 0, 1);
    const std::string face = o.get("face", "1");
    if (face == "all")
        d.all_faces = true;
    else
        d.face = o.get_int("face", 1, 1, 1000);
    if (o.has("geometry")) {
        const std::string path = o.get("geometry");
        ctx.session().add_input_path(path);
        ReadOptions ro;
        if (ctx.session().has_setting("max-pixels"))
            ro.max_pixels = std::stoll(ctx.session().setting("max-pixels"));
        ImageFileInfo info;
        d.geometry = std::make_shared<const Image>(read_image(path, ro, &info));
        for (const auto& w : info.warnings) ctx.session().warn(w);
    }
    const std::string method = o.get("albedo", "default");
    d.albedo.method = method == "default" ? AlbedoMethod::Robust : albedo_method_from_name(method);
    d.albedo.order = o.get_int("order", 2, 1, 2);
    d.albedo.iterations = o.get_int("iterations", d.albedo.iterations, 1, 100);
    d.albedo.stride = o.get_int("stride", 0, 0, 64);
    d.fit.iterations = o.get_int("fit-iterations", d.fit.iterations, 0, 1000);
    d.fit.lambda = float(o.get_number("lambda", d.fit.lambda, 0.0, 1e6));
    d.fit.fit_expressions = o.get_bool("expressions", true);
    const bool contour = o.get_bool("contour", true);
    d.fit.front_contour = contour;
    d.fit.occluding_contour = contour;
    d.detect.max_detect_side = o.get_int("detect-side", d.detect.max_detect_side, 80, 16384);
    const std::string up = o.get("upsample", "auto");
    d.detect.upsample = up == "never"    ? UpsamplePolicy::Never
                        : up == "always" ? UpsamplePolicy::Always
                                         : UpsamplePolicy::IfNoFace;
    d.coverage_samples = o.get_int("samples", 4, 1, 8);
    d.refine = o.get_bool("refine", false);
    d.refine_options.iterations =
        o.get_int("refine-iterations", d.refine_options.iterations, 1, 100);
    d.refine_options.solve_size = o.get_int("refine-size", d.refine_options.solve_size, 0, 8192);
    return d;
}

void run_decompose(CommandContext& ctx)
{
    Session& session = ctx.session();
    const std::string model_dir = session.setting("model-dir");
    const std::string landmark_model = session.setting("landmark-model");
    const DecomposeOptions options = parse_options(ctx);
    // The models load once per process, whatever the number of frames or commands.
    auto decomposer = session.cached<Decomposer>(
        "decompose:" + model_dir + "|" + landmark_model,
        [&] { return std::make_shared<Decomposer>(model_dir, landmark_model); });
    auto photo = ctx.pop();
    Image out = decomposer->decompose(*photo, session.color(), options);
    session.info("decomposed " + aov::display_name(*photo) + ": " +
                 out.metadata().get_string("facerelight:fit").value_or("").substr(0, 200));
    ctx.push(std::move(out));
}

void register_decompose(CommandRegistry& reg)
{
    CommandSpec s;
    s.name = "decompose";
    s.summary =
        "photo -> AOV image: normals, albedo, shading, depth, position, matte, confidence, SH";
    s.help =
        "dlib 68 landmarks -> Surrey Face Model fit (pose, shape, expression, contour) -> normal\n"
        "map -> SH lighting and albedo. Needs the Surrey Face Model (--model-dir) and dlib's\n"
        "68-point model (--landmark-model); both are non-commercial, see the README.";
    s.options = {
        {"albedo",
         "default",
         "lighting/albedo solver: default (robust, measured) or thesis (Algorithm 1 as published)",
         {"default", "thesis", "robust"}},
        {"landmarks", "", "68-point .pts file to use instead of detection", {}},
        {"landmarks-base",
         "1",
         "coordinate base of the .pts file (1: 300-W, 0: dlib output)",
         {"0", "1"}},
        {"face", "1", "N: the N-th largest face; all: every face (face2., face3. layers)", {}},
        {"geometry", "", "reuse the fit of this AOV file: solve only lighting and albedo", {}},
        {"order", "2", "SH order: 1 (4 coefficients) or 2 (9)", {"1", "2"}},
        {"iterations", "2", "albedo/lighting iterations", {}},
        {"stride", "0", "solve the lighting on every N-th pixel (0: automatic)", {}},
        {"fit-iterations", "5", "model-fit iterations", {}},
        {"lambda", "8", "identity-shape prior strength (mm^2; independent of face size)", {}},
        {"expressions", "1", "fit expression blendshapes", {"0", "1"}},
        {"contour", "1", "fit the face contour (front and occluding)", {"0", "1"}},
        {"detect-side", "1024", "longest side of the first detection pass", {}},
        {"upsample",
         "auto",
         "finer detection passes: auto (only if no face), never, always",
         {"auto", "never", "always"}},
        {"samples", "4", "matte anti-aliasing: N x N coverage samples per pixel", {}},
        {"refine",
         "0",
         "refine the fitted geometry from the image's shading (shape from shading)",
         {"0", "1"}},
        {"refine-iterations", "3", "refine: rounds of lighting, albedo and depth", {}},
        {"refine-size", "80", "refine: solve-grid size of the face (cells; 0: full res)", {}},
    };
    s.examples = {
        "facerelight portrait.jpg --decompose -o face.exr",
        "facerelight portrait.jpg --decompose:albedo=thesis:landmarks=face.pts -o face.exr",
        "facerelight portrait.jpg --decompose:refine=1 -o face.exr",
        "facerelight frame2.jpg --decompose:geometry=face.exr -o frame2.exr"};
    reg.add<&run_decompose>(std::move(s));
}

}  // namespace
}  // namespace facerelight

FACERELIGHT_PLUGIN("decompose", "photo -> AOV EXR (landmarks, face model fit, albedo, SH lighting)",
                   facerelight::register_decompose)
