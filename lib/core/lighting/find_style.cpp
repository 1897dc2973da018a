// The style library: lookup by name or path, and the listing behind `--styles`.
#include <facerelight/error.h>
#include <facerelight/lighting.h>
#include <facerelight/paths.h>

#include <algorithm>
#include <filesystem>
#include <map>

namespace fs = std::filesystem;

namespace facerelight {
namespace {

bool looks_like_path(const std::string& s)
{
    std::error_code ec;
    if (fs::is_regular_file(s, ec)) return true;
    return s.find('/') != std::string::npos ||
           (s.size() > 5 && s.compare(s.size() - 5, 5, ".json") == 0);
}

// The *.json files of one folder, sorted by file name (directory order is not deterministic).
std::vector<fs::path> json_files(const std::string& dir)
{
    std::vector<fs::path> out;
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        const fs::path& p = it->path();
        std::error_code fec;
        if (p.extension() == ".json" && fs::is_regular_file(p, fec)) out.push_back(p);
    }
    std::sort(out.begin(), out.end());
    return out;
}

std::string known_names()
{
    std::string list;
    for (const StyleInfo& s : list_styles().styles) list += (list.empty() ? "" : ", ") + s.name;
    return list.empty() ? std::string("none") : list;
}

}  // namespace

Style find_style(const std::string& name_or_path, const ParseOptions& options)
{
    if (name_or_path.empty()) throw Error("empty style name");
    if (looks_like_path(name_or_path)) return load_style(name_or_path, options);
    const std::vector<std::string> dirs = style_search_dirs();
    for (const std::string& dir : dirs) {
        const fs::path p = fs::path(dir) / (name_or_path + ".json");
        std::error_code ec;
        if (fs::is_regular_file(p, ec)) return load_style(p.string(), options);
    }
    // A file named otherwise whose "name" matches (e.g. a style saved as my_portrait_v2.json).
    ParseOptions quick;
    quick.load_env = false;
    for (const std::string& dir : dirs)
        for (const fs::path& p : json_files(dir)) {
            try {
                if (load_style(p.string(), quick).name == name_or_path)
                    return load_style(p.string(), options);
            } catch (const Error&) {
                // A broken file elsewhere in the library does not hide the one asked for;
                // list_styles() reports it.
            }
        }
    std::string searched;
    for (const std::string& d : dirs) searched += (searched.empty() ? "" : ":") + d;
    throw Error("unknown style '" + name_or_path + "' (known: " + known_names() + "; searched " +
                (searched.empty() ? std::string("no style folder") : searched) +
                ", set FACERELIGHT_STYLE_PATH to add folders)");
}

StyleList list_styles()
{
    StyleList out;
    std::map<std::string, StyleInfo> by_name;
    ParseOptions quick;
    quick.load_env = false;
    for (const std::string& dir : style_search_dirs())
        for (const fs::path& p : json_files(dir)) {
            try {
                const Style s = load_style(p.string(), quick);
                by_name.emplace(s.name, StyleInfo{s.name, s.description, p.string()});
            } catch (const Error& e) {
                out.problems.push_back(e.what());
            }
        }
    for (auto& kv : by_name) out.styles.push_back(kv.second);
    return out;
}

}  // namespace facerelight
