// The flat shape predictor's cache file (predictor_cache.h). Layout, native byte order:
//   CacheHeader, then the payload: initial_shape, cascade_trees, cascade_features, anchor,
//   delta, tree_splits, tree_leaves, split_feature, split_threshold, leaf_values — each an array
//   of 4-byte numbers, in that order.
#include "predictor_cache.h"

#include <facerelight/error.h>
#include <facerelight/image.h>
#include <facerelight/parallel.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace fs = std::filesystem;

namespace facerelight::landmarks_detail {
namespace {

constexpr char kMagic[8] = {'F', 'R', 'S', 'P', 'C', 'A', 'C', '1'};
constexpr char kBlobMagic[8] = {'F', 'R', 'B', 'L', 'O', 'B', '0', '1'};
constexpr std::uint32_t kByteOrder = 0x01020304u;
constexpr std::size_t kSample = 64 * 1024;

struct CacheHeader {
    char magic[8];
    std::uint32_t byte_order;
    std::uint32_t parts;
    std::uint64_t source_size;
    std::int64_t source_mtime_ns;
    std::uint64_t source_sample_hash;
    std::uint64_t payload_bytes;
    std::uint64_t payload_hash;
    std::uint32_t cascades, trees, splits, features;
    std::uint64_t leaves;
};

struct BlobHeader {
    char magic[8];
    std::uint64_t version_bytes;
    std::uint64_t bytes;
    std::uint64_t hash;
};

/// 64-bit hash of a byte range: 1 MiB blocks hashed in parallel, folded in block order, so the
/// value does not depend on the thread count.
std::uint64_t hash_bytes(const void* data, std::size_t n)
{
    constexpr std::int64_t kBlock = 1 << 20;
    const auto* bytes = static_cast<const unsigned char*>(data);
    auto block_hash = [&](std::int64_t b, std::int64_t e) {
        std::uint64_t h = 0x9E3779B97F4A7C15ull ^ std::uint64_t(e - b);
        std::int64_t i = b;
        for (; i + 8 <= e; i += 8) {
            std::uint64_t w;
            std::memcpy(&w, bytes + i, 8);
            h = (h ^ w) * 0xFF51AFD7ED558CCDull;
            h ^= h >> 32;
        }
        for (; i < e; ++i) h = (h ^ bytes[i]) * 0xC4CEB9FE1A85EC53ull;
        return h;
    };
    return parallel_reduce(
        0, std::int64_t(n), kBlock, std::uint64_t(n), block_hash,
        [](std::uint64_t& acc, std::uint64_t part) { acc = (acc ^ part) * 0x100000001B3ull; });
}

/// The payload's hash: its tables and its leaf values hashed separately (the writer holds them
/// in separate buffers), then combined.
std::uint64_t payload_hash(const void* tables, std::size_t table_bytes, const void* leaves,
                           std::size_t leaf_bytes)
{
    return hash_bytes(tables, table_bytes) * 31 + hash_bytes(leaves, leaf_bytes);
}

bool read_all(int fd, void* dst, std::size_t n, std::size_t offset)
{
    auto* p = static_cast<char*>(dst);
    while (n > 0) {
        const ssize_t got = ::pread(fd, p, n, off_t(offset));
        if (got <= 0) return false;
        p += got;
        offset += std::size_t(got);
        n -= std::size_t(got);
    }
    return true;
}

bool write_all(int fd, const void* src, std::size_t n)
{
    const auto* p = static_cast<const char*>(src);
    while (n > 0) {
        const ssize_t put = ::write(fd, p, n);
        if (put <= 0) return false;
        p += put;
        n -= std::size_t(put);
    }
    return true;
}

struct SourceStamp {
    std::uint64_t size = 0;
    std::int64_t mtime_ns = 0;
    std::uint64_t sample_hash = 0;
};

/// Size, modification time and a hash of the first and last 64 KiB of `path`.
bool source_stamp(const std::string& path, SourceStamp& out)
{
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    struct stat st {};
    bool ok = ::fstat(fd, &st) == 0;
    if (ok) {
        out.size = std::uint64_t(st.st_size);
        out.mtime_ns = std::int64_t(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec;
        const std::size_t head = std::min<std::size_t>(kSample, out.size);
        const std::size_t tail = std::min<std::size_t>(kSample, out.size - head);
        std::vector<char> sample(head + tail);
        ok = read_all(fd, sample.data(), head, 0) &&
             read_all(fd, sample.data() + head, tail, out.size - tail);
        if (ok) out.sample_hash = hash_bytes(sample.data(), sample.size());
    }
    ::close(fd);
    return ok;
}

std::string hex(std::uint64_t v)
{
    static const char* digits = "0123456789abcdef";
    std::string s(16, '0');
    for (int i = 15; i >= 0; --i, v >>= 4) s[std::size_t(i)] = digits[v & 15];
    return s;
}

/// Writes `chunks` to `path` through a temporary file in the same folder and a rename.
bool write_atomically(const std::string& path,
                      const std::vector<std::pair<const void*, std::size_t>>& chunks)
{
    std::error_code ec;
    fs::create_directories(fs::path(path).parent_path(), ec);
    static std::atomic<int> counter{0};
    const std::string tmp =
        path + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) return false;
    bool ok = true;
    for (const auto& [data, n] : chunks) ok = ok && write_all(fd, data, n);
    ok = (::close(fd) == 0) && ok;
    if (ok) ok = ::rename(tmp.c_str(), path.c_str()) == 0;
    if (!ok) ::unlink(tmp.c_str());
    return ok;
}

template <class T>
std::pair<const void*, std::size_t> chunk(const std::vector<T>& v)
{
    return {v.data(), v.size() * sizeof(T)};
}

}  // namespace

void FlatPredictor::validate(const std::string& what) const
{
    auto fail = [&](const char* why) { throw Error(what + ": " + why); };
    const std::size_t dims = 2 * std::size_t(parts);
    if (parts == 0 || initial_shape.size() != dims) fail("bad initial shape");
    const std::size_t nc = cascades(), nt = trees();
    if (nc == 0 || cascade_features.size() != nc + 1 || tree_leaves.size() != nt + 1)
        fail("bad cascade table");
    if (cascade_trees.front() != 0 || cascade_trees.back() != nt || cascade_features.front() != 0 ||
        cascade_features.back() != anchor.size() || delta.size() != 2 * anchor.size())
        fail("bad cascade offsets");
    for (std::uint32_t a : anchor)
        if (a >= parts) fail("feature anchor out of range");
    if (tree_splits.front() != 0 || tree_splits.back() != split_threshold.size() ||
        split_feature.size() != 2 * split_threshold.size() || tree_leaves.front() != 0 ||
        tree_leaves.back() != leaf_count || !leaf_values)
        fail("bad tree offsets");
    for (std::size_t c = 0; c < nc; ++c) {
        if (cascade_trees[c] > cascade_trees[c + 1] ||
            cascade_features[c] > cascade_features[c + 1])
            fail("cascade offsets decrease");
        const std::uint32_t nf = cascade_features[c + 1] - cascade_features[c];
        for (std::uint32_t t = cascade_trees[c]; t < cascade_trees[c + 1]; ++t) {
            if (tree_splits[t] > tree_splits[t + 1] || tree_leaves[t] > tree_leaves[t + 1])
                fail("tree offsets decrease");
            const std::uint32_t ns = tree_splits[t + 1] - tree_splits[t];
            const std::uint32_t nl = tree_leaves[t + 1] - tree_leaves[t];
            if (nl != ns + 1 || (nl & (nl - 1)) != 0) fail("incomplete regression tree");
            for (std::uint32_t s = tree_splits[t]; s < tree_splits[t + 1]; ++s)
                if (split_feature[2 * s] >= nf || split_feature[2 * s + 1] >= nf)
                    fail("split feature out of range");
        }
    }
}

std::string cache_folder()
{
    if (const char* v = std::getenv("FACERELIGHT_CACHE_DIR")) {
        const std::string s = v;
        return s == "none" ? std::string() : s;
    }
    if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x)
        return (fs::path(x) / "facerelight").string();
    if (const char* h = std::getenv("HOME"); h && *h)
        return (fs::path(h) / ".cache" / "facerelight").string();
    return {};
}

