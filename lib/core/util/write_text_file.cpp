// Atomic text-file writes (styles, .pts files, JSON): temporary name + rename, nothing left on
// failure.
#include <facerelight/error.h>
#include <facerelight/paths.h>

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace facerelight {

namespace fs = std::filesystem;

void write_text_file(const std::string& path, const std::string& text)
{
    const fs::path dest(path);
    const fs::path dir = dest.has_parent_path() ? dest.parent_path() : fs::path(".");
    const fs::path tmp =
        dir / ("." + dest.filename().string() + ".tmp" + std::to_string(::getpid()));
    {
        std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
        if (!out) throw Error("cannot write " + path + ": " + std::strerror(errno));
        out << text;
        out.close();
        if (!out) {
            std::error_code rm;
            fs::remove(tmp, rm);
            throw Error("cannot write " + path + ": write error");
        }
    }
    std::error_code ec;
    fs::rename(tmp, dest, ec);
    if (ec) {
        std::error_code rm;
        fs::remove(tmp, rm);
        throw Error("cannot write " + path + ": " + ec.message());
    }
}

}  // namespace facerelight
