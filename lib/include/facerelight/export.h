// Symbol visibility for the facerelight shared libraries.
//
// The libraries are built with hidden visibility by default; only declarations marked
// FACERELIGHT_API are exported. Consumers see the same attribute, which is harmless.
#pragma once

#if defined(_WIN32)
#define FACERELIGHT_API
#else
#define FACERELIGHT_API __attribute__((visibility("default")))
#endif
