// --farm[:chunk=N][:partition=P][:wait=0|1] slurm: the same command line as a Slurm array job
// (DESIGN §6). Each array task takes a chunk of consecutive frames of the frame list and runs
// this same binary on them with --farm-task (every frame of the chunk is attempted; the task
// exits non-zero if any failed). The submitter waits by default, then prints one line per frame,
// "frame N ok" or "frame N failed: reason", from the task logs, the outputs and `scontrol`.
#pragma once

#include "command_line.h"

#include <string>
#include <vector>

namespace facerelight::host {

/// Consecutive chunks of at most `chunk` frames.
std::vector<std::vector<int>> chunk_frames(const std::vector<int>& frames, int chunk);

/// Submits (and by default waits for) the job. Returns the process exit status.
int run_farm(const CommandLine& cl);

}  // namespace facerelight::host
