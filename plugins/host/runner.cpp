#include "runner.h"

#include "frames.h"
#include "sequence.h"

#include <facerelight/error.h>
#include <facerelight/files.h>
#include <facerelight/parallel.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>

namespace fs = std::filesystem;

namespace facerelight::host {
namespace {

std::string one_line(const std::string& s)
{
    return printable(s);
}

// Before any work of a run (of each frame, in a sequence): no output may be one of the inputs,
// whatever its spelling (./in.exr, an absolute path, a symbolic or a hard link): files are
// compared by identity (DESIGN §6).
void refuse_outputs_over_inputs(const std::vector<Step>& steps, const Session& session,
                                const GlobalOptions& globals)
{
    std::vector<std::string> inputs = session.input_paths(), outputs;
    if (!globals.color_config.empty()) inputs.push_back(globals.color_config);
    if (auto it = globals.settings.find("landmark-model"); it != globals.settings.end())
        inputs.push_back(it->second);
    auto add = [&](FileUse use, const std::string& value) {
        if (value.empty() || use == FileUse::None) return;
        (use == FileUse::Input ? inputs : outputs).push_back(value);
    };
    for (const Step& s : steps) {
        if (s.kind != Step::Kind::Command) {
            add(s.kind == Step::Kind::Read ? FileUse::Input : FileUse::Output, s.args[0]);
            continue;
        }
        const CommandSpec& spec = s.command->spec;
        for (std::size_t a = 0; a < s.args.size() && a < spec.arg_files.size(); ++a)
            add(spec.arg_files[a], s.args[a]);
        for (const OptionSpec& o : spec.options)
            if (auto it = s.options.find(o.name); it != s.options.end()) add(o.file, it->second);
    }
    for (const std::string& out : outputs) refuse_overwriting_inputs(out, inputs);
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
          m_last(std::chrono::steady_clock::now())
    {
    }
    /// `worked`: false for a frame skipped without work (--skip-existing), which counts towards
    /// the progress but not towards the frame rate (skipping takes microseconds).
    void done(int frame, const std::string& status, bool worked = true)
    {
        std::lock_guard<std::mutex> lock(m_mutex);
        if (m_status_lines) {
            std::printf("frame %d %s\n", frame, status.c_str());
            std::fflush(stdout);
        }
        ++m_done;
        const auto now = std::chrono::steady_clock::now();
        if (worked) {
            ++m_worked;
            m_work_s += std::chrono::duration<double>(now - m_last).count();
        }
        m_last = now;
        if (m_progress) {
            // The rate of the frames that were processed; the ETA assumes the rest are.
            const double fps = m_worked && m_work_s > 0 ? double(m_worked) / m_work_s : 0.0;
            char rate[64];
            if (fps > 0)
                std::snprintf(rate, sizeof rate, "%.2f fps  ETA %.0f s", fps,
                              double(m_total - m_done) / fps);
            else
                std::snprintf(rate, sizeof rate, "- fps");
            // On a terminal the line is redrawn in place; in a log, one line per frame. The
            // resident size shows whether a long sequence keeps memory flat.
            std::fprintf(stderr, "%sfacerelight: frame %zu/%zu (%d)%s  %s  rss %.1f MB%s",
                         m_tty ? "\r" : "", m_done, m_total, frame, worked ? "" : " skipped", rate,
                         resident_mb(), m_tty && m_done < m_total ? "   " : "\n");
        }
    }

private:
    bool m_status_lines, m_tty, m_progress;
    std::size_t m_total, m_done = 0, m_worked = 0;
    double m_work_s = 0.0;  // time spent on the frames that were processed
    std::chrono::steady_clock::time_point m_last;
    std::mutex m_mutex;
};

// True when the run ends with an image a command made that no -o wrote, and no command wrote a
// file of its own (an option named *-out, as --decompose:identity-out=, names a file it writes;
// a command that pushes nothing, as --savestyle or --styles, is done by then).
bool made_and_dropped(const std::vector<Step>& steps,
                      const std::vector<std::shared_ptr<Image>>& stack,
                      const std::vector<std::weak_ptr<Image>>& read)
{
    const Step* last = nullptr;
    for (const auto& s : steps) {
        if (s.kind == Step::Kind::Write) return false;
        if (s.kind != Step::Kind::Command) continue;
        last = &s;
        for (const auto& [key, value] : s.options)
            if (key.size() > 4 && key.compare(key.size() - 4, 4, "-out") == 0) return false;
    }
    if (!last || !last->command->spec.output || stack.empty()) return false;
    return std::none_of(read.begin(), read.end(),
                        [&](const std::weak_ptr<Image>& r) { return r.lock() == stack.back(); });
}

void warn_nothing_written(const Session& session, const std::vector<Step>& steps)
{
    std::string last;
    for (const auto& s : steps)
        if (s.kind == Step::Kind::Command) last = s.command->spec.name;
    session.warn("nothing was written: the command line has no -o, so the result of --" + last +
                 " is discarded (add -o FILE)");
}

}  // namespace

bool run_steps(Session& session, const std::vector<Step>& steps, const GlobalOptions& globals,
               const FrameInfo& frame)
{
    if (!frame.context) refuse_outputs_over_inputs(steps, session, globals);
    // `read` does not own the images it lists: a command that is the last to hold its input
    // may then reuse its planes (--relight relights in place).
    std::vector<std::shared_ptr<Image>> stack;
    std::vector<std::weak_ptr<Image>> read;
    std::vector<std::string> reads;
    for (const auto& s : steps)
        if (s.kind == Step::Kind::Read) reads.push_back(s.args[0]);
    for (const auto& s : steps) {
        switch (s.kind) {
            case Step::Kind::Read:
                stack.push_back(read_input(session, s, !globals.no_autocc));
                read.push_back(stack.back());
                break;
            case Step::Kind::Write: {
                if (frame.context) break;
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
                CommandContext ctx(session, stack, opts, s.args, frame);
                std::string error;
                if (s.command->invoke(ctx, &error) != 0)
                    throw Error(error.empty() ? "--" + spec.name + " failed" : one_line(error));
                break;
            }
        }
    }
    return !frame.context && made_and_dropped(steps, stack, read);
}

int run_command_line(Session& session, const CommandLine& cl)
{
    const GlobalOptions& g = cl.globals;
    const SequencePlan plan = plan_sequence(g, cl.steps);
    if (!plan.is_sequence()) {
        if (run_steps(session, cl.steps, g)) warn_nothing_written(session, cl.steps);
        return 0;
    }
    const std::vector<int>& frames = plan.frames;
    const std::size_t n = frames.size();
    std::size_t lo = 0, hi = n;
    if (g.farm_slice_count) {
        if (g.farm_slice_count != n)
            throw Error("this farm task's frame list has " + std::to_string(n) +
                        " frames, the submitted job had " + std::to_string(g.farm_slice_count) +
                        " (did the input files change?)");
        lo = g.farm_slice_first;
        hi = g.farm_slice_end;
    }
    const bool parallel = g.parallel_frames > 1 && hi - lo > 1;
    if (parallel && g.preroll > 0)
        throw Error(
            "--preroll needs the frames in order: it cannot be combined with "
            "--parallel-frames");
    FrameReport report(g, hi - lo);
    std::map<std::size_t, std::string> errors;  // by iteration (a list may be 10^6 long)
    std::mutex errors_mutex;
    std::vector<char> failed(n, 0), evaluated(n, 0);
    std::atomic<bool> any_failed{false}, dropped{false};

    auto info = [&](std::size_t i, bool context) {
        FrameInfo f;
        f.sequence = true;
        f.frame = frames[i];
        f.in_order = !parallel;
        f.context = context;
        return f;
    };
    auto run_frame = [&](std::size_t i) {
        const int f = frames[i];
        const std::vector<Step> steps = steps_at(cl.steps, plan, i);
        if (g.skip_existing && outputs_exist(steps)) {
            report.done(f, "ok (exists)", false);
            return;
        }
        // Frames this process has not evaluated before i: evaluated as context, in order.
        for (std::size_t j = i > std::size_t(g.preroll) ? i - std::size_t(g.preroll) : 0; j < i;
             ++j) {
            if (evaluated[j]) continue;
            evaluated[j] = 1;
            try {
                run_steps(session, steps_at(cl.steps, plan, j), g, info(j, true));
            } catch (const Error& e) {
                session.warn("context frame " + std::to_string(frames[j]) +
                             " (--preroll): " + one_line(e.what()));
            }
        }
        evaluated[i] = 1;
        try {
            if (run_steps(session, steps, g, info(i, false))) dropped = true;
            report.done(f, "ok");
        } catch (const Error& e) {
            failed[i] = 1;
            any_failed = true;
            const std::string why = one_line(e.what());
            {
                std::lock_guard<std::mutex> lock(errors_mutex);
                errors[i] = why;
            }
            report.done(f, "failed: " + why);
        }
    };

    if (parallel) {
        // Frames in parallel through the one threading helper; the per-pixel loops inside a
        // frame then run serially on that frame's worker (same results as serial runs).
        const int saved = thread_count();
        set_thread_count(g.parallel_frames);
        parallel_for(std::int64_t(lo), std::int64_t(hi), 1, [&](std::int64_t b, std::int64_t e) {
            for (std::int64_t i = b; i < e; ++i) {
                if (!g.skip_bad_frames && any_failed) return;
                run_frame(std::size_t(i));
            }
        });
        set_thread_count(saved);
    } else {
        for (std::size_t i = lo; i < hi; ++i) {
            run_frame(i);
            if (failed[i] && !g.skip_bad_frames) break;
        }
    }
    if (dropped) warn_nothing_written(session, cl.steps);

    std::size_t nfailed = 0, first = n;
    for (std::size_t i = lo; i < hi; ++i)
        if (failed[i]) {
            ++nfailed;
            if (first == n) first = i;
        }
    if (!nfailed) return 0;
    if (!g.skip_bad_frames)
        throw Error("frame " + std::to_string(frames[first]) + ": " + errors[first]);
    // One line however many failed: runs of frames, at most 20 of them, then a count.
    std::vector<int> list;
    for (std::size_t i = lo; i < hi; ++i)
        if (failed[i]) list.push_back(frames[i]);
    throw Error(std::to_string(nfailed) + " of " + std::to_string(hi - lo) +
                " frames failed: " + summarise_frames(list) + " (first: " + errors[first] + ")");
}

}  // namespace facerelight::host
