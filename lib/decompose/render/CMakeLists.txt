# facerelight::decompose — render
