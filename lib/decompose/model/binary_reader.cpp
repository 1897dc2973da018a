#include "model/binary_reader.h"

#include <facerelight/error.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>

#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ != __ORDER_LITTLE_ENDIAN__
#error "BinaryReader assumes a little-endian host (the eos files are little-endian)"
#endif

namespace facerelight {

BinaryReader::BinaryReader(const std::string& path) : m_path(path)
{
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw Error(path + ": cannot open file");
    const std::streamoff size = in.tellg();
    if (size < 0) throw Error(path + ": cannot read file size");
    m_data.resize(std::size_t(size));
    in.seekg(0);
    if (size > 0 && !in.read(reinterpret_cast<char*>(m_data.data()), size))
        throw Error(path + ": read error");
}

void BinaryReader::fail(const std::string& message) const
{
    throw Error(m_path + ": " + message + " (at byte " + std::to_string(m_pos) + " of " +
                std::to_string(m_data.size()) + ")");
}

void BinaryReader::need(std::size_t bytes, const char* what)
{
    if (bytes > remaining())
        fail(std::string("truncated: ") + what + " needs " + std::to_string(bytes) + " bytes, " +
             std::to_string(remaining()) + " left");
}

void BinaryReader::read_bytes(void* dst, std::size_t bytes, const char* what)
{
    need(bytes, what);
    if (bytes) std::memcpy(dst, m_data.data() + m_pos, bytes);
    m_pos += bytes;
}

std::uint8_t BinaryReader::u8(const char* what)
{
    std::uint8_t v;
    read_bytes(&v, 1, what);
    return v;
}
std::int32_t BinaryReader::i32(const char* what)
{
    std::int32_t v;
    read_bytes(&v, 4, what);
    return v;
}
std::uint32_t BinaryReader::u32(const char* what)
{
    std::uint32_t v;
    read_bytes(&v, 4, what);
    return v;
}
std::uint64_t BinaryReader::u64(const char* what)
{
    std::uint64_t v;
    read_bytes(&v, 8, what);
    return v;
}

std::size_t BinaryReader::count(const char* what, std::size_t min_element_bytes)
{
    const std::size_t at = m_pos;
    const std::uint64_t n = u64(what);
    if (min_element_bytes > 0 && n > remaining() / min_element_bytes) {
        m_pos = at;
        fail(std::string("corrupt count of ") + what + ": " + std::to_string(n) +
             " elements cannot fit in the " + std::to_string(remaining() - 8) +
             " bytes that follow");
    }
    return std::size_t(n);
}

std::string BinaryReader::string(const char* what)
{
    const std::size_t n = count(what, 1);
    std::string s(n, '\0');
    read_bytes(s.data(), n, what);
    return s;
}

Eigen::MatrixXf BinaryReader::matrix(const char* what)
{
    const std::size_t at = m_pos;
    const std::int32_t rows = i32(what);
    const std::int32_t cols = i32(what);
    if (rows < 0 || cols < 0) {
        m_pos = at;
        fail(std::string("corrupt size of ") + what + ": " + std::to_string(rows) + " x " +
             std::to_string(cols));
    }
    const std::uint64_t n = std::uint64_t(rows) * std::uint64_t(cols);
    if (n > remaining() / 4) {
        m_pos = at;
        fail(std::string("corrupt or truncated ") + what + ": " + std::to_string(rows) + " x " +
             std::to_string(cols) + " floats cannot fit in the " + std::to_string(remaining() - 8) +
             " bytes that follow");
    }
    Eigen::MatrixXf m(rows, cols);
    read_bytes(m.data(), std::size_t(n) * 4, what);
    // Over the n stored values, not Eigen's allFinite(): that walks every column even when
    // there are no rows, so a 0 x 2^31 header would spin for a minute (found by fuzz_face_model).
    if (!std::all_of(m.data(), m.data() + n, [](float v) { return std::isfinite(v); })) {
        m_pos = at;
        fail(std::string(what) + " holds non-finite values");
    }
    return m;
}

Eigen::VectorXf BinaryReader::vector(const char* what)
{
    const std::size_t at = m_pos;
    Eigen::MatrixXf m = matrix(what);
    if (m.cols() == 1 || m.size() == 0) return Eigen::Map<Eigen::VectorXf>(m.data(), m.size());
    m_pos = at;
    fail(std::string(what) + " should be a column vector but is " + std::to_string(m.rows()) +
         " x " + std::to_string(m.cols()));
}

std::vector<std::array<int, 3>> BinaryReader::triangles(const char* what)
{
    const std::size_t n = count(what, 12);
    std::vector<std::array<int, 3>> t(n);
    static_assert(sizeof(std::array<int, 3>) == 12, "packed int triples");
    read_bytes(t.data(), n * 12, what);
    return t;
}

void BinaryReader::expect_end(const char* what)
{
    if (remaining() != 0) fail(std::to_string(remaining()) + " unexpected bytes after " + what);
}

}  // namespace facerelight

