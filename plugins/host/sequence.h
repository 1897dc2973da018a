// How the frames of a sequence map onto the values of a command line (DESIGN §6), by oiiotool's
// rules (frames.h): every argument and option value with a frame pattern takes, at iteration i,
// the i-th frame of its own list (an embedded range "plate.1-10#.exr", or — without --frames —
// the files on disk that match an input's pattern), else the i-th frame of the run's list.
#pragma once

#include "command_line.h"

#include <map>
#include <string>
#include <vector>

namespace facerelight::host {

struct SequencePlan {
    /// The run's frames, one per iteration: --frames, else the list of the first input (or value
    /// with an embedded range) that has a pattern. Empty: the command line is not a sequence,
    /// and patterns are literal text.
    std::vector<int> frames;
    /// Lists of their own, per step: of positional arguments (by index) and option values.
    std::vector<std::map<std::size_t, std::vector<int>>> arg_frames;
    std::vector<std::map<std::string, std::vector<int>>> option_frames;

    bool is_sequence() const { return !frames.empty(); }
};

/// Plans the sequence of `steps` under `globals` (--frames). Throws Error when an input pattern
/// matches no file or when lists differ in length (as oiiotool: "not all sequence
/// specifications matched").
SequencePlan plan_sequence(const GlobalOptions& globals, const std::vector<Step>& steps);

/// The steps of iteration `i`: every pattern replaced by its frame.
std::vector<Step> steps_at(const std::vector<Step>& steps, const SequencePlan& plan, std::size_t i);

}  // namespace facerelight::host
