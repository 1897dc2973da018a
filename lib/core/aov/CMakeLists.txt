# facerelight::core — aov
