# tests of facerelight::core — sh (sources are added to test_core)
