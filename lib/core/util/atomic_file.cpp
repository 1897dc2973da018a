// Temporary files of outputs (atomic_file.h, files.h).
//
// Where the file system supports it the temporary is an unnamed O_TMPFILE file: nothing in the
// folder can be planted for it or point elsewhere, a killed process leaves nothing behind, and it
// gets a name (a fresh random hidden one, created by linkat, which never follows or replaces
// anything) only for the moment of the rename. Elsewhere it is a random hidden name created with
// O_CREAT | O_EXCL | O_NOFOLLOW. Either way the file is written through its descriptor (or
// /proc/self/fd/N, which opens that descriptor's file whatever happens to names in the folder),
// and every name it has is registered for the signal handlers of install_signal_cleanup().
#include "util/atomic_file.h"

#include <facerelight/error.h>
#include <facerelight/files.h>

#include <dirent.h>
#include <fcntl.h>
#include <pthread.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <climits>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <filesystem>
#include <random>
#include <vector>

namespace fs = std::filesystem;

namespace facerelight {
namespace {

// ---- names the signal handlers remove --------------------------------------------------------

// A fixed table, so that the handler reads it without locks or allocation. A slot is
//   0  free,
//   1  busy: its owner is in the middle of creating, linking, renaming or removing the name, with
//      the fatal signals blocked in its own thread; a handler (on another thread) waits for it,
//   2  named: the temporary exists under this name in this folder; a handler removes it.
// So the handler removes exactly the names this process created and still holds: never a file
// another process made under the same name (creation failed: the slot goes back to 0), never
// the output (renamed: the slot goes back to 0).
struct TempSlot {
    std::atomic<int> state{0};
    int dirfd = -1;
    char name[NAME_MAX + 1] = {};
};
constexpr int kSlots = 256;
TempSlot g_slots[kSlots];
const int kFatalSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGQUIT};

// The fatal signals blocked in this thread while a slot is busy (so that a handler never runs in
// the middle of its own thread's bookkeeping).
class FatalSignalsBlocked {
public:
    FatalSignalsBlocked()
    {
        sigset_t set;
        sigemptyset(&set);
        for (int sig : kFatalSignals) sigaddset(&set, sig);
        pthread_sigmask(SIG_BLOCK, &set, &m_old);
    }
    ~FatalSignalsBlocked() { pthread_sigmask(SIG_SETMASK, &m_old, nullptr); }

private:
    sigset_t m_old;
};

// A free slot made busy with `name`, or -1 when more writes are in progress than slots (that one
// is then not removed on a signal).
int reserve_slot(int dirfd, const std::string& name)
{
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (!g_slots[i].state.compare_exchange_strong(expected, 1)) continue;
        g_slots[i].dirfd = dirfd;
        std::memcpy(g_slots[i].name, name.c_str(), name.size() + 1);
        return i;
    }
    return -1;
}

void set_slot(int slot, int state)
{
    if (slot >= 0) g_slots[slot].state.store(state, std::memory_order_release);
}

// Only async-signal-safe calls: clock_gettime, unlinkat, raise (the handler was reset by
// SA_RESETHAND, so the re-raised signal ends the process with its default action once the
// handler returns).
extern "C" void remove_temporaries_and_die(int sig)
{
    const int saved = errno;
    timespec t0{}, t{};
    clock_gettime(CLOCK_MONOTONIC, &t0);
    for (TempSlot& s : g_slots) {
        int state = s.state.load(std::memory_order_acquire);
        // A busy slot becomes free or named within a system call (bounded: 5 s).
        while (state == 1 && clock_gettime(CLOCK_MONOTONIC, &t) == 0 && t.tv_sec - t0.tv_sec < 5)
            state = s.state.load(std::memory_order_acquire);
        if (state == 2) ::unlinkat(s.dirfd, s.name, 0);
    }
    ::raise(sig);
    errno = saved;
}

// ---- names -----------------------------------------------------------------------------------

// 60 random bits as 12 characters of [a-z2-7].
std::string random_token()
{
    unsigned char bytes[12];
    if (::getrandom(bytes, sizeof bytes, 0) != ssize_t(sizeof bytes)) {
        std::random_device rd;
        for (unsigned char& b : bytes) b = static_cast<unsigned char>(rd());
    }
    static const char kAlphabet[] = "abcdefghijklmnopqrstuvwxyz234567";
    std::string s;
    for (unsigned char b : bytes) s.push_back(kAlphabet[b & 31u]);
    return s;
}

// ".<stem>.tmp-<random><ext>", shortened to fit NAME_MAX: a legal 255-byte output name must not
// fail because its temporary's name would be longer.
std::string temp_name_for(const std::string& dest_name)
{
    const std::string tag = ".tmp-" + random_token();
    const fs::path p(dest_name);
    std::string stem = p.stem().string(), ext = p.extension().string();
    if (1 + tag.size() + ext.size() > NAME_MAX) ext.clear();
    const std::size_t room = NAME_MAX - 1 - tag.size() - ext.size();
    if (stem.size() > room) stem.resize(room);
    return "." + stem + tag + ext;
}

