// The state one `facerelight` run shares between its commands (and across the frames of a
// sequence): verbosity, the colour configuration, global settings, the render passes executed
// (for --explain), the input paths (never written over) and a cache for objects that are
// expensive to load (face model, landmark predictor: loaded once per process).
#pragma once

#include <facerelight/export.h>

#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

namespace facerelight {

class ColorConfig;

/// One render pass as --explain reports it: "pass NAME TIME ms".
struct PassRecord {
    std::string name;
    double milliseconds = 0.0;
};

class FACERELIGHT_API Session {
public:
    Session();
    ~Session();
    Session(const Session&) = delete;
    Session& operator=(const Session&) = delete;

    /// 0 = quiet (-q), 1 = normal, 2 = verbose (-v).
    int verbosity() const { return m_verbosity; }
    void set_verbosity(int v) { m_verbosity = v; }
    /// "facerelight: warning: MSG" on stderr unless quiet.
    void warn(const std::string& message) const;
    /// A progress/diagnostic line on stderr when verbose.
    void info(const std::string& message) const;

    /// --colorconfig FILE ("" = $OCIO, else the shipped config). Takes effect on next color().
    void set_color_config_path(std::string path);
    const std::string& color_config_path() const { return m_color_config_path; }
    /// The colour configuration, loaded on first use (throws Error if it cannot be loaded).
    const ColorConfig& color() const;

    /// Global settings given on the command line (e.g. "model-dir", "landmark-model",
    /// "no-autocc").
    void set_setting(const std::string& key, const std::string& value);
    std::string setting(const std::string& key, const std::string& fallback = {}) const;
    bool has_setting(const std::string& key) const;

    /// Render passes executed so far (for --explain).
    void record_pass(const std::string& name, double milliseconds);
    const std::vector<PassRecord>& passes() const { return m_passes; }
    void clear_passes() { m_passes.clear(); }

    /// Files this command line reads; writing over them is refused.
    void add_input_path(const std::string& path);
    const std::vector<std::string>& input_paths() const { return m_input_paths; }
    void clear_input_paths() { m_input_paths.clear(); }

    /// The frame being processed in a sequence (--frames), or -1.
    int frame() const { return m_frame; }
    void set_frame(int frame) { m_frame = frame; }

    /// A shared object cached under `key`, made by `make` on first use (thread-safe).
    template <class T>
    std::shared_ptr<T> cached(const std::string& key,
                              const std::function<std::shared_ptr<T>()>& make)
    {
        std::lock_guard<std::mutex> lock(m_cache_mutex);
        auto it = m_cache.find(key);
        if (it != m_cache.end()) return std::static_pointer_cast<T>(it->second);
        std::shared_ptr<T> obj = make();
        m_cache[key] = obj;
        return obj;
    }

private:
    int m_verbosity = 1;
    std::string m_color_config_path;
    mutable std::shared_ptr<const ColorConfig> m_color;
    mutable std::mutex m_color_mutex;
    std::map<std::string, std::string> m_settings;
    std::vector<PassRecord> m_passes;
    std::vector<std::string> m_input_paths;
    int m_frame = -1;
    std::mutex m_cache_mutex;
    std::map<std::string, std::shared_ptr<void>> m_cache;
};

}  // namespace facerelight
