// The Extended Yale B relighting protocol (yale_protocol.h).
#include "yale_protocol.h"
#include "si_rmse.h"

#include <facerelight/albedo.h>
#include <facerelight/error.h>
#include <facerelight/image_io.h>
#include <facerelight/photometric_stereo.h>
#include <facerelight/sh.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

namespace facerelight::yale {

std::string default_data_dir()
{
#ifdef FACERELIGHT_SOURCE_DIR
    return std::string(FACERELIGHT_SOURCE_DIR) + "/../shared/data/multilight";
#else
    return "../shared/data/multilight";
#endif
}

std::vector<float> albedo_on_ps_normals(const Subject& s, const AlbedoOptions& options)
{
    std::vector<float> albedo(s.count());
    AlbedoOutputs dst;
    dst.albedo[0] = albedo.data();
    AlbedoInputs in;
    for (int c = 0; c < 3; ++c) in.rgb[c] = s.source_image();
    in.normal[0] = s.nx.data();
    in.normal[1] = s.ny.data();
    in.normal[2] = s.nz.data();
    in.mask = s.mask.data();
    in.count = s.count();
    in.width = s.width;
    in.height = s.height;
    estimate_albedo(dst, in, options);
    return albedo;
}

std::vector<Light> read_lights(const std::string& csv_path)
{
    std::ifstream in(csv_path);
    if (!in) throw Error("cannot read " + csv_path);
    std::string line;
    std::getline(in, line);  // header
    std::vector<Light> out;
    while (std::getline(in, line)) {
        if (line.empty()) continue;
        std::vector<std::string> f;
        std::stringstream ss(line);
        std::string cell;
        while (std::getline(ss, cell, ',')) f.push_back(cell);
        if (f.size() < 8) throw Error(csv_path + ": malformed line '" + line + "'");
        Light l;
        l.tag = f[0];
        l.direction = Eigen::Vector3f(std::stof(f[3]), std::stof(f[4]), std::stof(f[5]));
        l.subset = std::stoi(f[7]);
        out.push_back(l);
    }
    return out;
}

Subject load_subject(const std::string& dir, const std::string& name,
                     const std::vector<Light>& lights, int max_subset)
{
    Subject s;
    s.name = name;
    for (const Light& l : lights) {
        if (l.subset > max_subset) continue;
        const Image im = read_image(dir + "/" + name + "/" + name + "_P00" + l.tag + ".pgm");
        if (im.channels().empty()) throw Error(name + " " + l.tag + ": no channels");
        if (s.images.empty()) {
            s.width = im.width();
            s.height = im.height();
        } else if (im.width() != s.width || im.height() != s.height) {
            throw Error(name + " " + l.tag + ": size differs from the other images");
        }
        const float* px = im.channels()[0].data();
        s.images.emplace_back(px, px + im.pixel_count());
        if (l.tag == "A+000E+00") s.source = int(s.lights.size());
        s.lights.push_back(l);
    }
    if (s.source < 0) throw Error(name + ": no A+000E+00 image");

    const std::size_t n = s.count();
    s.nx.assign(n, 0.0f);
    s.ny.assign(n, 0.0f);
    s.nz.assign(n, 0.0f);
    s.ps_albedo.assign(n, 0.0f);
    s.ps_valid.assign(n, 0.0f);
    std::vector<const float*> ims;
    std::vector<Eigen::Vector3f> dirs;
    for (std::size_t k = 0; k < s.images.size(); ++k) {
        ims.push_back(s.images[k].data());
        dirs.push_back(s.lights[k].direction);
    }
    PhotometricStereoOutputs out;
    out.normal[0] = s.nx.data();
    out.normal[1] = s.ny.data();
    out.normal[2] = s.nz.data();
    out.albedo = s.ps_albedo.data();
    out.valid = s.ps_valid.data();
    photometric_stereo(out, ims, dirs, n);
    s.mask.assign(n, 0.0f);
    const float* src = s.source_image();
    for (std::size_t i = 0; i < n; ++i)
        if (s.ps_valid[i] > 0.5f && src[i] > 0.05f) {
            s.mask[i] = 1.0f;
            ++s.mask_pixels;
        }
    return s;
}

double si_rmse(const std::vector<double>& a, const std::vector<double>& b)
{
    return bench::si_rmse(a, b);
}

namespace {

template <class Relit>
double mean_over_targets(const Subject& s, Relit relit)
{
    double sum = 0;
    int targets = 0;
    const std::size_t n = s.count();
    for (std::size_t k = 0; k < s.lights.size(); ++k) {
        if (int(k) == s.source) continue;
        std::vector<double> a, b;
        for (std::size_t i = 0; i < n; ++i) {
            if (s.mask[i] < 0.5f) continue;
            a.push_back(relit(k, i));
            b.push_back(s.images[k][i]);
        }
        sum += si_rmse(a, b);
        ++targets;
    }
    return targets ? sum / targets : 0.0;
}

double sh9_shading(const ShLight& light, const Subject& s, std::size_t i)
{
    return light.shade(0, s.nx[i], s.ny[i], s.nz[i]);
}

}  // namespace

RelightError relight_error(const Subject& s, const float* albedo)
{
    std::vector<ShLight> sh;
    for (const Light& l : s.lights) sh.push_back(sh_directional(l.direction));
    RelightError e;
    e.sh9 = mean_over_targets(
        s, [&](std::size_t k, std::size_t i) { return albedo[i] * sh9_shading(sh[k], s, i); });
    e.exact = mean_over_targets(s, [&](std::size_t k, std::size_t i) {
        const Eigen::Vector3f& l = s.lights[k].direction;
        const double c = s.nx[i] * l.x() + s.ny[i] * l.y() + s.nz[i] * l.z();
        return albedo[i] * std::max(0.0, c);
    });
    return e;
}

double identity_error(const Subject& s)
{
    const float* src = s.source_image();
    return mean_over_targets(s, [&](std::size_t, std::size_t i) { return double(src[i]); });
}

double ratio_error(const Subject& s, const float* source_shading)
{
    std::vector<ShLight> sh;
    for (const Light& l : s.lights) sh.push_back(sh_directional(l.direction));
    const float* src = s.source_image();
    return mean_over_targets(s, [&](std::size_t k, std::size_t i) {
        return double(src[i]) * sh9_shading(sh[k], s, i) / double(source_shading[i]);
    });
}

}  // namespace facerelight::yale
