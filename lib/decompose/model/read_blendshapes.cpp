// Reader of eos blendshape files: a plain cereal vector<Blendshape>, no version field
// (docs/sfm_format.md §2).
#include <facerelight/face_model.h>

#include "model/binary_reader.h"

namespace facerelight {

Blendshapes read_blendshapes(const std::string& path)
{
    BinaryReader in(path);
    Blendshapes b;
    read_blendshape_list(in, b.names, b.deformations, -1);
    in.expect_end("the blendshapes");
    return b;
}

}  // namespace facerelight