std::string predictor_cache_path(const std::string& model_path)
{
    const std::string folder = cache_folder();
    if (folder.empty()) return {};
    std::error_code ec;
    fs::path key = fs::weakly_canonical(model_path, ec);
    if (ec) key = model_path;
    const std::string k = key.string();
    return (fs::path(folder) / ("shape_predictor-" + hex(hash_bytes(k.data(), k.size())) + ".bin"))
        .string();
}

static_assert(sizeof(CacheHeader) % 4 == 0, "the payload's floats follow the header aligned");

bool read_predictor_cache(const std::string& model_path, FlatPredictor& out)
{
    const std::string path = predictor_cache_path(model_path);
    SourceStamp stamp;
    if (path.empty() || !source_stamp(model_path, stamp)) return false;
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return false;
    struct stat st {};
    CacheHeader h{};
    bool ok = ::fstat(fd, &st) == 0 && std::uint64_t(st.st_size) > sizeof h &&
              read_all(fd, &h, sizeof h, 0) && std::memcmp(h.magic, kMagic, 8) == 0 &&
              h.byte_order == kByteOrder && h.source_size == stamp.size &&
              h.source_mtime_ns == stamp.mtime_ns && h.source_sample_hash == stamp.sample_hash &&
              h.payload_bytes == std::uint64_t(st.st_size) - sizeof h && h.payload_bytes % 4 == 0 &&
              h.parts > 0 && h.parts < 100000;
    // The payload is the file mapped read-only: its pages come from the page cache, where
    // reading it into fresh memory cost ~2–3 ms per MB on these VMs (67 MB for dlib's model).
    // The cache is replaced by rename, never rewritten in place, so the mapping stays valid.
    std::shared_ptr<const float> payload;
    if (ok) {
        const std::size_t length = std::size_t(st.st_size);
        void* m = ::mmap(nullptr, length, PROT_READ, MAP_PRIVATE, fd, 0);
        if (m == MAP_FAILED) {
            ok = false;
        } else {
            ::madvise(m, length, MADV_WILLNEED);
            auto* base = static_cast<const unsigned char*>(m);
            payload =
                std::shared_ptr<const float>(reinterpret_cast<const float*>(base + sizeof h),
                                             [m, length](const float*) { ::munmap(m, length); });
        }
    }
    ::close(fd);
    if (!ok) return false;

    FlatPredictor p;
    p.parts = h.parts;
    const std::size_t dims = 2 * std::size_t(h.parts);
    const std::size_t words = std::size_t(h.payload_bytes / 4);
    std::size_t at = 0;
    auto take = [&](auto& v, std::size_t n) {
        using T = typename std::decay_t<decltype(v)>::value_type;
        static_assert(sizeof(T) == 4, "4-byte payload items");
        if (n > words - std::min(words, at)) return false;
        v.resize(n);
        std::memcpy(v.data(), payload.get() + at, n * 4);
        at += n;
        return true;
    };
    ok = take(p.initial_shape, dims) && take(p.cascade_trees, std::size_t(h.cascades) + 1) &&
         take(p.cascade_features, std::size_t(h.cascades) + 1) && take(p.anchor, h.features) &&
         take(p.delta, 2 * std::size_t(h.features)) &&
         take(p.tree_splits, std::size_t(h.trees) + 1) &&
         take(p.tree_leaves, std::size_t(h.trees) + 1) &&
         take(p.split_feature, 2 * std::size_t(h.splits)) && take(p.split_threshold, h.splits);
    if (!ok || h.leaves > (words - at) / dims || (words - at) != h.leaves * dims) return false;
    if (payload_hash(payload.get(), at * 4, payload.get() + at, (words - at) * 4) != h.payload_hash)
        return false;
    p.leaf_count = std::size_t(h.leaves);
    p.leaf_values = std::shared_ptr<const float>(payload, payload.get() + at);
    try {
        p.validate("landmark model cache " + path);
    } catch (const Error&) {
        return false;
    }
    out = std::move(p);
    return true;
}

