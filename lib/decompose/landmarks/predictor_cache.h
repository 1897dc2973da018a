// A dlib 68-point shape predictor in flat arrays, and its private cache file.
//
// dlib's own file stores every float as a variable-length mantissa/exponent pair: deserialising
// the 100 MB model takes ~0.65 s of CPU (and more on a busy machine), and its 120,000 leaves land
// in 120,000 small heap blocks on fresh 4 KiB pages (~4 ms per MB on these VMs). The same numbers
// as raw little-endian arrays load with one read() into a buffer of transparent huge pages.
//
// The cache lives in cache_folder() (FACERELIGHT_CACHE_DIR, else $XDG_CACHE_HOME/facerelight,
// else ~/.cache/facerelight), one file per model path, and is used only when it records the
// model's size, modification time and a hash of its first and last 64 KiB, and its own payload
// hash matches. A missing, stale or damaged cache is rebuilt from the model; a cache folder that
// cannot be written only costs the slow load. No dlib type appears here: this file compiles
// without dlib.
#pragma once

#include <facerelight/export.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace facerelight::landmarks_detail {

/// The numbers of a cascade of regression-tree ensembles (Kazemi & Sullivan 2014) as dlib's
/// shape_predictor holds them, flattened. Shapes are 2·parts floats (x0, y0, x1, y1, …) in
/// dlib's normalised box frame. Trees are complete binary trees stored breadth first: split k
/// has children 2k + 1 and 2k + 2; the leaves follow the splits.
struct FlatPredictor {
    std::uint32_t parts = 0;
    std::vector<float> initial_shape;             // 2·parts
    std::vector<std::uint32_t> cascade_trees;     // cascades + 1 offsets into the trees
    std::vector<std::uint32_t> cascade_features;  // cascades + 1 offsets into the features
    std::vector<std::uint32_t> anchor;            // per feature: the shape point it follows
    std::vector<float> delta;                     // per feature: 2 floats, offset from it
    std::vector<std::uint32_t> tree_splits;       // trees + 1 offsets into the splits
    std::vector<std::uint32_t> tree_leaves;       // trees + 1 offsets into the leaves
    std::vector<std::uint32_t> split_feature;     // per split: 2 feature indices (of its cascade)
    std::vector<float> split_threshold;           // per split
    /// leaves × 2·parts floats; a huge-page buffer when large (allocate_pixels).
    std::shared_ptr<const float> leaf_values;
    std::size_t leaf_count = 0;

    std::size_t cascades() const { return cascade_trees.empty() ? 0 : cascade_trees.size() - 1; }
    std::size_t trees() const { return tree_splits.empty() ? 0 : tree_splits.size() - 1; }
    const float* leaf(std::size_t i) const { return leaf_values.get() + i * 2 * parts; }
    /// Throws Error naming `what` unless every offset and index is in range and the trees are
    /// complete (leaves = splits + 1, a power of two).
    void validate(const std::string& what) const;
};

/// The folder for facerelight's caches: $FACERELIGHT_CACHE_DIR if set ("" or "none" disables
/// caching: returns ""), else $XDG_CACHE_HOME/facerelight, else $HOME/.cache/facerelight.
FACERELIGHT_API std::string cache_folder();

/// The cache file for the model at `model_path` ("" when caching is disabled).
FACERELIGHT_API std::string predictor_cache_path(const std::string& model_path);

/// Reads the cache of `model_path`; false (and `out` untouched) when it is missing, stale or
/// damaged. Never throws for a bad cache.
FACERELIGHT_API bool read_predictor_cache(const std::string& model_path, FlatPredictor& out);

/// Writes the cache of `model_path` atomically (temporary name, then rename). Returns false
/// when the folder or file cannot be written; never throws.
FACERELIGHT_API bool write_predictor_cache(const std::string& model_path,
                                           const FlatPredictor& predictor);

/// A small named blob in cache_folder() (e.g. dlib's decompressed face detector), stored with a
/// hash of its bytes and the `version` string it was made for. Empty when missing or damaged.
FACERELIGHT_API std::string read_cached_blob(const std::string& name, const std::string& version);
FACERELIGHT_API bool write_cached_blob(const std::string& name, const std::string& version,
                                       const std::string& bytes);

}  // namespace facerelight::landmarks_detail
