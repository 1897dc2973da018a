// Replays files through a libFuzzer harness without libFuzzer: each argument is a file or a
// folder of files, each file is one input to LLVMFuzzerTestOneInput. Built with the normal
// compiler into the ctest suite, so every input a fuzzer once crashed on (tests/fuzz/regressions)
// is run again by every build, and under ASan + UBSan by scripts/sanitize.sh. A regression shows
// as a sanitizer report, an uncaught exception (std::terminate), a ctest timeout, or a peak
// resident size above libFuzzer's default limit (-rss_limit_mb=2048), checked after each input,
// so that an input that once made a reader ask for gigabytes fails here too.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <sys/resource.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace fs = std::filesystem;

namespace {

constexpr long kRssLimitMb = 2048;  // libFuzzer's default -rss_limit_mb

long peak_rss_mb()
{
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u.ru_maxrss / 1024;  // Linux: KiB
}

}  // namespace

int main(int argc, char** argv)
{
    std::vector<fs::path> files;
    for (int i = 1; i < argc; ++i) {
        const fs::path arg(argv[i]);
        if (fs::is_directory(arg)) {
            for (const auto& entry : fs::directory_iterator(arg))
                if (entry.is_regular_file()) files.push_back(entry.path());
        } else if (fs::is_regular_file(arg)) {
            files.push_back(arg);
        } else {
            std::fprintf(stderr, "replay: no such file or folder: %s\n", argv[i]);
            return 2;
        }
    }
    if (files.empty()) {
        std::fprintf(stderr, "replay: no inputs\n");
        return 2;
    }
    std::sort(files.begin(), files.end());
    for (const fs::path& file : files) {
        std::ifstream in(file, std::ios::binary);
        const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                      std::istreambuf_iterator<char>());
        std::printf("replay: %s (%zu bytes)\n", file.string().c_str(), bytes.size());
        std::fflush(stdout);
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
        if (const long mb = peak_rss_mb(); mb > kRssLimitMb) {
            std::fprintf(stderr, "replay: %s: peak resident size %ld MB > %ld MB\n",
                         file.string().c_str(), mb, kRssLimitMb);
            return 1;
        }
    }
    std::printf("replay: %zu inputs, no crash\n", files.size());
    return 0;
}