bool write_predictor_cache(const std::string& model_path, const FlatPredictor& p)
{
    const std::string path = predictor_cache_path(model_path);
    SourceStamp stamp;
    if (path.empty() || !source_stamp(model_path, stamp)) return false;
    try {
        const std::vector<std::pair<const void*, std::size_t>> chunks = {
            chunk(p.initial_shape), chunk(p.cascade_trees), chunk(p.cascade_features),
            chunk(p.anchor),        chunk(p.delta),         chunk(p.tree_splits),
            chunk(p.tree_leaves),   chunk(p.split_feature), chunk(p.split_threshold)};
        std::vector<char> tables;
        for (const auto& [data, n] : chunks) {
            const char* c = static_cast<const char*>(data);
            tables.insert(tables.end(), c, c + n);
        }
        const std::size_t leaf_bytes = p.leaf_count * 2 * p.parts * sizeof(float);
        CacheHeader h{};
        std::memcpy(h.magic, kMagic, 8);
        h.byte_order = kByteOrder;
        h.parts = p.parts;
        h.source_size = stamp.size;
        h.source_mtime_ns = stamp.mtime_ns;
        h.source_sample_hash = stamp.sample_hash;
        h.payload_bytes = tables.size() + leaf_bytes;
        h.payload_hash =
            payload_hash(tables.data(), tables.size(), p.leaf_values.get(), leaf_bytes);
        h.cascades = std::uint32_t(p.cascades());
        h.trees = std::uint32_t(p.trees());
        h.splits = std::uint32_t(p.split_threshold.size());
        h.features = std::uint32_t(p.anchor.size());
        h.leaves = p.leaf_count;
        return write_atomically(
            path,
            {{&h, sizeof h}, {tables.data(), tables.size()}, {p.leaf_values.get(), leaf_bytes}});
    } catch (const std::exception&) {
        return false;
    }
}

