// The readers take a path: each fuzz input is written to one file per process (in /dev/shm when
// it exists, so no disk is touched) whose extension picks the reader's format.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

namespace facerelight::fuzz {

inline std::string write_input(const std::uint8_t* data, std::size_t size, const char* ext)
{
    const char* dir = access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
    const std::string path =
        std::string(dir) + "/facerelight-fuzz-" + std::to_string(getpid()) + ext;
    std::FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    return path;
}

}  // namespace facerelight::fuzz
