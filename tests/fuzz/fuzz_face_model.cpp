// libFuzzer harness for the face-model readers (face_model.h). The first byte picks the reader,
// the rest is the file. Every reader must either return or throw facerelight::Error: any other
// exception (std::bad_alloc from an unchecked count, std::out_of_range, …) escapes and libFuzzer
// reports it, as it does memory errors (ASan) and undefined behaviour (UBSan).
#include "fuzz_input_file.h"

#include <facerelight/error.h>
#include <facerelight/face_model.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
    if (size < 1) return 0;
    const int which = data[0] % 5;
    static const char* const ext[5] = {".bin", ".bin", ".txt", ".json", ".json"};
    const std::string path = facerelight::fuzz::write_input(data + 1, size - 1, ext[which]);
    try {
        switch (which) {
            case 0:
                facerelight::read_morphable_model(path);
                break;
            case 1:
                facerelight::read_blendshapes(path);
                break;
            case 2:
                facerelight::read_landmark_mapping(path);
                break;
            case 3:
                facerelight::read_edge_topology(path);
                break;
            default:
                facerelight::read_model_contour(path);
                break;
        }
    } catch (const facerelight::Error&) {
    }
    return 0;
}