namespace facerelight {

PcaData read_pca(BinaryReader& in, const char* what, bool may_be_empty)
{
    const std::string w(what);
    PcaData p;
    const std::size_t at = in.offset();
    p.mean = in.vector((w + " mean").c_str());
    p.basis = in.matrix((w + " basis").c_str());
    p.eigenvalues = in.vector((w + " eigenvalues").c_str());
    p.triangles = in.triangles((w + " triangle list").c_str());
    const long rows = long(p.mean.size());
    auto bad = [&](const std::string& msg) {
        throw Error(in.path() + ": " + w + " (from byte " + std::to_string(at) + "): " + msg);
    };
    if (rows == 0 && !may_be_empty) bad("empty mean");
    if (rows % 3 != 0) bad("mean length " + std::to_string(rows) + " is not a multiple of 3");
    if (p.basis.size() == 0) p.basis.resize(rows, 0);
    if (p.basis.rows() != rows)
        bad("basis has " + std::to_string(p.basis.rows()) + " rows, the mean " +
            std::to_string(rows));
    if (p.eigenvalues.size() != p.basis.cols())
        bad(std::to_string(p.eigenvalues.size()) + " eigenvalues for " +
            std::to_string(p.basis.cols()) + " basis vectors");
    if ((p.eigenvalues.array() < 0.0f).any()) bad("negative eigenvalue");
    const int n = int(rows / 3);
    for (std::size_t t = 0; t < p.triangles.size(); ++t)
        for (int k = 0; k < 3; ++k)
            if (p.triangles[t][k] < 0 || p.triangles[t][k] >= n)
                bad("triangle " + std::to_string(t) + " has vertex index " +
                    std::to_string(p.triangles[t][k]) + " outside [0, " + std::to_string(n) + ")");
    return p;
}

void read_blendshape_list(BinaryReader& in, std::vector<std::string>& names,
                          Eigen::MatrixXf& deformations, long rows)
{
    // Each blendshape is at least a name length (8) and a matrix header (8).
    const std::size_t count = in.count("blendshape count", 16);
    names.clear();
    std::vector<Eigen::VectorXf> columns;
    columns.reserve(count);
    for (std::size_t i = 0; i < count; ++i) {
        const std::size_t at = in.offset();
        names.push_back(in.string("blendshape name"));
        columns.push_back(in.vector("blendshape deformation"));
        const long r = long(columns.back().size());
        const long expected = rows >= 0 ? rows : long(columns.front().size());
        if (r != expected || r % 3 != 0 || r == 0)
            throw Error(in.path() + ": blendshape " + std::to_string(i) + " '" + names.back() +
                        "' (from byte " + std::to_string(at) + ") has " + std::to_string(r) +
                        " values, expected " +
                        (expected > 0 ? std::to_string(expected) : std::string("3N > 0")));
    }
    deformations.resize(rows >= 0 ? rows : (count ? long(columns.front().size()) : 0), long(count));
    for (std::size_t i = 0; i < count; ++i) deformations.col(long(i)) = columns[i];
}

}  // namespace facerelight
