# facerelight::core — lighting
