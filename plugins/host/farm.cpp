#include "farm.h"

#include "sequence.h"

#include <facerelight/error.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace facerelight::host {
namespace {

std::string shell_quote(const std::string& s)
{
    std::string q = "'";
    for (char c : s) {
        if (c == '\'')
            q += "'\\''";
        else
            q += c;
    }
    return q + "'";
}

// Runs a command, returns its stdout; status in *status.
std::string capture(const std::string& cmd, int* status)
{
    std::string out;
    FILE* p = popen((cmd + " 2>&1").c_str(), "r");
    if (!p) throw Error("cannot run " + cmd);
    char buf[4096];
    std::size_t n;
    while ((n = fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    const int st = pclose(p);
    if (status) *status = WIFEXITED(st) ? WEXITSTATUS(st) : 128;
    return out;
}

std::string trim(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' ' || s.back() == '\r')) s.pop_back();
    return s;
}

std::string self_exe()
{
    std::error_code ec;
    const fs::path p = fs::read_symlink("/proc/self/exe", ec);
    if (ec) throw Error("--farm: cannot find this program's path");
    return p.string();
}

// The sequence of the command line, as every task will plan it (sequence.h).
struct Job {
    SequencePlan plan;
    /// Output paths of every iteration (the -o steps with their frames substituted).
    std::vector<std::vector<std::string>> outputs;
};

Job plan_job(const CommandLine& cl)
{
    Job j;
    j.plan = plan_sequence(cl.globals, cl.steps);
    if (!j.plan.is_sequence())
        throw Error(
            "--farm needs a sequence: --frames RANGE, or an input with a frame pattern "
            "(plate.#.exr) that matches files");
    bool writes = false;
    for (const auto& s : cl.steps) writes = writes || s.kind == Step::Kind::Write;
    if (!writes) throw Error("--farm: the command line writes nothing (no -o)");
    for (std::size_t i = 0; i < j.plan.frames.size(); ++i) {
        std::vector<std::string> out;
        for (const auto& s : steps_at(cl.steps, j.plan, i))
            if (s.kind == Step::Kind::Write) out.push_back(s.args[0]);
        j.outputs.push_back(std::move(out));
    }
    return j;
}

// "frame N ok" / "frame N failed: reason" lines of a task log.
void parse_task_log(const std::string& path, std::map<int, std::string>& status)
{
    std::ifstream in(path);
    std::string line;
    while (std::getline(in, line)) {
        int f = 0;
        char word[16] = {0};
        if (std::sscanf(line.c_str(), "frame %d %15s", &f, word) != 2) continue;
        const std::string w = word;
        if (w == "ok")
            status[f] = "ok";
        else if (w.rfind("failed", 0) == 0) {
            const auto colon = line.find("failed:");
            status[f] = colon == std::string::npos ? "failed" : trim(line.substr(colon + 8));
        }
    }
}

// JobState of each array task from `scontrol show job JOBID` (one record per task).
std::map<int, std::string> task_states(const std::string& job)
{
    int st = 0;
    const std::string out = capture("scontrol -o show job " + job, &st);
    std::map<int, std::string> states;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        const auto t = line.find("ArrayTaskId=");
        const auto s = line.find("JobState=");
        if (t == std::string::npos || s == std::string::npos) continue;
        const int task = std::atoi(line.c_str() + t + 12);
        std::string state = line.substr(s + 9, line.find(' ', s) - s - 9);
        const auto r = line.find("Reason=");
        if (r != std::string::npos && state != "COMPLETED")
            state += " " + line.substr(r, line.find(' ', r) - r);
        states[task] = state;
    }
    return states;
}

}  // namespace

std::vector<std::vector<int>> chunk_frames(const std::vector<int>& frames, int chunk)
{
    if (chunk < 1) chunk = 1;
    std::vector<std::vector<int>> out;
    for (std::size_t i = 0; i < frames.size(); i += std::size_t(chunk))
        out.emplace_back(frames.begin() + long(i),
                         frames.begin() + long(std::min(frames.size(), i + std::size_t(chunk))));
    return out;
}

