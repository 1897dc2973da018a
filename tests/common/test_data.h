// Locating test data: ../shared beside the source tree (DESIGN §8), and a scratch folder.
//
// Tests that need ../shared call FR_REQUIRE_SHARED(path) which skips with a clear message when it
// is absent — unless FACERELIGHT_REQUIRE_SHARED=1 (set by CI), where a missing file fails.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace facerelight::test {

/// Absolute path of ../shared next to the source tree ("" if absent).
std::string shared_dir();
/// shared_dir() + "/" + relative, or "" if that file or folder does not exist.
std::string shared_path(const std::string& relative);
/// A fresh, empty scratch folder for the current test (under the build tree).
std::string scratch_dir();
/// True when CI demands that data tests run rather than skip.
bool shared_required();

}  // namespace facerelight::test

/// Declares `var` = absolute path of ../shared/`rel`; skips the test if absent (fails in CI).
#define FR_REQUIRE_SHARED(var, rel)                                                           \
    const std::string var = ::facerelight::test::shared_path(rel);                            \
    if (var.empty()) {                                                                        \
        if (::facerelight::test::shared_required())                                           \
            FAIL() << "../shared/" << (rel) << " is required (FACERELIGHT_REQUIRE_SHARED=1)"; \
        GTEST_SKIP() << "skipped: ../shared/" << (rel)                                        \
                     << " not found beside the source tree (see README, test data)";          \
    }
