// Example plugin: --exposure STOPS scales the light of an AOV image by 2^STOPS, consistently:
// the beauty R,G,B, the shading layers and the SH coefficients (albedo is unchanged, so
// albedo × shading still reproduces the image). On a plain image it scales R,G,B.
#include <facerelight/facerelight.h>

#include <cmath>
#include <cstdlib>

namespace {

using namespace facerelight;

void scale_channel(Image& img, const std::string& name, float k)
{
    if (Channel* c = img.find(name)) {
        float* p = c->mutable_data();
        for (std::size_t i = 0; i < c->size(); ++i) p[i] *= k;
    }
}

void run_exposure(CommandContext& ctx)
{
    const std::string& arg = ctx.arg(0);
    char* end = nullptr;
    const double stops = std::strtod(arg.c_str(), &end);
    if (arg.empty() || *end || !std::isfinite(stops) || std::fabs(stops) > 30)
        throw Error("--exposure " + arg + ": expected a number of stops in [-30, 30]");
    auto img = std::make_shared<Image>(*ctx.pop());
    const float k = float(std::exp2(stops));
    for (const char* c : {"R", "G", "B"}) scale_channel(*img, c, k);
    const int faces = aov::face_count(*img);
    for (int f = 1; f <= faces; ++f) {
        for (const char* c : {"R", "G", "B"}) scale_channel(*img, aov::channel(f, "shading", c), k);
        if (img->metadata().contains(aov::attribute(f, "sh")))
            aov::set_sh(*img, f, aov::get_sh(*img, f) * k);
    }
    ctx.push(img);
}

void register_exposure(CommandRegistry& reg)
{
    CommandSpec s;
    s.name = "exposure";
    s.args = {"STOPS"};
    s.summary = "scale the light of the top image by 2^STOPS (beauty, shading and SH)";
    s.examples = {"facerelight face.exr --exposure -1 -o darker.exr"};
    reg.add<&run_exposure>(std::move(s));
}

}  // namespace

FACERELIGHT_PLUGIN("exposure", "example plugin built out of tree", register_exposure)
