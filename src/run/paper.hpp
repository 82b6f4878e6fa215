// The written products of a series and of the paper replication: per-state summaries, series.csv,
// table3.csv and report.md. Every file is written atomically; a failed state is recorded, not lost.
#pragma once
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "run/compress.hpp"
#include "run/series.hpp"

namespace celldry {

/// Where and how a series writes its files.
struct SeriesOutput {
  std::string dir;
  LogFn log;
  ProgressFn progress;
  SeriesHooks hooks;      // called before the writer's own hooks
  std::int64_t dump_every = 0;  // trajectory frame every N steps (0: final snapshots only)
  std::int64_t checkpoint_every = 50000;  // steps between checkpoints of a running state (0: none)
  bool resume = true;  // skip states finished in DIR earlier and continue an interrupted one
  int jobs = 1;  // dried states run at once, sharing the threads (run_series)
  TaskPool* pool = nullptr;  // or: the dried states as items of this pool (run_series; `jobs` unused)
  int pool_priority = 0;
};

/// Where each state of a series keeps its files, and which states write a trajectory.
struct StateFolders {
  std::function<std::string(double x_over_x0)> dir_for;
  std::function<bool(double x_over_x0)> with_trajectory;  // empty: every state (with dump_every > 0)
};

/// Runs a series with the per-state files of `out` in `folders`: final.{xyz,data,vtp,pvd}, crash
/// snapshots after a failure, trajectories (out.dump_every), checkpoints and resuming. Writes no
/// summaries; `out.dir` is not used.
SeriesResult run_series_with_files(const Model& model, const State& initial, const std::vector<double>& states,
                                   const SeriesOutput& out, const StateFolders& folders);

/// Runs the series of one cell and writes DIR/series.csv and DIR/state_<X>/: summary.json,
/// history.csv, final.{xyz,data,vtp,pvd}, final.ckpt (and crash_* after a numerical failure).
SeriesResult write_series(const Params& p, Resolution res, const std::vector<double>& states, const SeriesOutput& out);

std::string state_dir_name(double x_over_x0);

/// A dried state's ratios to the fresh state: the projected metrics (mean over the views, and
/// their spread over the views relative to the fresh mean), the wall's volume and area, and its
/// MCE; all NaN (ok = false) unless both states are steady.
struct Ratios {
  bool ok = false;
  double A = NAN, D = NAN, P = NAN, R = NAN, V = NAN, S = NAN, mce = NAN;
  double dA = NAN, dD = NAN, dP = NAN, dR = NAN;
};
Ratios ratios(const StateResult& fresh, const StateResult& st);

/// The paper's Table 3 at X/X0 = 0.1 (docs/model.md, section 11).
struct Table3Row {
  const char* cell;
  double A, D, P, R;
};
const std::vector<Table3Row>& paper_table3();

struct PaperOptions {
  Resolution resolution = Resolution::Paper;
  std::vector<std::string> sets;          // applied to all four cells
  std::vector<double> states = {1.0, 0.9, 0.7, 0.5, 0.3, 0.1};
  std::string out_dir = "celldry-paper";
  /// Re-run fresh + X/X0 = 0.1 of every cell under the main alternative readings of docs/model.md, section 12
  /// at `alternatives_resolution` and report how the result moves.
  bool alternatives = true;
  Resolution alternatives_resolution = Resolution::Coarse;
  std::vector<std::string> alternative_cells;  // cells re-run under the alternatives (empty: all four)
  /// Also dry every cell by water loss (procedure.drying = water_loss with water_loss_sets(): the
  /// summed density, the packed fluid and the mirror boundary) at `alternatives_resolution` through
  /// `water_loss_states`, in DIR/water_loss/<cell>, and report it beside the paper model
  /// (docs/model.md 4.9).
  bool water_loss = false;
  std::vector<double> water_loss_states = {1.0, 0.98, 0.96, 0.95, 0.9, 0.7, 0.5, 0.3, 0.1};
  /// Also dry a tissue block (`tissue_blocks` cells of each of `tissue_cells`, the tissue.* keys
  /// of `sets`) at `alternatives_resolution` through `states`, in DIR/tissue/<cell>, and report
  /// it beside the single cell (docs/model.md 14).
  bool tissue = false;
  std::vector<std::string> tissue_cells = {"apple", "potato"};
  std::array<int, 3> tissue_blocks = {2, 2, 2};
  /// Also press `compress_cell` between two plates (the compression.* keys of `sets`: by default
  /// undrained, to strain 0.3 in 6 steps) at `alternatives_resolution`, from each of
  /// `compress_states`, and a fresh tissue block of it (`tissue_blocks` cells; the tissue.* keys of
  /// `sets`), in DIR/compression/<test>, and report the force, pressure and F = P A per step
  /// (docs/model.md 15).
  bool compress = false;
  std::string compress_cell = "apple";
  std::vector<double> compress_states = {1.0, 0.5, 0.1};
  bool compress_tissue = true;
  std::int64_t dump_every = 0;
  std::int64_t checkpoint_every = 50000;
  bool resume = true;
  bool link_figures = true;  // report.md links the figures that `celldry plot` draws
  /// States (of any cell, and alternative runs) run at once, sharing omp_get_max_threads() threads
  /// (run/concurrent.hpp: TaskPool, team_sizes); 1: one after the other on all threads. The results are the same
  /// for any value; only the log's order and the wall times differ.
  int jobs = 1;
  LogFn log;
  ProgressFn progress;
};

/// One alternative reading: a label and the --set overrides that select it.
struct Alternative {
  std::string label;
  std::vector<std::string> sets;
};
const std::vector<Alternative>& paper_alternatives();
/// The --set values of the water-loss runs (PaperOptions::water_loss).
const std::vector<std::string>& water_loss_sets();

struct PaperResult {
  std::vector<std::pair<std::string, SeriesResult>> cells;
  /// PaperOptions::water_loss: every cell's water-loss series (its numerical failures are
  /// reported, and do not count against all_ok: docs/model-choices.md, "Drying by water loss")
  std::vector<std::pair<std::string, SeriesResult>> water_loss;
  /// PaperOptions::tissue: every tissue's series (its failures count against all_ok)
  std::vector<std::pair<std::string, SeriesResult>> tissue;
  /// PaperOptions::compress: every test, by its folder's name under DIR/compression (its failures
  /// count against all_ok)
  std::vector<std::pair<std::string, CompressionResult>> compression;
  double wall_time = 0;
  bool all_ok = true;
};

/// Runs the four presets' series and writes DIR/<cell>/..., DIR/table3.csv and DIR/report.md.
PaperResult run_paper(const PaperOptions& opt);

/// The states the paper run holds in memory at once (the memory check's count): every cell's
/// fresh state stays while its dried states run, up to `jobs` at once.
inline int paper_states_held(int jobs) { return static_cast<int>(paper_table3().size()) + jobs; }

}  // namespace celldry
