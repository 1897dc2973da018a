#include "test_data.h"

#include <cstdlib>
#include <filesystem>

namespace fs = std::filesystem;

namespace facerelight::test {

std::string shared_dir()
{
    const fs::path p = fs::path(FACERELIGHT_SOURCE_DIR).parent_path() / "shared";
    std::error_code ec;
    return fs::is_directory(p, ec) ? fs::canonical(p, ec).string() : std::string();
}

std::string shared_path(const std::string& relative)
{
    const std::string dir = shared_dir();
    if (dir.empty()) return {};
    const fs::path p = fs::path(dir) / relative;
    std::error_code ec;
    return fs::exists(p, ec) ? p.string() : std::string();
}

std::string scratch_dir()
{
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "misc";
    for (char& c : name)
        if (c == '/') c = '_';
    const fs::path p = fs::path(FACERELIGHT_TEST_TMP) / name;
    std::error_code ec;
    fs::remove_all(p, ec);
    fs::create_directories(p);
    return p.string();
}

bool shared_required()
{
    const char* v = std::getenv("FACERELIGHT_REQUIRE_SHARED");
    return v && std::string(v) == "1";
}

}  // namespace facerelight::test
