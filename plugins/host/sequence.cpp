#include "sequence.h"

#include "frames.h"

#include <facerelight/error.h>

namespace facerelight::host {
namespace {

struct Candidate {
    std::string value;
    std::vector<int> frames;
};

}  // namespace

SequencePlan plan_sequence(const GlobalOptions& globals, const std::vector<Step>& steps)
{
    SequencePlan plan;
    plan.arg_frames.resize(steps.size());
    plan.option_frames.resize(steps.size());
    const bool given = !globals.frames.empty();
    if (given) plan.frames = parse_frame_range(globals.frames);

    // Own lists: embedded ranges anywhere; without --frames, the files an input pattern matches.
    // The other patterned values follow the run's list.
    std::vector<Candidate> own;
    bool followers = false;
    auto own_list = [&](const std::string& value, bool is_input) -> bool {
        const auto p = find_frame_pattern(value);
        if (!p) return false;
        if (!p->range.empty()) {
            own.push_back({value, parse_frame_range(p->range)});
            return true;
        }
        if (is_input && !given) {
            std::vector<int> found = scan_frames(value);
            if (found.empty()) throw Error("no files match the sequence " + value);
            own.push_back({value, std::move(found)});
            return true;
        }
        followers = true;
        return false;
    };
    for (std::size_t s = 0; s < steps.size(); ++s) {
        const Step& st = steps[s];
        for (std::size_t a = 0; a < st.args.size(); ++a)
            if (own_list(st.args[a], st.kind == Step::Kind::Read))
                plan.arg_frames[s][a] = own.back().frames;
        for (const auto& [k, v] : st.options)
            if (own_list(v, false)) plan.option_frames[s][k] = own.back().frames;
    }
    // As oiiotool: the iterations are those of the values' lists; --frames gives the list of the
    // values without one of their own (when every value has its own, the first one's counts).
    if (!own.empty() && (!given || !followers)) plan.frames = own.front().frames;
    if (!plan.is_sequence()) {
        plan.arg_frames.assign(steps.size(), {});
        plan.option_frames.assign(steps.size(), {});
        return plan;
    }
    const bool by_frames = given && followers;
    const std::string first =
        by_frames || own.empty() ? "--frames " + globals.frames : own.front().value;
    for (const Candidate& c : own)
        if (c.frames.size() != plan.frames.size())
            throw Error("not all sequence specifications matched: " + first + " (" +
                        std::to_string(plan.frames.size()) + " frames) vs. " + c.value + " (" +
                        std::to_string(c.frames.size()) + " frames)");
    return plan;
}

std::vector<Step> steps_at(const std::vector<Step>& steps, const SequencePlan& plan, std::size_t i)
{
    std::vector<Step> out = steps;
    if (!plan.is_sequence()) return out;
    const int run_frame = plan.frames.at(i);
    for (std::size_t s = 0; s < out.size(); ++s) {
        Step& st = out[s];
        for (std::size_t a = 0; a < st.args.size(); ++a) {
            auto it = plan.arg_frames[s].find(a);
            st.args[a] = substitute_frame(
                st.args[a], it == plan.arg_frames[s].end() ? run_frame : it->second[i]);
        }
        for (auto& [k, v] : st.options) {
            auto it = plan.option_frames[s].find(k);
            v = substitute_frame(v, it == plan.option_frames[s].end() ? run_frame : it->second[i]);
        }
    }
    return out;
}

}  // namespace facerelight::host
