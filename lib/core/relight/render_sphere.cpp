// Preview of a lighting on a sphere: the relight renderer on a synthetic AOV (relight.h).
#include <facerelight/error.h>
#include <facerelight/relight.h>

namespace facerelight {

Image render_sphere(const Scene& scene, const SphereOptions& options, RelightResult* result)
{
    if (options.size < 8 || options.size > 8192)
        throw Error("render_sphere: size must be 8..8192 px, got " + std::to_string(options.size));
    SyntheticAovOptions aov;
    aov.width = aov.height = options.size;
    aov.shape = SyntheticShape::Sphere;
    aov.size_px = 0.45f * float(options.size);
    aov.albedo = Eigen::Vector3f::Constant(options.albedo);
    aov.background = 0.0f;
    const Image sphere = make_synthetic_aov(aov);
    RelightOptions ro;
    ro.mode = RelightMode::Albedo;
    ro.strength = 1.0f;
    ro.feather_px = 0.0f;
    ro.exposure = options.exposure;
    ro.rotate_deg = options.rotate_deg;
    ro.exact = options.exact;
    ro.style_to_working = options.style_to_working;
    Image out;
    RelightResult r = relight(out, sphere, scene, ro);
    if (result) *result = std::move(r);
    return out;
}

}  // namespace facerelight
