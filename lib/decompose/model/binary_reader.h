// Bounds-checked reading of cereal BinaryArchive files (little-endian, no padding; see
// docs/sfm_format.md §0). Every read checks the bytes left first, and every container count is
// checked against the bytes left before anything is allocated, so a truncated or corrupt file
// gives a one-line Error naming the file, the field and the byte offset.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace facerelight {

class BinaryReader {
public:
    /// Reads the whole file; throws Error if it cannot be opened or read.
    explicit BinaryReader(const std::string& path);

    std::size_t offset() const { return m_pos; }
    std::size_t remaining() const { return m_data.size() - m_pos; }
    const std::string& path() const { return m_path; }

    std::uint8_t u8(const char* what);
    std::int32_t i32(const char* what);
    std::uint32_t u32(const char* what);
    std::uint64_t u64(const char* what);
    /// A cereal size_type (uint64) whose elements take at least `min_element_bytes` each; fails
    /// if that many elements cannot fit in the rest of the file.
    std::size_t count(const char* what, std::size_t min_element_bytes);
    void read_bytes(void* dst, std::size_t bytes, const char* what);
    /// uint64 length + bytes.
    std::string string(const char* what);

    /// eos's Eigen serialisation: int32 rows, int32 cols, rows·cols float32 column-major. All
    /// values must be finite.
    Eigen::MatrixXf matrix(const char* what);
    /// A matrix that must have one column (rows x 1; an empty vector is 0 x 1, 0 x 0 accepted).
    Eigen::VectorXf vector(const char* what);
    /// vector<array<int32, 3>>.
    std::vector<std::array<int, 3>> triangles(const char* what);

    /// Fails unless the whole file has been consumed.
    void expect_end(const char* what);
    [[noreturn]] void fail(const std::string& message) const;

private:
    void need(std::size_t bytes, const char* what);

    std::string m_path;
    std::vector<unsigned char> m_data;
    std::size_t m_pos = 0;
};

/// eos PcaModel: mean, orthonormal basis, eigenvalues, triangle list (no version field).
struct PcaData {
    Eigen::VectorXf mean;
    Eigen::MatrixXf basis;
    Eigen::VectorXf eigenvalues;
    std::vector<std::array<int, 3>> triangles;
};
/// Reads a PcaModel and checks its sizes: mean 3N (N ≥ 1 unless `may_be_empty`), basis 3N × K,
/// K eigenvalues ≥ 0, triangle indices in [0, N).
PcaData read_pca(BinaryReader& in, const char* what, bool may_be_empty);

/// Reads a vector<Blendshape> (uint64 count, then (string name, VectorXf) per blendshape); all
/// deformations must have the same length, a multiple of 3 (and `rows` if rows ≥ 0).
void read_blendshape_list(BinaryReader& in, std::vector<std::string>& names,
                          Eigen::MatrixXf& deformations, long rows);

}  // namespace facerelight
