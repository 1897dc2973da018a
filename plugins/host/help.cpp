#include "help.h"

#include <facerelight/version.h>

#include <sstream>

namespace facerelight::host {
namespace {

std::string usage_of(const CommandSpec& s)
{
    std::string u = "--" + s.name;
    if (!s.options.empty()) u += "[:opt=value...]";
    for (const auto& a : s.args) u += " " + a;
    return u;
}

void indent(std::ostringstream& out, const std::string& text, const std::string& pad)
{
    std::istringstream in(text);
    std::string line;
    while (std::getline(in, line)) out << pad << line << "\n";
}

}  // namespace

std::string command_help(const RegisteredCommand& c)
{
    std::ostringstream out;
    const CommandSpec& s = c.spec;
    out << "  " << usage_of(s) << "\n";
    out << "      " << s.summary << "\n";
    if (!s.help.empty()) indent(out, s.help, "      ");
    for (const auto& o : s.options) {
        std::string head = "      :" + o.name + "=";
        if (!o.choices.empty()) {
            std::string ch;
            for (const auto& v : o.choices) ch += (ch.empty() ? "" : "|") + v;
            head += ch;
        } else {
            head += "V";
        }
        out << head;
        if (head.size() < 34)
            out << std::string(34 - head.size(), ' ');
        else
            out << "\n" << std::string(34, ' ');
        out << o.help;
        if (!o.default_value.empty()) out << " (default " << o.default_value << ")";
        out << "\n";
    }
    for (const auto& e : s.examples) out << "      e.g. " << e << "\n";
    return out.str();
}

std::string help_text(const CommandRegistry& registry, const PluginLoader& plugins)
{
    std::ostringstream out;
    out << "facerelight " << FACERELIGHT_VERSION_STRING
        << " - relight faces in photographs and plates\n\n"
           "usage: facerelight [global options] ARG ...\n\n"
           "Arguments are evaluated left to right on an image stack, like oiiotool: a file name\n"
           "reads an image and pushes it; a command pops its input image(s) and pushes its\n"
           "result; -o FILE writes the top image (and leaves it on the stack). Options attach\n"
           "to a command with colons, never to a file name: --relight:mode=ratio:strength=0.8 "
           "loop\n\n"
           "Examples:\n"
           "  facerelight portrait.jpg --decompose -o face.exr\n"
           "  facerelight face.exr --relight rembrandt -o relit.exr\n"
           "  facerelight face.exr --relight butterfly --ociodisplay \"sRGB - Display\" "
           "\"Un-tone-mapped\" -o relit.png\n"
           "  facerelight --frames 1-100 plate.#.exr --decompose -o aov.#.exr\n\n"
           "Input and output:\n"
           "  FILE                         read an image (any OIIO format); 8/16-bit files are\n"
           "                               sRGB - Texture, float files scene-linear, unless the\n"
           "                               file says otherwise\n"
           "  -i[:colorspace=NAME] FILE    read FILE, stating the colour space of its pixels\n"
           "  -o[:compression=C][:bits=N] FILE\n"
           "                               write the top image; .exr keeps every layer in the\n"
           "                               working space, 8/16-bit files get the display view\n\n"
           "Global options:\n"
           "  --help [COMMAND]             this text, or one command's help\n"
           "  --version                    print the version\n"
           "  --plugins                    list plugins and their commands\n"
           "  --threads N                  worker threads (0 = all cores; default 0)\n"
           "  -v / -q                      verbose / quiet\n"
           "  --explain                    after the run, print one line per render pass, then\n"
           "                               where each light went and why (its SH-9 error)\n"
           "  --colorconfig FILE           OCIO config (default: $OCIO, else the shipped one)\n"
           "  --no-autocc                  keep input pixels as they are (no colour conversion)\n"
           "  --max-pixels N               refuse input images of more than N pixels (width x\n"
           "                               height), checked on the header before any pixel is\n"
           "                               read (default 134217728 = 2^27, e.g. 16384 x 8192:\n"
           "                               what 24 GiB can decompose, docs/memory.md)\n"
           "  --max-samples N              refuse input images of more than N samples (pixels x\n"
           "                               channels; default 2147483648 = 2^31, 8 GiB as float)\n"
           "  --model-dir DIR              Surrey Face Model folder (default: "
           "$FACERELIGHT_MODEL_DIR, ...)\n"
           "  --landmark-model FILE        dlib 68-point model (default: "
           "$FACERELIGHT_LANDMARK_MODEL,\n"
           "                               /usr/share/dlib/shape_predictor_68_face_landmarks.dat)\n"
           "  --frames RANGE               run once per frame: 1-100, 1-100x2, 1,5,9, 10-1,\n"
           "                               1-10y3 (as oiiotool); in names # = 4 digits, @ = 1,\n"
           "                               %04d printf style; without --frames an input\n"
           "                               plate.#.exr runs over the files that exist\n"
           "  --skip-existing              with --frames: skip frames whose outputs exist\n"
           "  --skip-bad-frames            with --frames: go on past a failing frame (exit 1 at "
           "end)\n"
           "  --parallel-frames N          with --frames: process N frames at once\n"
           "  --preroll N                  with --frames: evaluate (without writing) the N frames\n"
           "                               before each frame that this run has not evaluated,\n"
           "                               for temporal options (--decompose:smooth=)\n"
           "  --farm[:chunk=N][:partition=P][:wait=0|1][:time=T][:cpus=C] slurm\n"
           "                               (first) run the rest as a Slurm array job\n\n"
           "Plugins are loaded from $FACERELIGHT_PLUGIN_PATH and the install folder when a\n"
           "command needs them: they are code that runs with your rights, so only put plugins\n"
           "you trust on that path.\n\n";
    out << "Commands:\n";
    if (registry.commands().empty()) out << "  (no plugins found; see --plugins)\n";
    for (const auto& c : registry.commands()) out << command_help(c) << "\n";
    if (!plugins.refused().empty()) {
        out << "Plugins that could not be loaded:\n";
        for (const auto& r : plugins.refused()) out << "  " << r.path << ": " << r.reason << "\n";
    }
    return out.str();
}

std::string plugins_text(const CommandRegistry& registry, const PluginLoader& plugins)
{
    std::ostringstream out;
    for (const auto& p : plugins.loaded()) {
        out << p.name << " " << p.version << "  " << p.path << "\n    " << p.summary
            << "\n    commands:";
        for (const auto& c : registry.commands())
            if (c.plugin == p.name) out << " --" << c.spec.name;
        out << "\n";
    }
    for (const auto& r : plugins.refused()) out << "refused " << r.path << ": " << r.reason << "\n";
    if (plugins.loaded().empty() && plugins.refused().empty())
        out << "no plugins found (searched $FACERELIGHT_PLUGIN_PATH and the install folder)\n";
    return out.str();
}

}  // namespace facerelight::host
