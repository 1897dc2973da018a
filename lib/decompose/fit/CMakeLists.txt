# facerelight::decompose — fit
