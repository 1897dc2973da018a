# tests of facerelight::core — color (sources are added to test_core)