std::string read_cached_blob(const std::string& name, const std::string& version)
{
    const std::string folder = cache_folder();
    if (folder.empty()) return {};
    const std::string path = (fs::path(folder) / name).string();
    const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) return {};
    struct stat st {};
    BlobHeader h{};
    std::string out;
    bool ok = ::fstat(fd, &st) == 0 && std::uint64_t(st.st_size) >= sizeof h &&
              read_all(fd, &h, sizeof h, 0) && std::memcmp(h.magic, kBlobMagic, 8) == 0 &&
              h.version_bytes == version.size() &&
              std::uint64_t(st.st_size) == sizeof h + h.version_bytes + h.bytes;
    if (ok) {
        std::string v(version.size(), '\0');
        out.resize(std::size_t(h.bytes));
        ok = read_all(fd, v.data(), v.size(), sizeof h) && v == version &&
             read_all(fd, out.data(), out.size(), sizeof h + v.size()) &&
             hash_bytes(out.data(), out.size()) == h.hash;
    }
    ::close(fd);
    return ok ? out : std::string();
}

bool write_cached_blob(const std::string& name, const std::string& version,
                       const std::string& bytes)
{
    const std::string folder = cache_folder();
    if (folder.empty() || bytes.empty()) return false;
    BlobHeader h{};
    std::memcpy(h.magic, kBlobMagic, 8);
    h.version_bytes = version.size();
    h.bytes = bytes.size();
    h.hash = hash_bytes(bytes.data(), bytes.size());
    return write_atomically(
        (fs::path(folder) / name).string(),
        {{&h, sizeof h}, {version.data(), version.size()}, {bytes.data(), bytes.size()}});
}

}  // namespace facerelight::landmarks_detail
