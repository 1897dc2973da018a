#include <facerelight/error.h>
#include <facerelight/plugin.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>

namespace facerelight {

Options::Options(std::map<std::string, std::string> values, std::string command)
    : m_values(std::move(values)), m_command(std::move(command))
{
}

std::string Options::get(const std::string& key, const std::string& fallback) const
{
    auto it = m_values.find(key);
    return it == m_values.end() ? fallback : it->second;
}

namespace {

std::string where(const std::string& command, const std::string& key)
{
    return command.empty() ? ":" + key : "--" + command + ":" + key;
}

std::string format_number(double v)
{
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g", v);
    return buf;
}

}  // namespace

double Options::get_number(const std::string& key, double fallback, double lo, double hi) const
{
    auto it = m_values.find(key);
    if (it == m_values.end()) return fallback;
    const std::string& s = it->second;
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE || !std::isfinite(v))
        throw Error(where(m_command, key) + "=" + s + " is not a number");
    if (v < lo || v > hi)
        throw Error(where(m_command, key) + "=" + s + " is out of range [" + format_number(lo) +
                    ", " + format_number(hi) + "]");
    return v;
}

int Options::get_int(const std::string& key, int fallback, int lo, int hi) const
{
    auto it = m_values.find(key);
    if (it == m_values.end()) return fallback;
    const std::string& s = it->second;
    errno = 0;
    char* end = nullptr;
    const long v = std::strtol(s.c_str(), &end, 10);
    if (s.empty() || end != s.c_str() + s.size() || errno == ERANGE)
        throw Error(where(m_command, key) + "=" + s + " is not an integer");
    if (v < lo || v > hi)
        throw Error(where(m_command, key) + "=" + s + " is out of range [" + std::to_string(lo) +
                    ", " + std::to_string(hi) + "]");
    return int(v);
}

bool Options::get_bool(const std::string& key, bool fallback) const
{
    auto it = m_values.find(key);
    if (it == m_values.end()) return fallback;
    const std::string& s = it->second;
    if (s == "1" || s == "true" || s == "on" || s == "yes") return true;
    if (s == "0" || s == "false" || s == "off" || s == "no") return false;
    throw Error(where(m_command, key) + "=" + s + " is not a boolean (use 1 or 0)");
}

}  // namespace facerelight
