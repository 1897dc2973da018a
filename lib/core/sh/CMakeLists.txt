# facerelight::core — sh
