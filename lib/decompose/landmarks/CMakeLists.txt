# facerelight::decompose — landmarks
