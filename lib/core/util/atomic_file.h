// The temporary file behind every output (files.h): created so that it cannot be planted in
// advance or redirected, renamed over the destination when complete, removed on failure and (by
// the handlers of install_signal_cleanup) on a fatal signal.
#pragma once

#include <cstddef>
#include <string>

namespace facerelight::detail {

class AtomicFile {
public:
    /// Checks the destination (its folder exists; it is not a folder, device or FIFO) and creates
    /// the temporary in its folder. Throws Error "cannot write DEST: …".
    explicit AtomicFile(const std::string& dest);
    /// Removes the temporary unless commit() succeeded.
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    /// A file name that opens the temporary itself (/proc/self/fd/N), for writers that open a
    /// name (OpenImageIO); never a name another process could replace.
    const std::string& open_path() const { return m_open_path; }
    /// Writes all of `data` (throws Error on a short write: disk full, quota).
    void write(const char* data, std::size_t size);
    /// Gives the temporary the destination's name with one atomic rename, then — where the file
    /// system has no O_TMPFILE, so that the temporary had a name all along — removes the stale
    /// temporaries of the same destination an interrupted run left in the folder (this user's,
    /// untouched for an hour). Throws Error.
    void commit();
    /// How many stale temporaries commit() removed.
    std::size_t swept() const { return m_swept; }
    /// Removes the temporary and throws Error "cannot write DEST: WHY".
    [[noreturn]] void fail(const std::string& why);

private:
    void discard() noexcept;

    std::string m_dest;       // as given, for messages
    std::string m_dest_name;  // its last component
    std::string m_temp_name;  // name of the temporary in the folder ("" while it has none)
    std::string m_open_path;
    int m_dirfd = -1, m_fd = -1;
    int m_slot = -1;  // signal-cleanup slot of m_temp_name
    bool m_committed = false;
    std::size_t m_swept = 0;
    bool m_named_from_start = false;  // the fall-back without O_TMPFILE
};

}  // namespace facerelight::detail
