#include "model/json_file.h"

#include <facerelight/error.h>

#include <algorithm>
#include <fstream>

namespace facerelight {

nlohmann::json read_json_file(const std::string& path)
{
    std::ifstream in(path, std::ios::binary);
    if (!in) throw Error(path + ": cannot open file");
    try {
        return nlohmann::json::parse(in);
    } catch (const nlohmann::json::exception& e) {
        throw Error(path + ": invalid JSON: " + e.what());
    }
}

int json_int(const nlohmann::json& j, long lo, long hi, const std::string& path,
             const std::string& where)
{
    if (!j.is_number_integer()) throw Error(path + ": " + where + " is not an integer");
    const long long v =
        j.is_number_unsigned()
            ? (long long)(std::min<unsigned long long>(j.get<unsigned long long>(), 1ull << 62))
            : j.get<long long>();
    if (v < lo || v >= hi)
        throw Error(path + ": " + where + " = " + std::to_string(v) + " is outside [" +
                    std::to_string(lo) + ", " + std::to_string(hi) + ")");
    return int(v);
}

}  // namespace facerelight
