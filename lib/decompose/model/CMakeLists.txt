# facerelight::decompose — model
