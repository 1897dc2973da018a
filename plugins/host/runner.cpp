#include "runner.h"

#include "frames.h"

#include <facerelight/error.h>
#include <facerelight/parallel.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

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

}  // namespace

void run_steps(Session& session, const std::vector<Step>& steps, const GlobalOptions& globals)
{
    std::vector<std::shared_ptr<Image>> stack;
    session.clear_input_paths();
    for (const auto& s : steps)
        if (s.kind == Step::Kind::Read) session.add_input_path(s.args[0]);
    for (const auto& s : steps) {
        switch (s.kind) {
            case Step::Kind::Read:
                stack.push_back(read_input(session, s, !globals.no_autocc));
                break;
            case Step::Kind::Write:
                if (stack.empty()) throw Error("-o " + s.args[0] + ": there is no image to write");
                write_output(session, s, *stack.back());
                break;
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
    const bool progress = g.verbosity >= 2 || (g.verbosity >= 1 && isatty(STDERR_FILENO));
    const bool status_lines = g.farm_task || g.verbosity >= 2;
    std::vector<std::pair<int, std::string>> failed;
    const auto t0 = std::chrono::steady_clock::now();
    std::size_t done = 0;
    for (std::size_t i = 0; i < frames.size(); ++i) {
        const int f = frames[i];
        const std::vector<Step> steps = steps_for_frame(cl.steps, f);
        if (g.skip_existing && outputs_exist(steps)) {
            if (status_lines) std::printf("frame %d ok (exists)\n", f);
            continue;
        }
        session.set_frame(f);
        try {
            run_steps(session, steps, g);
            if (status_lines) std::printf("frame %d ok\n", f);
        } catch (const Error& e) {
            if (status_lines) std::printf("frame %d failed: %s\n", f, one_line(e.what()).c_str());
            if (!g.skip_bad_frames) throw Error("frame " + std::to_string(f) + ": " + e.what());
            failed.emplace_back(f, e.what());
        }
        std::fflush(stdout);
        ++done;
        if (progress) {
            const double s =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            const double fps = s > 0 ? double(done) / s : 0.0;
            const double eta = fps > 0 ? double(frames.size() - i - 1) / fps : 0.0;
            std::fprintf(stderr, "\rfacerelight: frame %zu/%zu (%d)  %.2f fps  ETA %.0f s   ",
                         i + 1, frames.size(), f, fps, eta);
            if (i + 1 == frames.size()) std::fprintf(stderr, "\n");
        }
    }
    session.set_frame(-1);
    if (!failed.empty()) {
        std::string list;
        for (const auto& [f, why] : failed) list += (list.empty() ? "" : ", ") + std::to_string(f);
        throw Error(std::to_string(failed.size()) + " of " + std::to_string(frames.size()) +
                    " frames failed: " + list + " (first: " + one_line(failed[0].second) + ")");
    }
    return 0;
}

}  // namespace facerelight::host
