# tests of facerelight::decompose — fit (sources are added to test_decompose)
