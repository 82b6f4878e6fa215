// Calibration (docs/calibration.md): the parameters of a cell fitted to measured shape ratios against
// X/X0 by nonlinear least squares (Ceres's Levenberg-Marquardt within bounds, the Jacobian by
// central differences), each evaluation a series of steady states; uncertainties from the
// Jacobian of the residuals at the optimum.
#pragma once
#include <string>
#include <vector>

#include "run/study.hpp"

namespace celldry {

/// Measured shape ratios: a CSV file with a column x_over_x0 and any of area_ratio,
/// diameter_ratio, perimeter_ratio, roundness_ratio and volume_ratio, each optionally with its
/// standard uncertainty in <name>_sd. Lines starting with '#' are comments; an empty cell is a
/// value not measured at that state.
struct CalibrationData {
  struct Value {
    double x_over_x0 = 1;
    Quantity quantity = Quantity::diameter_ratio;
    double value = 0;
    double sd = 0;  // 0: not given
    int line = 0;   // in the file
  };
  std::string path;
  std::vector<Value> values;
  bool weighted = false;  // every value has its uncertainty
  std::vector<double> states() const;  // the distinct X/X0 values, fresh first
};
/// Reads and checks a data file; InputError naming the file, line and column otherwise.
CalibrationData read_calibration_data(const std::string& path);
CalibrationData parse_calibration_data(const std::string& text, const std::string& path);

struct FitKey {
  std::string key;
  double start = 0, lower = 0, upper = 0;  // file units
};
/// The keys to fit and their bounds from `--fit` and `--bounds key=lo:hi,...`. A key without bounds
/// gets [start/2, 2 start] clipped to its schema bounds. InputError for a key that does not exist
/// or is not real-valued, and for bounds that are malformed, outside the schema's or exclude the
/// start.
std::vector<FitKey> parse_fit_keys(const Params& p, const std::vector<std::string>& keys,
                                   const std::vector<std::string>& bounds);

struct CalibrationOptions {
  Resolution resolution = Resolution::Paper;
  std::vector<FitKey> fit;
  std::string out_dir = "celldry-calibration";
  std::string preset_name;  // cell.name of the fitted preset (default <cell>-fitted)
  double x_tolerance = 1e-4;  // the solver's relative tolerance on the fitted values (its step norm)
  int max_iterations = 20;    // Levenberg-Marquardt iterations (each 1 + 2 k evaluations or fewer)
  double jacobian_step = 0.01;  // relative step of the central differences (solver and uncertainty)
  int jobs = 1;  // series run at once (the Jacobian's points), sharing omp_get_max_threads() threads
  LogFn log;
  ProgressFn progress;
};

struct CalibrationResult {
  std::vector<double> best;        // fitted values, file units
  std::vector<double> sd;          // their standard uncertainties (NaN where not determined)
  std::vector<std::vector<double>> covariance;
  std::vector<double> model;       // the model's value at each data value, at the optimum
  std::vector<double> residuals;   // model - data (unweighted)
  double chi2 = 0;                 // sum of squared residuals, each over its sd where weighted
  int dof = 0;                     // values - fitted keys
  int evaluations = 0;             // residual evaluations by the solver
  int iterations = 0;              // its iterations
  int series_run = 0;              // series actually run (the rest were loaded or repeated)
  std::string stop_reason;         // converged or iteration_limit
  std::string solver_message;      // Ceres's
  bool ok = true;                  // every evaluation reached its steady states
  std::string message;             // why not ok
  std::string best_folder;         // the fitted series at the data's states (runs/<hash>)
  std::string curve_folder;        // the fitted series at every tenth of X/X0 too (the figure's curve)
  double wall_time = 0;
};

/// Fits opt.fit to `data` starting from `p` and writes DIR/calibration.csv (per data value),
/// DIR/calibration.json (the fit, its uncertainty, the optimiser's record) and DIR/<name>.toml
/// (the fitted preset, with the data file, the fit and the residual as provenance). Throws
/// NumericalFailure when an evaluation fails (its state named).
CalibrationResult run_calibration(const Params& p, const CalibrationData& data, const CalibrationOptions& opt);

/// A preset file holding every key of `p` (file units), headed by `comment` lines.
std::string preset_toml(const Params& p, const std::string& comment);

}  // namespace celldry
