// Private (exported for tests): how many times each kind of relight pass KERNEL has run in this
// process. Each kernel increments its counter when it starts, independently of the plan that
// asked for it, so a test can prove that a pass did not run rather than that it was not listed.
#pragma once

#include <facerelight/export.h>
#include <facerelight/relight.h>

#include <cstdint>

namespace facerelight::relight_detail {

FACERELIGHT_API std::int64_t pass_executions(PassKind kind);
void count_pass_execution(PassKind kind);

}  // namespace facerelight::relight_detail
