# tests of facerelight::core — lighting (sources are added to test_core)
