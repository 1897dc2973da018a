# tests of facerelight::core — relight (sources are added to test_core)
