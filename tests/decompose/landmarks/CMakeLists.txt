# tests of facerelight::decompose — landmarks (sources are added to test_decompose)
