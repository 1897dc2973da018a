#include "frames.h"

#include <facerelight/error.h>

#include <cctype>
#include <cstdio>
#include <cstdlib>

namespace facerelight::host {
namespace {

// Parses an integer at s[i..], allowing a leading '-'. Advances i.
bool parse_int(const std::string& s, std::size_t& i, int& out)
{
    std::size_t j = i;
    if (j < s.size() && (s[j] == '-' || s[j] == '+')) ++j;
    const std::size_t digits = j;
    while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
    if (j == digits || j - digits > 9) return false;
    out = std::atoi(s.substr(i, j - i).c_str());
    i = j;
    return true;
}

std::string padded(int frame, int width)
{
    char buf[64];
    std::snprintf(buf, sizeof buf, "%0*d", width, frame);
    return buf;
}

}  // namespace

std::vector<int> parse_frame_range(const std::string& spec)
{
    std::vector<int> frames;
    const auto bad = [&](const std::string& why) {
        return Error("--frames " + spec + ": " + why + " (expected e.g. 1-100, 1-100x2 or 1,5,9)");
    };
    if (spec.empty()) throw bad("empty range");
    std::size_t start = 0;
    while (start <= spec.size()) {
        std::size_t end = spec.find(',', start);
        if (end == std::string::npos) end = spec.size();
        const std::string item = spec.substr(start, end - start);
        std::size_t i = 0;
        int first = 0, last = 0, step = 1;
        if (!parse_int(item, i, first)) throw bad("'" + item + "' is not a frame or range");
        last = first;
        if (i < item.size() && item[i] == '-') {
            ++i;
            if (!parse_int(item, i, last)) throw bad("'" + item + "' has no end frame");
            if (i < item.size() && (item[i] == 'x' || item[i] == 'X')) {
                ++i;
                if (!parse_int(item, i, step) || step <= 0) throw bad("bad step in '" + item + "'");
            }
        }
        if (i != item.size()) throw bad("unexpected text in '" + item + "'");
        if (last < first) throw bad("range '" + item + "' ends before it starts");
        if ((long long)(last - first) / step > 10000000) throw bad("too many frames");
        for (long long f = first; f <= last; f += step) frames.push_back(int(f));
        start = end + 1;
    }
    return frames;
}

bool has_frame_pattern(const std::string& s)
{
    if (s.find('#') != std::string::npos || s.find('@') != std::string::npos) return true;
    for (std::size_t i = 0; i + 1 < s.size(); ++i) {
        if (s[i] != '%') continue;
        std::size_t j = i + 1;
        while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
        if (j < s.size() && s[j] == 'd') return true;
    }
    return false;
}

std::string substitute_frame(const std::string& s, int frame)
{
    std::string out;
    for (std::size_t i = 0; i < s.size();) {
        const char c = s[i];
        if (c == '#' || c == '@') {
            std::size_t j = i;
            while (j < s.size() && s[j] == c) ++j;
            const int width = int(j - i) * (c == '#' ? 4 : 1);
            out += padded(frame, width);
            i = j;
            continue;
        }
        if (c == '%') {
            std::size_t j = i + 1;
            while (j < s.size() && std::isdigit(static_cast<unsigned char>(s[j]))) ++j;
            if (j < s.size() && s[j] == 'd') {
                const std::string w = s.substr(i + 1, j - i - 1);
                out += padded(frame, w.empty() ? 0 : std::atoi(w.c_str()));
                i = j + 1;
                continue;
            }
        }
        out += c;
        ++i;
    }
    return out;
}

}  // namespace facerelight::host
