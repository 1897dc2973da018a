// Loading an OCIO config by facerelight's rule, and name resolution (see color.h).
#include "color/color_impl.h"

#include <facerelight/error.h>
#include <facerelight/paths.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <optional>

namespace fs = std::filesystem;

namespace facerelight {
namespace color_detail {

std::string first_line(const std::string& message)
{
    std::string s = message;
    if (auto nl = s.find('\n'); nl != std::string::npos) s.resize(nl);
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
    return s;
}

bool is_raw_config(const OCIO::Config& config)
{
    const int n = config.getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL);
    if (n == 0) return true;
    if (n > 1) return false;
    const char* name =
        config.getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ALL, 0);
    const auto cs = config.getColorSpace(name);
    return !cs || cs->isData();
}

}  // namespace color_detail

namespace {

using color_detail::first_line;

std::string lower(std::string s)
{
    std::transform(s.begin(), s.end(), s.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return s;
}

std::string join_some(const std::vector<std::string>& names, std::size_t max_items = 8)
{
    std::string out;
    for (std::size_t i = 0; i < names.size() && i < max_items; ++i) {
        if (i) out += ", ";
        out += names[i];
    }
    if (names.size() > max_items) out += ", …";
    return out;
}

// Checks a parsed config and completes the Impl; `where` names it in messages.
std::shared_ptr<ColorConfig::Impl> finish(OCIO::ConstConfigRcPtr config, const std::string& where,
                                          const std::string& path, ColorConfigSource source)
{
    try {
        config->validate();
    } catch (const OCIO::Exception& e) {
        throw Error(where + ": not a valid OCIO config: " + first_line(e.what()));
    }
    if (color_detail::is_raw_config(*config))
        throw Error(where + ": a raw OCIO config (no colour space to convert between)");
    const auto linear = config->getColorSpace(OCIO::ROLE_SCENE_LINEAR);
    if (!linear) throw Error(where + ": the OCIO config has no scene_linear role");
    auto impl = std::make_shared<ColorConfig::Impl>();
    impl->config = std::move(config);
    impl->path = path;
    impl->source = source;
    impl->working = linear->getName();
    return impl;
}

std::shared_ptr<ColorConfig::Impl> load_file(const std::string& path, ColorConfigSource source)
{
    std::error_code ec;
    if (!fs::exists(path, ec)) throw Error(path + ": no such OCIO config");
    if (fs::is_directory(path, ec)) throw Error(path + ": is a folder, not an OCIO config");
    OCIO::ConstConfigRcPtr config;
    try {
        config = OCIO::Config::CreateFromFile(path.c_str());
    } catch (const OCIO::Exception& e) {
        throw Error(path + ": cannot load OCIO config: " + first_line(e.what()));
    }
    return finish(std::move(config), path, path, source);
}

std::shared_ptr<ColorConfig::Impl> load_shipped()
{
    const std::string shipped = shipped_ocio_config();
    if (shipped.empty())
        throw Error(
            "no OCIO config: the shipped ocio/config.ocio was not found "
            "(set $OCIO or give --colorconfig FILE)");
    return load_file(shipped, ColorConfigSource::Shipped);
}

// $OCIO, or null with `warning` saying why it is not used.
std::shared_ptr<ColorConfig::Impl> load_env(std::string& warning)
{
    const char* env = std::getenv("OCIO");
    if (!env) return nullptr;
    const std::string value = env;
    if (value.empty()) {
        // OCIO would silently hand out its raw config here (and log that colour management is
        // disabled): do not ask it.
        warning = "$OCIO is empty (OCIO's raw config); using the shipped config";
        return nullptr;
    }
    try {
        OCIO::ConstConfigRcPtr config = OCIO::Config::CreateFromEnv();
        return finish(std::move(config), "$OCIO=" + value, value, ColorConfigSource::Environment);
    } catch (const OCIO::Exception& e) {
        warning = "$OCIO=" + value + ": " + first_line(e.what()) + "; using the shipped config";
    } catch (const Error& e) {
        warning = std::string(e.what()) + "; using the shipped config";
    }
    return nullptr;
}

const char* const kSrgbTextureNames[] = {"sRGB - Texture",
                                         "srgb_tx",
                                         "Utility - sRGB - Texture",
                                         "srgb_texture",
                                         "Input - Generic - sRGB - Texture",
                                         "sRGB Encoded Rec.709 (sRGB)"};

}  // namespace

ColorConfig::ColorConfig(std::shared_ptr<const Impl> impl) : m_impl(std::move(impl)) {}

ColorConfig ColorConfig::from_file(const std::string& path)
{
    return ColorConfig(load_file(path, ColorConfigSource::Explicit));
}

ColorConfig ColorConfig::load(const std::string& explicit_path)
{
    if (!explicit_path.empty()) return from_file(explicit_path);
    std::string warning;
    if (auto env = load_env(warning)) return ColorConfig(std::move(env));
    auto shipped = load_shipped();
    shipped->warning = warning;
    return ColorConfig(std::move(shipped));
}

const std::string& ColorConfig::path() const
{
    return m_impl->path;
}

ColorConfigSource ColorConfig::source() const
{
    return m_impl->source;
}

const std::string& ColorConfig::warning() const
{
    return m_impl->warning;
}

const std::string& ColorConfig::working_space() const
{
    return m_impl->working;
}

bool ColorConfig::has_space(const std::string& name) const
{
    return !name.empty() && m_impl->config->getColorSpace(name.c_str()) != nullptr;
}

std::string ColorConfig::canonical_name(const std::string& name) const
{
    if (!name.empty())
        if (const auto cs = m_impl->config->getColorSpace(name.c_str())) return cs->getName();
    throw Error("unknown colour space '" + name + "' in " +
                fs::path(m_impl->path).filename().string() +
                " (valid: " + join_some(color_spaces()) + ")");
}

std::vector<std::string> ColorConfig::color_spaces() const
{
    const auto& c = *m_impl->config;
    std::vector<std::string> out;
    const int n = c.getNumColorSpaces(OCIO::SEARCH_REFERENCE_SPACE_ALL, OCIO::COLORSPACE_ACTIVE);
    for (int i = 0; i < n; ++i)
        out.emplace_back(c.getColorSpaceNameByIndex(OCIO::SEARCH_REFERENCE_SPACE_ALL,
                                                    OCIO::COLORSPACE_ACTIVE, i));
    return out;
}

bool ColorConfig::is_data(const std::string& space) const
{
    const auto cs = m_impl->config->getColorSpace(canonical_name(space).c_str());
    return cs->isData();
}

bool ColorConfig::is_linear(const std::string& space) const
{
    const std::string name = canonical_name(space);
    if (is_data(name)) return false;
    return color_detail::is_matrix_only(
        m_impl->config->getProcessor(name.c_str(), m_impl->working.c_str()));
}

std::string ColorConfig::srgb_texture_space() const
{
    for (const char* n : kSrgbTextureNames)
        if (has_space(n)) return canonical_name(n);
    // A studio config may call it otherwise; its colour-picking space usually is sRGB.
    if (has_space(OCIO::ROLE_COLOR_PICKING)) {
        const std::string pick = canonical_name(OCIO::ROLE_COLOR_PICKING);
        if (lower(pick).find("srgb") != std::string::npos && !is_linear(pick)) return pick;
    }
    throw Error(fs::path(m_impl->path).filename().string() +
                ": the OCIO config has no sRGB texture space (sRGB - Texture); name the input's "
                "space with -i:colorspace=");
}

std::vector<std::string> ColorConfig::displays() const
{
    const auto& c = *m_impl->config;
    std::vector<std::string> out;
    const std::string def = c.getDefaultDisplay();
    if (!def.empty()) out.push_back(def);
    for (int i = 0; i < c.getNumDisplays(); ++i) {
        const std::string d = c.getDisplay(i);
        if (d != def) out.push_back(d);
    }
    return out;
}

std::vector<std::string> ColorConfig::views(const std::string& display) const
{
    const auto& c = *m_impl->config;
    std::string found;
    for (const auto& d : displays())
        if (lower(d) == lower(display)) found = d;
    if (found.empty())
        throw Error("unknown display '" + display + "' in " +
                    fs::path(m_impl->path).filename().string() +
                    " (valid: " + join_some(displays()) + ")");
    std::vector<std::string> out;
    const std::string def = c.getDefaultView(found.c_str());
    if (!def.empty()) out.push_back(def);
    for (int i = 0; i < c.getNumViews(found.c_str()); ++i) {
        const std::string v = c.getView(found.c_str(), i);
        if (v != def) out.push_back(v);
    }
    return out;
}

std::string ColorConfig::default_display() const
{
    const auto d = displays();
    if (d.empty())
        throw Error(fs::path(m_impl->path).filename().string() +
                    ": the OCIO config has no display");
    return d.front();
}

std::string ColorConfig::default_view(const std::string& display) const
{
    const auto v = views(display.empty() ? default_display() : display);
    if (v.empty())
        throw Error(fs::path(m_impl->path).filename().string() + ": display '" + display +
                    "' has no view");
    return v.front();
}


}  // namespace facerelight
