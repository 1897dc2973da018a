# tests of facerelight::decompose — pipeline
