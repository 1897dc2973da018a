// --farm[:chunk=N][:partition=P][:wait=0|1][:time=T][:cpus=C] slurm: the same command line as a
// Slurm array job (DESIGN §6). The submitter plans the sequence (sequence.h) and gives each array
// task a chunk of consecutive iterations of the frame list; the task runs this same binary on
// the same command line with --farm-task --farm-slice FIRST:END:COUNT (it plans the sequence
// again, checks it has COUNT frames, and attempts every frame of its chunk, exiting non-zero if
// any failed; with --preroll N it first evaluates, without writing, the N frames before its
// chunk). The submitter waits by default, then prints one line per frame, "frame N ok" or
// "frame N failed: reason", from the task logs, the outputs and `scontrol`.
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
