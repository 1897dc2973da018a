# facerelight::decompose — albedo
