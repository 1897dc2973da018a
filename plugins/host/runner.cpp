#include "runner.h"

#include "frames.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <mutex>

namespace fs = std::filesystem;

namespace facerelight::host {
namespace {

std::string one_line(std::string s)
{
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

std::vector<Step> steps_for_frame(const std::vector<Step>& steps, int frame)
{
    std::vector<Step> out = steps;
    for (auto& s : out) {
        for (auto& a : s.args) a = substitute_frame(a, frame);
        for (auto& [k, v] : s.options) v = substitute_frame(v, frame);
    }
    return out;
}

bool outputs_exist(const std::vector<Step>& steps)
{
    bool any = false;
    for (const auto& s : steps)
        if (s.kind == Step::Kind::Write) {
            any = true;
            std::error_code ec;
            if (!fs::exists(s.args[0], ec)) return false;
        }
    return any;
}

// VmRSS of this process in MB (Linux /proc/self/status); 0 where unavailable.
double resident_mb()
{
    std::FILE* f = std::fopen("/proc/self/status", "r");
    if (!f) return 0.0;
    char line[256];
    double kb = 0.0;
    while (std::fgets(line, sizeof line, f))
        if (std::sscanf(line, "VmRSS: %lf kB", &kb) == 1) break;
    std::fclose(f);
    return kb / 1024.0;
}

// Frame-by-frame bookkeeping: status lines, progress and failures, in frame-list order.
class FrameReport {
public:
    FrameReport(const GlobalOptions& g, std::size_t total)
        : m_status_lines(g.farm_task || g.verbosity >= 2),
          m_tty(isatty(STDERR_FILENO) != 0),
          m_progress(g.verbosity >= 2 || (g.verbosity >= 1 && m_tty)),
          m_total(total),
          m_t0(std::chrono::steady_clock::now())
    {
    }
    void done(int frame, const std::string& status)
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_status_lines) {
            std::printf("frame %d %s\n", frame, status.c_str());
            std::fflush(stdout);
        }
        ++m_done;
        if (m_progress) {
            const double s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - m_t0).count();
            const double fps = s > 0 ? double(m_done) / s : 0.0;
            const double eta = fps > 0 ? double(m_total - m_done) / fps : 0.0;
            // On a terminal the line is redrawn in place; in a log, one line per frame. The
            // resident size shows whether a long sequence keeps memory flat.
            std::fprintf(stderr,
                         "%sfacerelight: frame %zu/%zu (%d)  %.2f fps  ETA %.0f s  rss %.1f MB%s",
                         m_tty ? "\r" : "", m_done, m_total, frame, fps, eta, resident_mb(),
                         m_tty && m_done < m_total ? "   " : "\n");
        }
    }

private:
    bool m_status_lines, m_tty, m_progress;
    std::size_t m_total, m_done = 0;
    std::chrono::steady_clock::time_point m_t0;
    std::mutex m_mutex;
};

}  // namespace

void run_steps(Session& session, const std::vector<Step>& steps, const GlobalOptions& globals)
{
    std::vector<std::shared_ptr<Image>> stack;
    std::vector<std::string> reads;
    for (const auto& s : steps)
        if (s.kind == Step::Kind::Read) reads.push_back(s.args[0]);
    for (const auto& s : steps) {
        switch (s.kind) {
            case Step::Kind::Read:
                stack.push_back(read_input(session, s, !globals.no_autocc));
                break;
            case Step::Kind::Write: {
                if (stack.empty()) throw Error("-o " + s.args[0] + ": there is no image to write");
                std::vector<std::string> protect = session.input_paths();
                protect.insert(protect.end(), reads.begin(), reads.end());
                write_output(session, s, *stack.back(), protect);
                break;
            }
            case Step::Kind::Command: {
                const CommandSpec& spec = s.command->spec;
                if (int(stack.size()) < spec.inputs)
                    throw Error("--" + spec.name + " needs " + std::to_string(spec.inputs) +
                                " image(s) before it on the command line, found " +
                                std::to_string(stack.size()));
                Options opts(s.options, spec.name);
                CommandContext ctx(session, stack, opts, s.args);
                std::string error;
                if (s.command->invoke(ctx, &error) != 0)
                    throw Error(error.empty() ? "--" + spec.name + " failed" : one_line(error));
                break;
            }
        }
    }
}

int run_command_line(Session& session, const CommandLine& cl)
{
    const GlobalOptions& g = cl.globals;
    if (g.frames.empty()) {
        run_steps(session, cl.steps, g);
        return 0;
    }
    const std::vector<int> frames = parse_frame_range(g.frames);
    FrameReport report(g, frames.size());
    std::vector<std::string> errors(frames.size());
    std::vector<char> failed(frames.size(), 0);

    auto run_frame = [&](std::size_t i) {
        const int f = frames[i];
        const std::vector<Step> steps = steps_for_frame(cl.steps, f);
        if (g.skip_existing && outputs_exist(steps)) {
            report.done(f, "ok (exists)");
            return;
        }
        try {
            run_steps(session, steps, g);
            report.done(f, "ok");
        } catch (const Error& e) {
            failed[i] = 1;
            errors[i] = one_line(e.what());
            report.done(f, "failed: " + errors[i]);
        }
    };

    if (g.parallel_frames > 1 && frames.size() > 1) {
        // Frames in parallel through the one threading helper; the per-pixel loops inside a
        // frame then run serially on that frame's worker (same results as serial runs).
        const std::int64_t n = std::int64_t(frames.size());
        const int saved = thread_count();
        set_thread_count(g.parallel_frames);
        parallel_for(0, n, 1, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
                if (!g.skip_bad_frames) {
                    bool any = false;
                    for (char c : failed) any = any || c;
                    if (any) return;
                }
                run_frame(std::size_t(i));
            }
        });
        set_thread_count(saved);
    } else {
        for (std::size_t i = 0; i < frames.size(); ++i) {
            run_frame(i);
            if (failed[i] && !g.skip_bad_frames) break;
        }
    }

    std::size_t nfailed = 0, first = frames.size();
    for (std::size_t i = 0; i < frames.size(); ++i)
        if (failed[i]) {
            ++nfailed;
            if (first == frames.size()) first = i;
        }
    if (!nfailed) return 0;
    if (!g.skip_bad_frames)
        throw Error("frame " + std::to_string(frames[first]) + ": " + errors[first]);
    std::string list;
    for (std::size_t i = 0; i < frames.size(); ++i)
        if (failed[i]) list += (list.empty() ? "" : ", ") + std::to_string(frames[i]);
    throw Error(std::to_string(nfailed) + " of " + std::to_string(frames.size()) +
                " frames failed: " + list + " (first: " + errors[first] + ")");
}

}  // namespace facerelight::host