int run_farm(const CommandLine& cl)
{
    const auto& fo = cl.globals.farm_options;
    auto opt = [&](const char* k, const std::string& d) {
        auto it = fo.find(k);
        return it == fo.end() ? d : it->second;
    };
    char* end = nullptr;
    const std::string chunk_s = opt("chunk", "1");
    const long chunk = std::strtol(chunk_s.c_str(), &end, 10);
    if (chunk_s.empty() || *end || chunk < 1 || chunk > 100000)
        throw Error("--farm:chunk=" + chunk_s + " is not a positive number of frames");
    const bool wait = opt("wait", "1") != "0";

    const Job job_plan = plan_job(cl);
    const std::vector<int>& frames = job_plan.plan.frames;
    const std::size_t n = frames.size();
    std::vector<std::pair<std::size_t, std::size_t>> chunks;  // [first, end) iterations
    for (std::size_t i = 0; i < n; i += std::size_t(chunk))
        chunks.emplace_back(i, std::min(n, i + std::size_t(chunk)));

    // The job folder holds the script, the chunk list and the task logs (on shared storage on a
    // real cluster, as the outputs are).
    const auto stamp = std::chrono::system_clock::now().time_since_epoch().count();
    const fs::path dir = fs::absolute(".facerelight-farm") /
                         ("job-" + std::to_string(stamp) + "-" + std::to_string(::getpid()));
    fs::create_directories(dir);
    {
        std::ofstream f(dir / "chunks.txt");
        for (const auto& [first, end] : chunks) f << first << ":" << end << ":" << n << "\n";
    }
    const fs::path script = dir / "task.sh";
    {
        std::ofstream f(script);
        f << "#!/bin/bash\n"
             "# facerelight farm task: runs one chunk of frames of the command line below.\n"
             "set -u\n"
             "slice=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" "
          << shell_quote((dir / "chunks.txt").string())
          << ")\n"
             "exec "
          << shell_quote(self_exe()) << " --farm-task --farm-slice \"$slice\"";
        for (const auto& a : cl.farm_args) f << " " << shell_quote(a);
        f << "\n";
    }
    fs::permissions(script, fs::perms::owner_all, fs::perm_options::add);

    std::string cmd = "sbatch --parsable --job-name=facerelight --chdir=" +
                      shell_quote(fs::current_path().string()) + " --array=0-" +
                      std::to_string(chunks.size() - 1) +
                      " --output=" + shell_quote((dir / "task-%a.log").string());
    if (!opt("partition", "").empty()) cmd += " --partition=" + shell_quote(opt("partition", ""));
    if (!opt("time", "").empty()) cmd += " --time=" + shell_quote(opt("time", ""));
    if (!opt("cpus", "").empty()) cmd += " --cpus-per-task=" + shell_quote(opt("cpus", ""));
    cmd += " " + shell_quote(script.string());
    int st = 0;
    const std::string out = trim(capture(cmd, &st));
    if (st != 0) throw Error("--farm: sbatch failed: " + out.substr(0, out.find('\n')));
    const std::string job = out.substr(0, out.find(';'));
    std::fprintf(stderr,
                 "facerelight: submitted Slurm job %s: %zu frames in %zu tasks (logs in %s)\n",
                 job.c_str(), n, chunks.size(), dir.c_str());
    if (!wait) {
        std::printf("%s\n", job.c_str());
        return 0;
    }

    for (;;) {
        const std::string q = trim(capture("squeue -h -j " + job + " -o %T", &st));
        if (st != 0 && q.find("Invalid job id") == std::string::npos)
            throw Error("--farm: squeue failed: " + q.substr(0, q.find('\n')));
        if (q.empty() || q.find("Invalid job id") != std::string::npos) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }

    const auto states = task_states(job);
    std::size_t failed = 0;
    for (std::size_t t = 0; t < chunks.size(); ++t) {
        std::map<int, std::string> status;
        parse_task_log((dir / ("task-" + std::to_string(t) + ".log")).string(), status);
        auto it = states.find(int(t));
        const std::string state = it == states.end() ? "unknown" : it->second;
        for (std::size_t i = chunks[t].first; i < chunks[t].second; ++i) {
            const int f = frames[i];
            bool written = true;
            for (const auto& o : job_plan.outputs[i]) {
                std::error_code ec;
                written = written && fs::exists(o, ec);
            }
            std::string line;
            auto s = status.find(f);
            if (s != status.end() && s->second == "ok" && written) {
                line = "ok";
            } else if (s != status.end() && s->second != "ok") {
                line = "failed: " + s->second;
            } else if (!written) {
                line = "failed: no output written (task " + std::to_string(t) + " " + state + ")";
            } else {
                line = "failed: task " + std::to_string(t) + " " + state;
            }
            if (line != "ok") ++failed;
            std::printf("frame %d %s\n", f, line.c_str());
        }
    }
    std::fflush(stdout);
    if (failed) {
        std::fprintf(stderr, "facerelight: error: %zu of %zu frames failed (Slurm job %s)\n",
                     failed, n, job.c_str());
        return 1;
    }
    return 0;
}

}  // namespace facerelight::host
