// The one threading helper of facerelight: every per-pixel loop goes through parallel_for.
//
// Work is split into blocks of `grain` items that depend only on (begin, end, grain), never on
// the thread count, so a reduction that combines per-block results in block order is
// bit-identical whatever --threads is (DESIGN §5, determinism). Below two blocks the loop runs
// on the calling thread. Threads come from one lazily created pool; nothing else in facerelight
// creates threads. An exception thrown by a block is rethrown in the caller after all blocks end.
#pragma once

#include <facerelight/export.h>

#include <cstdint>
#include <functional>
#include <vector>

namespace facerelight {

/// Sets the number of worker threads (0 = one per hardware thread). Applies to later calls.
FACERELIGHT_API void set_thread_count(int threads);
/// The number of threads parallel_for uses (≥ 1).
FACERELIGHT_API int thread_count();

/// Calls fn(block_begin, block_end) for consecutive blocks of at most `grain` items of
/// [begin, end), in parallel.
FACERELIGHT_API void parallel_for(std::int64_t begin, std::int64_t end, std::int64_t grain,
                                  const std::function<void(std::int64_t, std::int64_t)>& fn);

/// Deterministic parallel reduction: computes block(b, e) for each block in parallel and folds
/// the results with combine(acc, part) in block order.
template <class T, class Block, class Combine>
T parallel_reduce(std::int64_t begin, std::int64_t end, std::int64_t grain, T init, Block block,
                  Combine combine)
{
    if (end <= begin) return init;
    if (grain < 1) grain = 1;
    const std::int64_t nblocks = (end - begin + grain - 1) / grain;
    std::vector<T> parts(static_cast<std::size_t>(nblocks), init);
    parallel_for(0, nblocks, 1, [&](std::int64_t b0, std::int64_t b1) {
        for (std::int64_t b = b0; b < b1; ++b) {
            const std::int64_t lo = begin + b * grain;
            const std::int64_t hi = lo + grain < end ? lo + grain : end;
            parts[static_cast<std::size_t>(b)] = block(lo, hi);
        }
    });
    T acc = init;
    for (auto& p : parts) combine(acc, p);
    return acc;
}

}  // namespace facerelight
