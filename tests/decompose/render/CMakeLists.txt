# tests of facerelight::decompose — render (sources are added to test_decompose)
