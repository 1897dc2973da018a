# facerelight::core — relight
