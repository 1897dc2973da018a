# tests of facerelight::decompose — albedo (sources are added to test_decompose)
