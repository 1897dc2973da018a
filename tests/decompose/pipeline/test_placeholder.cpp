// Placeholder so test_decompose has a source until the decomposition tests land.
#include <gtest/gtest.h>
