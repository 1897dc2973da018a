# facerelight::core — color
