// libFuzzer harness for the .pts landmark reader (landmarks.h), in both coordinate bases.
#include "fuzz_input_file.h"

#include <facerelight/error.h>
#include <facerelight/landmarks.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    const std::string path = facerelight::fuzz::write_input(data, size, ".pts");
    for (int base : {1, 0}) {
        try {
            facerelight::read_pts(path, base);
        } catch (const facerelight::Error&) {
        }
    }
    return 0;
}
