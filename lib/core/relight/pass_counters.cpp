#include "relight/pass_counters.h"

#include <atomic>

namespace facerelight::relight_detail {
namespace {

constexpr int kKinds = int(PassKind::Composite) + 1;
std::atomic<std::int64_t> g_counts[kKinds];

}  // namespace

std::int64_t pass_executions(PassKind kind)
{
    return g_counts[int(kind)].load();
}

void count_pass_execution(PassKind kind)
{
    g_counts[int(kind)].fetch_add(1);
}

}  // namespace facerelight::relight_detail
