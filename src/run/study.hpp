// Studies that run many series of one cell to say how far its numbers can be trusted
// (docs/convergence.md, docs/calibration.md): resolution convergence and parameter sensitivity.
// Calibration, which uses the same series runner, is in run/calibrate.hpp.
#pragma once
#include <condition_variable>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "run/paper.hpp"

namespace celldry {

/// One number the studies read off a series at a dryness state.
enum class Quantity { area_ratio, diameter_ratio, perimeter_ratio, roundness_ratio, volume_ratio, mce };
const char* quantity_name(Quantity q);  // the series.csv column
/// The quantity's value at state `k` of `r` (NaN where the state or the fresh state failed).
double quantity_at(const SeriesResult& r, std::size_t k, Quantity q);

/// Runs series of one cell for a study and keeps them: each in DIR/runs/<key>/ (the files of
/// `celldry series`), where <key> is a hash of the resolved parameters, the resolution and the
/// states, so that a study run again, or an evaluation asked twice, loads the finished states
/// instead of running them (the checkpoints refuse any other configuration). run() may be called
/// from several threads at once: different series run side by side, the same one once.
class SeriesRunner {
 public:
  SeriesRunner(std::string dir, LogFn log, ProgressFn progress, int jobs);
  /// The series of `p` at `res` through `states` (1 is added first if absent).
  const SeriesResult& run(const Params& p, Resolution res, const std::vector<double>& states);
  /// The folder run() uses for these arguments.
  std::string folder(const Params& p, Resolution res, const std::vector<double>& states) const;
  /// The series that ran at least one state (the others were loaded from their folders).
  int series_run() const { return runs_; }

 private:
  std::string dir_;
  LogFn log_;
  ProgressFn progress_;
  int jobs_;
  int runs_ = 0;
  std::mutex mutex_;  // done_, running_ and runs_
  std::condition_variable finished_;
  std::map<std::string, SeriesResult> done_;  // node-based: references to its entries stay valid
  std::set<std::string> running_;
};

/// Sets `key` (file units) in `p`. Where p is at the paper's turgor equilibrium (Pi0 = -P_T0),
/// setting cell.turgor_kpa or cell.osmotic_potential_kpa moves the other with it, so that the
/// cell stays there (without the mirror boundary no other Pi0 is allowed).
void set_study_key(Params& p, const std::string& key, double value);

/// The states with the fresh one first (the series' order of the studies' files).
std::vector<double> with_fresh_first(const std::vector<double>& states);

// ---- resolution convergence ----

/// A level of `convergence`: the wall-particle count, from a number or a name: "coarse"
/// (numerics.coarse_n_wall), "paper" (cell.n_wall) or "2x" (twice the paper's linear resolution,
/// 4 cell.n_wall).
int parse_level(const std::string& text, const Params& p);
/// The distinct levels of `texts` (parse_level), ascending; InputError for fewer than two.
std::vector<int> parse_levels(const std::vector<std::string>& texts, const Params& p);

/// A Richardson estimate of the converged value of one quantity from its values on the three
/// finest levels, at spacings h proportional to 1/sqrt(n_wall).
struct Richardson {
  bool ok = false;
  double value = 0;  // the extrapolated value
  double order = 0;  // the observed order p in f(h) = f0 + C h^p
  std::string note;  // why there is no estimate (ok = false)
};
/// Solves (f1 - f2) / (f2 - f3) = (h1^p - h2^p) / (h2^p - h3^p) for p in [0.1, 10] by bisection
/// (h1 > h2 > h3), then f0 = f3 + (f3 - f2) h3^p / (h2^p - h3^p). No estimate where the changes
/// alternate in sign (no monotone convergence), vanish, or need an order outside that range.
Richardson richardson(const std::vector<double>& h, const std::vector<double>& f);

struct ConvergenceOptions {
  std::vector<int> levels;  // wall-particle counts, ascending
  std::vector<double> states = {1.0, 0.1};
  std::string out_dir = "celldry-convergence";
  int jobs = 1;  // dried states of a level run at once
  bool resume = true;
  LogFn log;
  ProgressFn progress;
};

struct ConvergenceLevel {
  int n_wall = 0, n_fluid = 0;
  double h0 = 0;  // [m]
  SeriesResult series;
};

struct ConvergenceResult {
  std::vector<double> states;  // fresh first
  std::vector<ConvergenceLevel> levels;
  double wall_time = 0;
  bool all_ok() const;
};

/// Runs the series of `p` at every level (DIR/level_<n_wall>/, the files of `celldry series`) and
/// writes DIR/convergence.csv and DIR/richardson.csv.
ConvergenceResult run_convergence(const Params& p, const ConvergenceOptions& opt);
std::string convergence_csv(const ConvergenceResult& r, const Params& p);
std::string richardson_csv(const ConvergenceResult& r, const Params& p);

// ---- sensitivity ----

/// The keys `sensitivity` perturbs by default: the cell's physical parameters that are not zero.
std::vector<std::string> default_sensitivity_keys(const Params& p);

/// The schema's entry of `key`; InputError (prefixed by `source`) where it is not a key, or not a
/// real-valued one (the keys a study can scale or fit).
const ParamSpec& require_real_key(const std::string& key, const std::string& source);

/// Checks that `key` names a real-valued parameter of the schema that can be scaled by (1 +- step)
/// within its bounds; InputError naming the key, its value and what is allowed otherwise.
void check_relative_step(const Params& p, const std::string& key, double step, const std::string& source);

struct SensitivityOptions {
  Resolution resolution = Resolution::Paper;
  std::vector<std::string> keys;  // empty: default_sensitivity_keys
  double step = 0.05;             // relative step of each key, central differences
  std::vector<double> states = {1.0, 0.1};
  std::string out_dir = "celldry-sensitivity";
  int jobs = 1;  // series run at once (the base and 2 per key), sharing omp_get_max_threads() threads
  LogFn log;
  ProgressFn progress;
};

struct SensitivityEntry {
  std::string key;
  double value = 0;           // the base value (file units)
  double minus = 0, plus = 0;  // the perturbed values
  /// per state (fresh excluded) and quantity (diameter_ratio, volume_ratio): the values at the
  /// base, minus and plus, and the elasticity (y+ - y-) / (2 step y0)
  struct At {
    double x_over_x0 = 0;
    Quantity quantity = Quantity::diameter_ratio;
    double base = 0, at_minus = 0, at_plus = 0, elasticity = 0;
  };
  std::vector<At> at;
  bool ok = true;  // every series of this key reached its steady states
};

struct SensitivityResult {
  std::vector<SensitivityEntry> entries;
  double wall_time = 0;
  int series_run = 0;
  bool base_ok = true;
};

/// Runs the base series and two per key (central differences) through SeriesRunner in
/// DIR/runs/, up to opt.jobs at once, and writes DIR/sensitivity.csv. The results are the same
/// for any opt.jobs.
SensitivityResult run_sensitivity(const Params& p, const SensitivityOptions& opt);
std::string sensitivity_csv(const SensitivityResult& r, const Params& p, const SensitivityOptions& opt);

}  // namespace celldry
