// Uses the public API of both libraries: SH lighting from core, the face-model loader from
// decompose. Prints the shading of a key light at a few normals, and (given an AOV file) its SH.
//
//   consumer [AOV.exr]
#include <facerelight/facerelight.h>

#include <cstdio>

int main(int argc, char** argv)
{
    using namespace facerelight;
    try {
        const ShLight key = sh_directional(direction_from_azimuth_elevation(45.0f, 40.0f));
        std::printf("facerelight %s: Rembrandt-like key light, shading of channel R at\n",
                    version_string());
        const float normals[3][3] = {{0, 0, 1}, {0.7071f, 0, 0.7071f}, {-0.7071f, 0, 0.7071f}};
        for (const auto& n : normals)
            std::printf("  n = (%+.3f, %+.3f, %+.3f): %.4f\n", n[0], n[1], n[2],
                        key.shade(0, n[0], n[1], n[2]));
        if (argc > 1) {
            const Image aov = read_image(argv[1]);
            const ShLight sh = aov::get_sh(aov, 1);
            std::printf("%s: SH R0..R2 = %.4f %.4f %.4f\n", argv[1], sh.at(0, 0), sh.at(0, 1),
                        sh.at(0, 2));
        }
        return 0;
    } catch (const Error& e) {
        std::fprintf(stderr, "consumer: error: %s\n", e.what());
        return 1;
    }
}
