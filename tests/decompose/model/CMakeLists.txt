# tests of facerelight::decompose — model (sources are added to test_decompose)