// The names temp_name_for(dest_name) gives: "." + the same (shortened) stem + ".tmp-", 12
// characters of [a-z2-7], the same extension. Made once per sweep (temp_name_for draws a token).
struct TempNameShape {
    static constexpr std::size_t kToken = 12;
    std::string head, tail;  // before and after the token
    explicit TempNameShape(const std::string& dest_name)
    {
        const std::string model = temp_name_for(dest_name);
        const std::size_t token = model.find(".tmp-", 1) + 5;
        head = model.substr(0, token);
        tail = model.substr(token + kToken);
    }
    bool matches(const std::string& name) const
    {
        if (name.size() != head.size() + kToken + tail.size()) return false;
        if (name.compare(0, head.size(), head) != 0) return false;
        if (name.compare(head.size() + kToken, std::string::npos, tail) != 0) return false;
        for (std::size_t i = head.size(); i < head.size() + kToken; ++i)
            if (!((name[i] >= 'a' && name[i] <= 'z') || (name[i] >= '2' && name[i] <= '7')))
                return false;
        return true;
    }
};

// Removes the named temporaries of `dest_name` in the folder that an interrupted run left
// (kill -9, a crash, power loss: only the fall-back without O_TMPFILE leaves any): regular files
// of this user with one link, of exactly the shape temp_name_for() gives, untouched for
// kStaleSeconds — a live writer writes to its temporary all along and renames it within seconds.
// Never follows a link (fstatat AT_SYMLINK_NOFOLLOW, unlinkat in the folder's descriptor).
constexpr std::time_t kStaleSeconds = 3600;

std::size_t sweep_stale_temporaries(int dirfd, const std::string& dest_name)
{
    const int fd = ::openat(dirfd, ".", O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd < 0) return 0;
    DIR* d = ::fdopendir(fd);
    if (!d) {
        ::close(fd);
        return 0;
    }
    const TempNameShape shape(dest_name);
    std::vector<std::string> stale;
    const std::time_t now = std::time(nullptr);
    while (const dirent* e = ::readdir(d)) {
        const std::string name = e->d_name;
        if (!shape.matches(name)) continue;
        struct stat st {};
        if (::fstatat(dirfd, name.c_str(), &st, AT_SYMLINK_NOFOLLOW) != 0) continue;
        if (!S_ISREG(st.st_mode) || st.st_uid != ::geteuid() || st.st_nlink != 1) continue;
        if (now - st.st_mtime < kStaleSeconds) continue;
        stale.push_back(name);
    }
    ::closedir(d);
    std::size_t removed = 0;
    for (const std::string& name : stale) removed += ::unlinkat(dirfd, name.c_str(), 0) == 0;
    return removed;
}

bool proc_fd_available()
{
    static const bool ok = ::access("/proc/self/fd", X_OK) == 0;
    return ok;
}

bool tmpfile_allowed()
{
    static const bool ok = [] {
        const char* v = std::getenv("FACERELIGHT_NO_TMPFILE");
        return !(v && *v && std::strcmp(v, "0") != 0) && proc_fd_available();
    }();
    return ok;
}

// The mode a file created by open(…, 0666) gets: 0666 minus the umask. The temporary is made
// 0600 (so that a writer reopening it through /proc/self/fd can write, whatever the umask) and
// given this mode before it is renamed.
mode_t final_mode()
{
    static const mode_t mode = [] {
        std::FILE* f = std::fopen("/proc/self/status", "r");
        unsigned mask = 022;
        bool found = false;
        if (f) {
            char line[256];
            while (!found && std::fgets(line, sizeof line, f))
                found = std::sscanf(line, "Umask: %o", &mask) == 1;
            std::fclose(f);
        }
        if (!found) {  // kernels before 4.7: read it by setting it (at first use only)
            const mode_t old = ::umask(022);
            ::umask(old);
            mask = old;
        }
        return mode_t(0666 & ~mask);
    }();
    return mode;
}

std::string proc_path(int fd)
{
    return "/proc/self/fd/" + std::to_string(fd);
}

}  // namespace

