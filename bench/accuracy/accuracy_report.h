// The outputs of accuracy_sweep: one row per setting, the Pareto fronts, and the files (CSV,
// Markdown tables, gnuplot data and script).
#pragma once

#include "portrait_eval.h"
#include "synthetic_eval.h"
#include "yale_pipeline.h"

#include <string>
#include <vector>

namespace facerelight::accuracy {

struct YaleRow {
    std::string subject;
    yale::PipelineErrors errors;
    double learned = 0;   // learned-light protocol
    double ps_relit = 0;  // the albedo solver alone: PS normals, SH-9 targets (yale_protocol.h)
    yale::StageTimes times;
};

struct SweepRow {
    int index = 0;
    std::string name, knob;
    std::vector<YaleRow> yale;
    SyntheticErrors synthetic;
    PortraitScore portraits;
    bool pareto_yale = false, pareto_synthetic = false;

    double yale_mean(double yale::PipelineErrors::*field) const;
    double yale_relit() const { return yale_mean(&yale::PipelineErrors::relit); }
    double yale_identity() const { return yale_mean(&yale::PipelineErrors::identity); }
    double yale_learned() const;
    double yale_ps_relit() const;
    double relight_ms() const { return yale_mean(&yale::PipelineErrors::relight_ms); }
    /// As measured: a decomposition of a real portrait (mean over the portraits) plus one
    /// relight (median over the Yale targets), ms.
    double measured_ms() const { return portraits.times.total + relight_ms(); }
    /// The time axis (set by charge_times; measured_ms() until then).
    double time_ms() const { return charged_ms > 0 ? charged_ms : measured_ms(); }
    double charged_ms = 0;
};

/// The time axis of each row: the stages its knob can change as measured, the others (which run
/// the same code as the defaults') at the default row's measured time, so that the load of a
/// shared machine on unchanged stages does not move a setting along the axis. A knob of the
/// solver changes the solve; of the fit: fit, raster and solve; of the raster: raster and solve;
/// of the relight: the relight; of detection (and unknown knobs): every stage. The first row must
/// be the defaults.
void charge_times(std::vector<SweepRow>& rows);

/// Marks the rows that no other row beats in both time and error (Yale relit; synthetic relit).
void mark_pareto(std::vector<SweepRow>& rows);

struct ReportContext {
    int repeats = 1, threads = 1, portraits = 0, synthetic_cases = 0;
    std::vector<std::string> case_names;
    double seconds = 0;
};

/// Writes sweep.csv, sweep.md, yale.md, synthetic.md, sweep.dat, sweep_front_yale.dat,
/// sweep_front_synthetic.dat and sweep.gp (which draws accuracy_plot.png) into `dir`.
void write_reports(const std::string& dir, const std::vector<SweepRow>& rows,
                   const ReportContext& context);

}  // namespace facerelight::accuracy
