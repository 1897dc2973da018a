// libFuzzer harness for the style/scene JSON reader (lighting.h): parse_scene and parse_style on
// the same text. Env lights are checked but their maps are not loaded (no file access).
#include <facerelight/error.h>
#include <facerelight/lighting.h>

#include <cstddef>
#include <cstdint>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string text(reinterpret_cast<const char*>(data), size);
    facerelight::ParseOptions options;
    options.load_env = false;
    try {
        facerelight::parse_scene(text, "fuzz.json", "/nonexistent", options);
    } catch (const facerelight::Error&) {
    }
    try {
        facerelight::parse_style(text, "fuzz.json", "/nonexistent", options);
    } catch (const facerelight::Error&) {
    }
    return 0;
}
