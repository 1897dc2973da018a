// The `relight` plugin (DESIGN §6, §7): the relight tools. They read only AOV EXRs: no face
// model, no landmark model, no dlib (this plugin links facerelight::core alone).
//
//   --relight STYLE|FILE.json     a named style or a style/scene file
//   --relight-from OTHER.exr      the lighting of another decomposition (shot matching)
//   --relight-env FILE.hdr|.exr   a lat-long HDR environment, projected to SH
//   --scene FILE.json             a scene of lights with planned effects (shadows, specular)
//   --savestyle FILE.json         the top image's lighting as a style (learning styles)
//   --sphere STYLE|FILE.json      a lit sphere preview of a style or scene
//   --styles                      list styles with descriptions
#include <facerelight/aov.h>
#include <facerelight/color.h>
#include <facerelight/error.h>
#include <facerelight/files.h>
#include <facerelight/image_io.h>
#include <facerelight/lighting.h>
#include <facerelight/plugin.h>
#include <facerelight/relight.h>
#include <facerelight/validate_aov.h>

#include <cstdio>
#include <filesystem>

namespace fs = std::filesystem;

namespace facerelight {
namespace {

// Styles and scenes are defined in Linear Rec.709 (DESIGN §4).
const char* kStyleSpace = "Linear Rec.709 (sRGB)";

std::string working_space_of(const Image& img, const ColorConfig& cfg)
{
    if (auto ws = img.metadata().get_string("facerelight:workingSpace")) return *ws;
    return img.color_space().empty() ? cfg.working_space() : img.color_space();
}

Eigen::Matrix3f matrix_between(Session& session, const std::string& from, const std::string& to)
{
    const ColorConfig& cfg = session.color();
    if (!cfg.has_space(from) || !cfg.has_space(to)) {
        session.warn("colour space '" + (cfg.has_space(from) ? to : from) +
                     "' is not in the OCIO config: lighting used without primaries conversion");
        return Eigen::Matrix3f::Identity();
    }
    return cfg.linear_matrix(from, to);
}

// Options shared by every command that relights.
std::vector<OptionSpec> relight_options()
{
    return {
        {"mode",
         "albedo",
         "albedo: albedo x new shading (the thesis); ratio: image x new/old shading, keeps texture "
         "and highlights",
         {"albedo", "ratio"}},
        {"strength", "1", "0..1, mix from the original lighting (0) to the new one (1)", {}},
        {"rotate", "0", "turn the lighting about the view axis, degrees counter-clockwise", {}},
        {"exposure", "0", "stops applied to the new light", {}},
        {"feather",
         "auto",
         "inward feather of the matte in pixels (auto: none for the whole portrait, whose "
         "matte.A is already soft; 3% of the face size for a face-only file)",
         {}},
        {"exact",
         "0",
         "evaluate every light exactly instead of collapsing diffuse lights to SH",
         {"0", "1"}},
        {"face", "1", "which face: N (1 = largest) or all", {}},
        {"neutral",
         "0",
         "1: the lighting without its colour (every light grey at its luminance), for grey or "
         "neutral plates",
         {"0", "1"}},
        {"match-exposure",
         "1 for styles, else 0",
         "scale the new light so the brightest 2% of the face's shading keep their level",
         {"0", "1"}},
    };
}

RelightOptions parse_relight_options(const Options& o, const Image& img, Session& session,
                                     bool with_style_matrix, bool view_rotate)
{
    RelightOptions r;
    if (o.has("mode")) r.mode = parse_relight_mode(o.get("mode"), "--" + o.command() + ":mode");
    if (o.has("strength")) r.strength = float(o.get_number("strength", 1.0, 0.0, 1.0));
    if (view_rotate) r.rotate_deg = float(o.get_number("rotate", 0.0, -36000.0, 36000.0));
    r.exposure = float(o.get_number("exposure", 0.0, -30.0, 30.0));
    if (o.has("feather") && o.get("feather") != "auto")
        r.feather_px = float(o.get_number("feather", 0.0, 0.0, 10000.0));
    r.exact = o.get_bool("exact", false);
    // Styles are looks: by default they keep the face's exposure. Scenes, maps and other shots
    // carry physical intensities and are used as given.
    r.match_exposure = o.get_bool("match-exposure", o.command() == "relight");
    if (with_style_matrix)
        r.style_to_working =
            matrix_between(session, kStyleSpace, working_space_of(img, session.color()));
    return r;
}

// The layers a relight with `scene` reads, and what for (for the message of a missing layer).
std::vector<aov::LayerNeed> layer_needs(const Scene& scene, const std::string& command)
{
    std::vector<aov::LayerNeed> needs = {
        {aov::kBeauty | aov::kAlbedo | aov::kShading | aov::kNormals | aov::kMask,
         "every relight"}};
    std::string shadows, points;
    for (std::size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        const std::string label =
            std::to_string(i + 1) + (l.name.empty() ? std::string() : " (" + l.name + ")");
        if (l.shadows) shadows += (shadows.empty() ? "" : ", ") + label;
        if (l.type == LightType::Point) points += (points.empty() ? "" : ", ") + label;
    }
    const std::string what = scene.name.empty() ? command : command + " " + scene.name;
    if (!shadows.empty())
        needs.push_back({aov::kPosition, "the cast shadows of " + what + "'s light " + shadows});
    if (!points.empty())
        needs.push_back({aov::kPosition, "the point light " + points + " of " + what});
    return needs;
}

std::vector<int> faces_to_relight(const Options& o, const Image& img,
                                  const std::vector<aov::LayerNeed>& needs)
{
    const int n = aov::face_count(img);
    if (n == 0) aov::face_layers(img, 1, needs);  // throws: names every missing layer
    const std::string f = o.get("face", "1");
    std::vector<int> faces;
    if (f == "all") {
        for (int i = 1; i <= n; ++i) faces.push_back(i);
    } else {
        const int face = o.get_int("face", 1, 1, 1000);
        if (face > n)
            throw Error(aov::display_name(img) + " has " + std::to_string(n) + " face(s), not " +
                        std::to_string(face));
        faces.push_back(face);
    }
    for (int face : faces) aov::face_layers(img, face, needs);
    return faces;
}

// facerelight:relitWith: the style or scene (DESIGN §5), the file it came from, and the command
// with the options given: "rembrandt (/…/styles/rembrandt.json), --relight:strength=0.5".
std::string relit_with(const CommandContext& ctx, const Scene& scene)
{
    std::string s = !scene.name.empty()   ? scene.name
                    : !ctx.args().empty() ? ctx.args().front()
                                          : std::string("scene");
    if (!scene.path.empty() && scene.path != s) s += " (" + scene.path + ")";
    s += ", --" + ctx.options().command();
    for (const auto& [k, v] : ctx.options().values()) s += ":" + k + "=" + v;
    return s;
}

// Relights every requested face of the popped image with `scene` and pushes the result.
void relight_top(CommandContext& ctx, const Scene& scene_in, bool style_matrix,
                 bool view_rotate = true)
{
    const Scene scene =
        ctx.options().get_bool("neutral", false) ? neutral_scene(scene_in) : scene_in;
    auto src = ctx.pop();
    // A file from a newer facerelight may mean its layers differently: refuse, do not guess.
    if (const auto v = src->metadata().get_int("facerelight:aovVersion");
        v && (*v < 1 || *v > aov::kVersion))
        throw Error(aov::display_name(*src) + ": facerelight:aovVersion " + std::to_string(*v) +
                    " is not a version this facerelight reads (1 to " +
                    std::to_string(aov::kVersion) + "): written by a newer facerelight?");
    const std::string command = "--" + ctx.options().command();
    const std::vector<int> faces =
        faces_to_relight(ctx.options(), *src, layer_needs(scene, command));
    // Relit in place when nothing else holds the popped image (relight.h): its planes move into
    // the result instead of being copied (24 bytes a pixel less at the peak).
    auto out = src.use_count() == 1 ? std::make_shared<Image>(std::move(*src))
                                    : std::make_shared<Image>(*src);
    AovCheckOptions check;
    check.command = command;
    const AovCheckReport report = validate_aov(*out, faces, check);
    for (const auto& c : report.corrections) ctx.session().warn(c);
    for (const auto& w : report.warnings) ctx.session().warn(w);
    RelightOptions opts =
        parse_relight_options(ctx.options(), *out, ctx.session(), style_matrix, view_rotate);
    for (int face : faces) {
        opts.face = face;
        const RelightResult r = relight(*out, *out, scene, opts);
        for (const auto& p : r.plan.passes) ctx.session().record_pass(p.name, p.milliseconds);
        for (const auto& line : explain_lines(r.plan)) ctx.session().record_explanation(line);
        for (const auto& n : r.notes) ctx.session().info(n);
        for (const auto& w : r.warnings) ctx.session().warn(w);
        if (r.collapse)
            ctx.session().info("SH-9 collapse vs exact: max " + std::to_string(r.collapse->max) +
                               ", RMS " + std::to_string(r.collapse->rms));
        out->metadata().set_string(aov::attribute(face, "relitWith"), relit_with(ctx, scene));
    }
    ctx.push(out);
}

// The files a style or scene was read from (its file, its maps) are inputs: never written over.
void add_input_paths(Session& session, const std::string& path, const Scene& scene)
{
    if (!path.empty()) session.add_input_path(path);
    for (const Light& l : scene.lights)
        if (!l.resolved_file.empty()) session.add_input_path(l.resolved_file);
}

void run_relight(CommandContext& ctx)
{
    const Style style = find_style(ctx.arg(0));
    add_input_paths(ctx.session(), style.path, style.scene);
    Scene scene = style.scene;
    if (scene.path.empty()) scene.path = style.path;
    relight_top(ctx, scene, true);
}

void run_scene(CommandContext& ctx)
{
    const Scene scene = load_scene(ctx.arg(0));
    add_input_paths(ctx.session(), scene.path, scene);
    relight_top(ctx, scene, true);
}

void run_relight_env(CommandContext& ctx)
{
    // For a map, :rotate turns it about +y (DESIGN §7), not about the view axis.
    const float rotate = float(ctx.options().get_number("rotate", 0.0, -36000.0, 36000.0));
    const float k = float(ctx.options().get_number("intensity", 1.0, 0.0, 1e6));
    ctx.session().add_input_path(ctx.arg(0));
    const Scene scene = scene_from_env(ctx.arg(0), rotate, k);
    relight_top(ctx, scene, true, false);
}

void run_relight_from(CommandContext& ctx)
{
    ctx.session().add_input_path(ctx.arg(0));
    ImageFileInfo info;
    const Image other = read_image(ctx.arg(0), ctx.session().read_options(), &info);
    for (const auto& w : info.warnings) ctx.session().warn(w);
    const int other_face = ctx.options().get_int("from-face", 1, 1, 1000);
    ShLight sh = aov::get_sh(other, other_face);
    // The other file's SH is in its working space; bring it into this image's.
    const ColorConfig& cfg = ctx.session().color();
    const std::string from_ws = working_space_of(other, cfg);
    const std::string to_ws = working_space_of(ctx.top(), cfg);
    if (from_ws != to_ws)
        sh = sh_color_transform(sh, matrix_between(ctx.session(), from_ws, to_ws));
    Scene scene = scene_from_sh(sh, "from:" + fs::path(ctx.arg(0)).filename().string());
    relight_top(ctx, scene, false);
}

void run_savestyle(CommandContext& ctx)
{
    const Image& img = ctx.top();
    const std::string& path = ctx.arg(0);
    if (!fs::path(path).has_extension() || fs::path(path).extension() != ".json")
        throw Error("--savestyle " + path + ": a style file must end in .json");
    ShLight sh = aov::get_sh(img, ctx.options().get_int("face", 1, 1, 1000));
    // Styles are stored in Linear Rec.709 (DESIGN §4).
    const std::string ws = working_space_of(img, ctx.session().color());
    if (ws != kStyleSpace)
        sh = sh_color_transform(sh, matrix_between(ctx.session(), ws, kStyleSpace));
    const std::string name = ctx.options().get("name", fs::path(path).stem().string());
    const std::string src = aov::display_name(img);
    std::string desc = ctx.options().get(
        "description", "lighting learned from " + fs::path(src).filename().string());
    const Style style =
        style_from_sh(sh, name, desc,
                      "learned by facerelight " + std::string(FACERELIGHT_VERSION_STRING) +
                          ": the SH lighting (facerelight:sh) estimated by --decompose from " +
                          src + ", converted from " + ws + " to Linear Rec.709");
    refuse_overwriting_inputs(path, ctx.session().input_paths());
    save_style(path, style);
    ctx.session().info("saved style " + name + " to " + path);
}

void run_sphere(CommandContext& ctx)
{
    const Style style = find_style(ctx.arg(0));
    add_input_paths(ctx.session(), style.path, style.scene);
    SphereOptions so;
    so.size = ctx.options().get_int("size", 256, 16, 8192);
    so.exposure = float(ctx.options().get_number("exposure", 0.0, -30.0, 30.0));
    so.rotate_deg = float(ctx.options().get_number("rotate", 0.0, -36000.0, 36000.0));
    so.exact = ctx.options().get_bool("exact", false);
    const ColorConfig& cfg = ctx.session().color();
    so.style_to_working = matrix_between(ctx.session(), kStyleSpace, cfg.working_space());
    RelightResult r;
    Image img = render_sphere(style.scene, so, &r);
    for (const auto& p : r.plan.passes) ctx.session().record_pass(p.name, p.milliseconds);
    img.set_color_space(cfg.working_space());
    img.set_source_path("sphere:" + style.name);
    ctx.push(std::move(img));
}

void run_styles(CommandContext& ctx)
{
    const StyleList list = list_styles();
    for (const auto& s : list.styles)
        std::printf("%-12s %s\n", s.name.c_str(), s.description.c_str());
    std::fflush(stdout);
    for (const auto& p : list.problems) ctx.session().warn(p);
}

void register_relight(CommandRegistry& reg)
{
    CommandSpec r;
    r.name = "relight";
    r.args = {"STYLE"};
    r.arg_files = {FileUse::Input};
    r.summary = "relight the person(s) of an AOV image with a named style or a style/scene file";
    r.help =
        "A whole-portrait file (AOV version 2, the default of --decompose) is relit over the\n"
        "person's matte.A — hair, ears, neck and shoulders too — and composited over the plate\n"
        "by it; a face-only file (version 1, :matte=face) over the face's mask.A eroded and\n"
        "blurred inward. Either way pixels outside the matte stay bit-identical. Styles: see\n"
        "--styles. Rig styles are rendered by the scene renderer (diffuse lights collapsed to\n"
        "SH where SH-9 carries them).\n"
        "Reads R,G,B, albedo, shading, N and mask.A of the face, and P when a light casts\n"
        "shadows or is a point light (--explain lists the passes: a \"shadow\" pass reads P);\n"
        "writes R,G,B, shading, facerelight:sh and facerelight:relitWith, keeps the rest.\n"
        "The AOV is checked first (unit N, albedo >= 0, P on the pixel grid; a resized proxy\n"
        "is rescaled), and display-referred R,G,B are refused: relight before --ociodisplay.";
    r.options = relight_options();
    r.examples = {"facerelight face.exr --relight rembrandt -o relit.exr",
                  "facerelight face.exr --relight:mode=ratio:strength=0.8 my.json -o relit.exr"};
    reg.add<&run_relight>(r);

    CommandSpec f = r;
    f.name = "relight-from";
    f.args = {"OTHER.exr"};
    f.arg_files = {FileUse::Input};
    f.summary = "relight with the lighting of another decomposition (shot matching)";
    f.help =
        "Uses facerelight:sh of OTHER.exr (its only layer read), converted into this image's\n"
        "working space. Reads and writes this image's layers as --relight does.";
    f.options.push_back({"from-face", "1", "which face of OTHER.exr gives the light", {}});
    f.examples = {"facerelight face.exr --relight-from other.exr -o matched.exr"};
    reg.add<&run_relight_from>(f);

    CommandSpec e = r;
    e.name = "relight-env";
    e.args = {"MAP"};
    e.arg_files = {FileUse::Input};
    e.summary = "relight with a lat-long HDR environment map (OpenEXR lat-long convention)";
    e.help =
        "The map (Linear Rec.709, any OIIO format) is projected to SH with solid-angle weights.\n"
        ":rotate turns the map about +y (up), as environment rotations do in lighting tools.\n"
        "Reads and writes the image's layers as --relight does.";
    for (auto& o : e.options)
        if (o.name == "rotate") o.help = "turn the map about +y (up), degrees";
    e.options.push_back({"intensity", "1", "scale of the map's light", {}});
    e.examples = {"facerelight face.exr --relight-env:rotate=90 studio.hdr -o lit.exr"};
    reg.add<&run_relight_env>(e);

    CommandSpec s = r;
    s.name = "scene";
    s.args = {"SCENE.json"};
    s.arg_files = {FileUse::Input};
    s.summary = "relight with a scene of lights; only the effects it asks for are computed";
    s.help =
        "Lights: sh, directional, point, env; effects per light: shadows, specular, wrap. The\n"
        "planner runs one SH pass for all plain diffuse lights and separate passes only for\n"
        "shadows, speculars and lights SH-9 cannot carry. Add --explain to print the passes.\n"
        "Reads and writes the image's layers as --relight does (P for shadows, point lights).";
    s.examples = {"facerelight --explain face.exr --scene key_and_rim.json -o lit.exr"};
    reg.add<&run_scene>(s);

    CommandSpec ss;
    ss.name = "savestyle";
    ss.args = {"FILE.json"};
    ss.output = false;  // writes a file and pushes nothing (the image it reads stays on the stack)
    ss.arg_files = {FileUse::Output};
    ss.summary = "save the top AOV image's SH lighting as a style (learn a style from a photo)";
    ss.help =
        "Reads facerelight:sh and facerelight:workingSpace only; the image stays on the stack.";
    ss.options = {{"name", "", "style name (default: the file name)", {}},
                  {"description", "", "one-line description", {}},
                  {"face", "1", "which face's lighting", {}}};
    ss.examples = {"facerelight ref.jpg --decompose --savestyle mystyle.json"};
    reg.add<&run_savestyle>(ss);

    CommandSpec sp;
    sp.name = "sphere";
    sp.args = {"STYLE"};
    sp.arg_files = {FileUse::Input};
    sp.inputs = 0;
    sp.summary = "push an image of a sphere lit by a style or scene (previews, contact sheets)";
    sp.options = {{"size", "256", "image width and height", {}},
                  {"exposure", "0", "stops", {}},
                  {"rotate", "0", "view-axis rotation, degrees", {}},
                  {"exact", "0", "exact per-light shading", {"0", "1"}}};
    sp.examples = {"facerelight --sphere rembrandt -o rembrandt_sphere.png"};
    reg.add<&run_sphere>(sp);

    CommandSpec st;
    st.name = "styles";
    st.inputs = 0;
    st.output = false;
    st.summary = "list the styles (name and description), one per line";
    reg.add<&run_styles>(st);
}

}  // namespace
}  // namespace facerelight

FACERELIGHT_PLUGIN("relight", "relight AOV images with styles, other shots, HDR maps and scenes",
                   facerelight::register_relight)
