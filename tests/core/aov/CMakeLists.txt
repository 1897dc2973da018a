# tests of facerelight::core — aov (sources are added to test_core)