namespace detail {

AtomicFile::AtomicFile(const std::string& dest) : m_dest(dest)
{
    const fs::path p(dest);
    m_dest_name = p.filename().string();
    const std::string dir = p.has_parent_path() ? p.parent_path().string() : std::string(".");
    auto refuse = [&](const std::string& why) { throw Error("cannot write " + dest + ": " + why); };
    if (m_dest_name.empty() || m_dest_name == "." || m_dest_name == "..") refuse("not a file name");
    struct stat st {};
    if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) refuse("no folder " + dir);
    if (::stat(dest.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) refuse("is a folder");
    // A symbolic link is replaced (never written through); a device node or a FIFO never is.
    if (::lstat(dest.c_str(), &st) == 0 && !S_ISREG(st.st_mode) && !S_ISLNK(st.st_mode))
        refuse("it exists and is not a regular file (a device, FIFO or socket): not replaced");
    m_dirfd = ::open(dir.c_str(), O_PATH | O_DIRECTORY | O_CLOEXEC);
    if (m_dirfd < 0) refuse(std::strerror(errno));

    if (tmpfile_allowed()) {
        m_fd = ::openat(m_dirfd, ".", O_TMPFILE | O_RDWR | O_CLOEXEC, 0600);
        // Not supported by this file system (or kernel): fall back to a named temporary.
        if (m_fd < 0 && errno != EOPNOTSUPP && errno != EISDIR && errno != EINVAL) {
            const int e = errno;
            discard();
            refuse(std::strerror(e));
        }
    }
    for (int attempt = 0; m_fd < 0; ++attempt) {
        const std::string name = temp_name_for(m_dest_name);
        int e = 0;
        {
            FatalSignalsBlocked blocked;
            const int slot = reserve_slot(m_dirfd, name);
            m_fd = ::openat(m_dirfd, name.c_str(),
                            O_RDWR | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0600);
            e = errno;
            set_slot(slot, m_fd >= 0 ? 2 : 0);
            if (m_fd >= 0) {
                m_temp_name = name;
                m_slot = slot;
                m_named_from_start = true;
            }
        }
        if (m_fd < 0 && (e != EEXIST || attempt > 100)) {
            discard();
            refuse(std::strerror(e));
        }
    }
    m_open_path = proc_fd_available() ? proc_path(m_fd) : (fs::path(dir) / m_temp_name).string();
}

AtomicFile::~AtomicFile()
{
    if (!m_committed) discard();
}

void AtomicFile::discard() noexcept
{
    {
        FatalSignalsBlocked blocked;
        set_slot(m_slot, 1);
        if (!m_temp_name.empty() && m_dirfd >= 0) ::unlinkat(m_dirfd, m_temp_name.c_str(), 0);
        set_slot(m_slot, 0);
    }
    m_slot = -1;
    m_temp_name.clear();
    if (m_fd >= 0) ::close(m_fd);
    if (m_dirfd >= 0) ::close(m_dirfd);
    m_fd = m_dirfd = -1;
}

void AtomicFile::fail(const std::string& why)
{
    discard();
    throw Error("cannot write " + m_dest + ": " + why);
}

void AtomicFile::write(const char* data, std::size_t size)
{
    while (size > 0) {
        const ssize_t n = ::write(m_fd, data, size);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) fail(n < 0 ? std::strerror(errno) : "write error");
        data += n;
        size -= std::size_t(n);
    }
}

void AtomicFile::commit()
{
    if (::fchmod(m_fd, final_mode()) != 0) fail(std::strerror(errno));
    if (m_temp_name.empty()) {
        // Unnamed: link it under a fresh name (linkat never replaces an existing entry).
        for (int attempt = 0;; ++attempt) {
            const std::string name = temp_name_for(m_dest_name);
            int e = 0;
            {
                FatalSignalsBlocked blocked;
                const int slot = reserve_slot(m_dirfd, name);
                const bool linked = ::linkat(AT_FDCWD, proc_path(m_fd).c_str(), m_dirfd,
                                             name.c_str(), AT_SYMLINK_FOLLOW) == 0;
                e = errno;
                set_slot(slot, linked ? 2 : 0);
                if (linked) {
                    m_temp_name = name;
                    m_slot = slot;
                }
            }
            if (!m_temp_name.empty()) break;
            if (e != EEXIST || attempt > 100) fail(std::strerror(e));
        }
    }
    // close() reports write errors some file systems (NFS) defer until then.
    const int fd = m_fd;
    m_fd = -1;
    if (::close(fd) != 0) fail(std::strerror(errno));
    {
        // Busy while renaming: a handler on another thread waits, then finds the slot free
        // (renamed: the output is complete) or named (the rename failed: it is removed).
        FatalSignalsBlocked blocked;
        set_slot(m_slot, 1);
        const bool renamed =
            ::renameat(m_dirfd, m_temp_name.c_str(), m_dirfd, m_dest_name.c_str()) == 0;
        const int e = errno;
        set_slot(m_slot, renamed ? 0 : 2);
        if (!renamed) fail(std::strerror(e));
    }
    m_slot = -1;
    m_temp_name.clear();
    m_committed = true;
    // Only where this file system made us name the temporary: where O_TMPFILE works, a killed
    // run leaves nothing, and a write does not pay for reading the folder.
    if (m_named_from_start) m_swept = sweep_stale_temporaries(m_dirfd, m_dest_name);
    ::close(m_dirfd);
    m_dirfd = -1;
}

}  // namespace detail

void install_signal_cleanup()
{
    static const bool installed = [] {
        for (int sig : kFatalSignals) {
            struct sigaction old {};
            if (::sigaction(sig, nullptr, &old) != 0) continue;
            // Keep what the caller chose: an ignored signal (nohup) or a handler of its own.
            if ((old.sa_flags & SA_SIGINFO) || old.sa_handler != SIG_DFL) continue;
            struct sigaction sa {};
            sa.sa_handler = remove_temporaries_and_die;
            sigemptyset(&sa.sa_mask);
            sa.sa_flags = SA_RESETHAND;
            ::sigaction(sig, &sa, nullptr);
        }
        return true;
    }();
    (void)installed;
}

}  // namespace facerelight
