#include "run/calibrate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>

#include <omp.h>

#include <Eigen/Dense>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <ceres/ceres.h>

#include "core/error.hpp"
#include "io/files.hpp"
#include "run/concurrent.hpp"
#include "run/summary.hpp"

namespace celldry {
namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

std::vector<std::string> split_commas(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(trim(field));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

/// A finite number that is the whole of `text`, or nullopt.
std::optional<double> number(const std::string& text) {
  const auto v = parse_number<double>(text);
  if (!v || !std::isfinite(*v)) return std::nullopt;
  return v;
}

const std::vector<Quantity>& data_quantities() {
  static const std::vector<Quantity> q = {Quantity::area_ratio, Quantity::diameter_ratio, Quantity::perimeter_ratio,
                                          Quantity::roundness_ratio, Quantity::volume_ratio};
  return q;
}

std::string allowed_columns() {
  std::string s = "x_over_x0";
  for (const Quantity q : data_quantities()) s += fmt::format(", {0}, {0}_sd", quantity_name(q));
  return s;
}
}  // namespace

std::vector<double> CalibrationData::states() const {
  std::vector<double> xs;
  for (const auto& v : values) xs.push_back(v.x_over_x0);
  return with_fresh_first(xs);
}

CalibrationData parse_calibration_data(const std::string& text, const std::string& path) {
  CalibrationData d;
  d.path = path;
  std::istringstream is(text);
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  int x_col = -1;
  std::map<int, std::pair<Quantity, bool>> cols;  // column -> quantity, is its sd
  bool any_sd = false, any_without = false;
  int first_without = 0;
  while (std::getline(is, line)) {
    ++line_no;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split_commas(t);
    if (header.empty()) {
      header = fields;
      for (std::size_t c = 0; c < header.size(); ++c) {
        const std::string& name = header[c];
        if (name == "x_over_x0") {
          x_col = static_cast<int>(c);
          continue;
        }
        bool known = false;
        for (const Quantity q : data_quantities()) {
          if (name == quantity_name(q)) cols[static_cast<int>(c)] = {q, false}, known = true;
          if (name == std::string(quantity_name(q)) + "_sd") cols[static_cast<int>(c)] = {q, true}, known = true;
        }
        if (!known)
          throw InputError(fmt::format("{}:{}: column {} '{}' is not known; allowed: {}", path, line_no, c + 1, name,
                                       allowed_columns()));
      }
      if (x_col < 0) throw InputError(fmt::format("{}:{}: no column x_over_x0; allowed columns: {}", path, line_no, allowed_columns()));
      bool any_value = false;
      for (const auto& [c, q] : cols) {
        if (!q.second) any_value = true;
        if (q.second) {
          const std::string value_name = quantity_name(q.first);
          if (std::find(header.begin(), header.end(), value_name) == header.end())
            throw InputError(fmt::format("{}:{}: column '{}' has no column '{}' to be the uncertainty of", path, line_no,
                                         header[static_cast<std::size_t>(c)], value_name));
        }
      }
      if (!any_value)
        throw InputError(fmt::format("{}:{}: no measured column; allowed: any of area_ratio, diameter_ratio, "
                                     "perimeter_ratio, roundness_ratio, volume_ratio",
                                     path, line_no));
      continue;
    }
    if (fields.size() != header.size())
      throw InputError(fmt::format("{}:{}: {} values, the header has {} columns", path, line_no, fields.size(), header.size()));
    const auto x = number(fields[static_cast<std::size_t>(x_col)]);
    if (!x)
      throw InputError(fmt::format("{}:{}: column {} x_over_x0 = '{}' is not a number", path, line_no, x_col + 1,
                                   fields[static_cast<std::size_t>(x_col)]));
    if (!(*x > 0 && *x <= 1))
      throw InputError(fmt::format("{}:{}: column {} x_over_x0 = {:g} is not allowed; allowed: 0 < X/X0 <= 1", path,
                                   line_no, x_col + 1, *x));
    std::map<Quantity, double> values, sds;
    for (const auto& [c, q] : cols) {
      const std::string& f = fields[static_cast<std::size_t>(c)];
      if (f.empty()) continue;  // not measured at this state
      const auto v = number(f);
      if (!v)
        throw InputError(fmt::format("{}:{}: column {} {} = '{}' is not a number", path, line_no, c + 1,
                                     header[static_cast<std::size_t>(c)], f));
      if (!(*v > 0))
        throw InputError(fmt::format("{}:{}: column {} {} = {:g} is not allowed; allowed: a positive {}", path, line_no,
                                     c + 1, header[static_cast<std::size_t>(c)], *v,
                                     q.second ? "uncertainty" : "ratio"));
      (q.second ? sds : values)[q.first] = *v;
    }
    for (const auto& [q, sd] : sds)
      if (!values.count(q))
        throw InputError(fmt::format("{}:{}: {}_sd = {:g} is given without {}", path, line_no, quantity_name(q), sd,
                                     quantity_name(q)));
    for (const auto& [q, v] : values) {
      CalibrationData::Value e;
      e.x_over_x0 = *x;
      e.quantity = q;
      e.value = v;
      e.sd = sds.count(q) ? sds[q] : 0.0;
      e.line = line_no;
      (e.sd > 0 ? any_sd : any_without) = true;
      if (e.sd == 0 && !first_without) first_without = line_no;
      d.values.push_back(e);
    }
  }
  if (header.empty()) throw InputError(fmt::format("{}: no header line; allowed columns: {}", path, allowed_columns()));
  if (d.values.empty()) throw InputError(fmt::format("{}: no measured values", path));
  if (any_sd && any_without)
    throw InputError(fmt::format("{}:{}: a value without its uncertainty while others have one; allowed: an "
                                 "uncertainty for every value, or for none",
                                 path, first_without));
  d.weighted = any_sd;
  return d;
}

CalibrationData read_calibration_data(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(fmt::format("--data {}: cannot open the file; allowed: a CSV file of measured ratios", path));
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_calibration_data(ss.str(), path);
}

std::vector<FitKey> parse_fit_keys(const Params& p, const std::vector<std::string>& keys,
                                   const std::vector<std::string>& bounds) {
  if (keys.empty()) throw InputError("--fit: no key; allowed: one or more real-valued keys of 'celldry schema'");
  std::vector<FitKey> fit;
  for (const auto& k : keys) {
    const ParamSpec* s = &require_real_key(k, "--fit");
    for (const auto& f : fit)
      if (f.key == k) throw InputError(fmt::format("--fit: '{}' is given twice", k));
    FitKey f;
    f.key = k;
    f.start = s->get_real(p);
    const double a = f.start / 2, b = f.start * 2;
    f.lower = std::max(std::min(a, b), s->min);
    f.upper = std::min(std::max(a, b), s->max);
    if (f.start == 0) f.lower = s->min, f.upper = s->max;
    fit.push_back(f);
  }
  for (const auto& b : bounds) {
    const auto eq = b.find('='), colon = b.find(':', eq == std::string::npos ? 0 : eq);
    if (eq == std::string::npos || colon == std::string::npos)
      throw InputError(fmt::format("--bounds: '{}' is not allowed; allowed: key=lower:upper", b));
    const std::string key = b.substr(0, eq);
    const auto lo = number(b.substr(eq + 1, colon - eq - 1)), hi = number(b.substr(colon + 1));
    if (!lo || !hi) throw InputError(fmt::format("--bounds: '{}': the bounds are not numbers; allowed: key=lower:upper", b));
    auto it = std::find_if(fit.begin(), fit.end(), [&](const FitKey& f) { return f.key == key; });
    if (it == fit.end())
      throw InputError(fmt::format("--bounds: '{}' is not a key of --fit; allowed: bounds for the fitted keys", key));
    const ParamSpec* s = find_spec(key);
    if (!(*lo < *hi)) throw InputError(fmt::format("--bounds: '{}': lower {:g} is not below upper {:g}", b, *lo, *hi));
    if (!out_of_bounds(*s, *lo).empty() || !out_of_bounds(*s, *hi).empty())
      throw InputError(fmt::format("--bounds: '{}' reaches outside the key's allowed range ({})", b, allowed_text(*s)));
    it->lower = *lo;
    it->upper = *hi;
  }
  for (const auto& f : fit)
    if (!(f.start >= f.lower && f.start <= f.upper))
      throw InputError(fmt::format("--bounds: {} = [{:g}, {:g}] excludes the start value {:g}; allowed: bounds around "
                                   "the start (set the start with --set {}=...)",
                                   f.key, f.lower, f.upper, f.start, f.key));
  return fit;
}

std::string preset_toml(const Params& p, const std::string& comment) {
  std::string out;
  std::istringstream is(comment);
  std::string line;
  while (std::getline(is, line)) out += "# " + line + "\n";
  const nlohmann::json j = params_to_json(p);
  std::map<std::string, std::vector<std::pair<std::string, std::string>>> sections;
  std::vector<std::pair<std::string, std::string>> top;
  for (const auto& s : parameter_table()) {
    const auto dot = s.key.find('.');
    const std::string value = j.at(s.key).dump();  // JSON numbers, strings and booleans are TOML too
    if (dot == std::string::npos)
      top.emplace_back(s.key, value);
    else
      sections[s.key.substr(0, dot)].emplace_back(s.key.substr(dot + 1), value);
  }
  for (const auto& [k, v] : top) out += fmt::format("{} = {}\n", k, v);
  for (const auto& [name, entries] : sections) {
    out += fmt::format("\n[{}]\n", name);
    for (const auto& [k, v] : entries) out += fmt::format("{} = {}\n", k, v);
  }
  return out;
}

namespace {

struct Evaluation {
  std::vector<double> model;  // per data value
  std::vector<double> r;      // residuals (model - data), over sd where weighted
  double chi2 = 0;
  std::string folder;
};

/// The residuals of the fit as Ceres sees them, in the scaled keys x (x_j = v_j / scale_j). Where
/// Ceres asks for the Jacobian, the 2k points of its central differences (one-sided at a bound)
/// are evaluated together, up to `jobs` series at once: they are independent series.
class SeriesResiduals final : public ceres::CostFunction {
 public:
  using Many = std::function<std::vector<std::optional<Evaluation>>(const std::vector<std::vector<double>>& xs)>;
  SeriesResiduals(int k, int n, Many many, double step, std::vector<double> lower, std::vector<double> upper)
      : many_(std::move(many)), step_(step), lower_(std::move(lower)), upper_(std::move(upper)) {
    mutable_parameter_block_sizes()->push_back(k);
    set_num_residuals(n);
  }
  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const std::size_t k = lower_.size();
    const std::vector<double> x(parameters[0], parameters[0] + k);
    std::vector<std::vector<double>> points = {x};
    std::vector<double> lo(k), hi(k);
    const bool jac = jacobians && jacobians[0];
    if (jac)
      for (std::size_t j = 0; j < k; ++j) {
        const double h = step_ * std::max(std::abs(x[j]), 1e-3);
        lo[j] = std::max(lower_[j], x[j] - h);
        hi[j] = std::min(upper_[j], x[j] + h);
        points.push_back(x), points.back()[j] = lo[j];
        points.push_back(x), points.back()[j] = hi[j];
      }
    const auto e = many_(points);
    for (const auto& one : e)
      if (!one) return false;  // a failed series: Ceres rejects the step
    std::copy(e[0]->r.begin(), e[0]->r.end(), residuals);
    if (jac) {
      const std::size_t n = e[0]->r.size();
      for (std::size_t j = 0; j < k; ++j)
        for (std::size_t i = 0; i < n; ++i)  // row-major n x k
          jacobians[0][i * k + j] = (e[2 + 2 * j]->r[i] - e[1 + 2 * j]->r[i]) / (hi[j] - lo[j]);
    }
    return true;
  }

 private:
  Many many_;
  double step_;
  std::vector<double> lower_, upper_;
};

}  // namespace

CalibrationResult run_calibration(const Params& p, const CalibrationData& data, const CalibrationOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::size_t k = opt.fit.size();
  const std::size_t n = data.values.size();
  const std::vector<double> xs = data.states();
  // series run side by side (up to opt.jobs), each one state after another on its share of the threads
  SeriesRunner runner(opt.out_dir, opt.log, opt.progress, 1);
  const auto params_at = [&](const std::vector<double>& v) {
    Params q = p;
    for (std::size_t i = 0; i < k; ++i) set_study_key(q, opt.fit[i].key, v[i]);
    validate(q, "calibrate");
    return q;
  };
  const auto describe = [&](const std::vector<double>& v) {
    std::string at;
    for (std::size_t j = 0; j < k; ++j) at += fmt::format("{}{} = {:.9g}", j ? ", " : "", opt.fit[j].key, v[j]);
    return at;
  };
  /// One evaluation; throws NumericalFailure naming the state that failed.
  const auto evaluate = [&](const std::vector<double>& v) {
    const Params q = params_at(v);
    const SeriesResult& s = runner.run(q, opt.resolution, xs);
    Evaluation e;
    e.folder = runner.folder(q, opt.resolution, xs);
    for (std::size_t i = 0; i < s.states.size(); ++i)
      if (!s.states[i].ok())
        throw NumericalFailure(s.states[i].outcome.stop_reason,
                               fmt::format("calibrate: the state X/X0 = {:g} at {} did not reach a steady state ({}: "
                                           "{}); its files are in {}",
                                           s.states[i].x_over_x0, describe(v), s.states[i].outcome.stop_reason,
                                           s.states[i].outcome.message, e.folder));
    for (const auto& d : data.values) {
      const auto at = std::find(xs.begin(), xs.end(), d.x_over_x0) - xs.begin();
      const double m = quantity_at(s, static_cast<std::size_t>(at), d.quantity);
      e.model.push_back(m);
      const double r = (m - d.value) / (data.weighted ? d.sd : 1.0);
      e.r.push_back(r);
      e.chi2 += r * r;
    }
    return e;
  };

  // The fit is a nonlinear least-squares problem: Ceres's Levenberg-Marquardt within the bounds,
  // with the Jacobian by central differences. It works on x_j = v_j / scale_j (scale: |start|, or
  // the bounds' width for a start of 0), so that the relative difference step is a step of the same
  // relative size for keys of any magnitude.
  std::vector<double> scale(k), xlo(k), xhi(k);
  for (std::size_t j = 0; j < k; ++j) {
    scale[j] = opt.fit[j].start != 0 ? std::abs(opt.fit[j].start) : opt.fit[j].upper - opt.fit[j].lower;
    xlo[j] = opt.fit[j].lower / scale[j];
    xhi[j] = opt.fit[j].upper / scale[j];
  }
  const auto to_value = [&](const std::vector<double>& x) {
    std::vector<double> v(k);
    for (std::size_t j = 0; j < k; ++j) v[j] = std::clamp(x[j] * scale[j], opt.fit[j].lower, opt.fit[j].upper);
    return v;
  };
  CalibrationResult res;
  std::vector<nlohmann::json> history;
  std::string failure;  // the last evaluation that did not reach its steady states
  std::mutex record;    // history, failure, counts and the log, from the concurrent evaluations
  const SeriesResiduals::Many many = [&](const std::vector<std::vector<double>>& points) {
    std::vector<std::optional<Evaluation>> out(points.size());
    const int jobs = std::min(static_cast<int>(points.size()), std::max(1, opt.jobs));
    for_each_concurrently(static_cast<int>(points.size()), jobs, omp_get_max_threads(), [&](int i) {
      const std::vector<double> v = to_value(points[static_cast<std::size_t>(i)]);
      try {
        Evaluation e = evaluate(v);
        const std::lock_guard<std::mutex> lock(record);
        ++res.evaluations;
        history.push_back({{"values", v}, {"chi2", e.chi2}});
        if (opt.log) opt.log(fmt::format("calibrate: evaluation {}: {}: chi2 = {:.6g}", res.evaluations, describe(v), e.chi2));
        out[static_cast<std::size_t>(i)] = std::move(e);
      } catch (const NumericalFailure& e) {
        // a failed evaluation is a step the solver rejects (it shrinks its trust region)
        const std::lock_guard<std::mutex> lock(record);
        ++res.evaluations;
        failure = e.what();
        if (opt.log) opt.log(fmt::format("calibrate: evaluation {}: {}: failed, step rejected: {}", res.evaluations, describe(v), e.what()));
      }
    });
    return out;
  };
  std::vector<double> x(k);
  for (std::size_t j = 0; j < k; ++j) x[j] = opt.fit[j].start / scale[j];
  ceres::Problem problem;
  problem.AddResidualBlock(new SeriesResiduals(static_cast<int>(k), static_cast<int>(n), many, opt.jacobian_step, xlo, xhi),
                           nullptr, x.data());
  for (std::size_t j = 0; j < k; ++j) {
    problem.SetParameterLowerBound(x.data(), static_cast<int>(j), xlo[j]);
    problem.SetParameterUpperBound(x.data(), static_cast<int>(j), xhi[j]);
  }
  ceres::Solver::Options so;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.parameter_tolerance = opt.x_tolerance;
  so.function_tolerance = 1e-6;  // a relative change of chi2 this small: at the model's noise floor
  so.gradient_tolerance = 1e-14;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  so.num_threads = 1;  // the evaluations are parallel themselves
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  res.iterations = static_cast<int>(summary.iterations.size()) - 1;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE: res.stop_reason = "converged"; break;
    case ceres::NO_CONVERGENCE: res.stop_reason = "iteration_limit"; break;
    default: res.stop_reason = "failed"; break;
  }
  res.solver_message = summary.message;
  if (summary.termination_type != ceres::CONVERGENCE && summary.termination_type != ceres::NO_CONVERGENCE)
    throw NumericalFailure("calibration", fmt::format("calibrate: the solver stopped: {}{}", summary.message,
                                                      failure.empty() ? "" : "; last failed evaluation: " + failure));
  res.best = to_value(x);
  const Params fitted_params = params_at(res.best);
  const Evaluation best = evaluate(res.best);
  res.model = best.model;
  res.chi2 = best.chi2;
  res.best_folder = best.folder;
  for (std::size_t i = 0; i < n; ++i) res.residuals.push_back(best.model[i] - data.values[i].value);
  res.dof = static_cast<int>(n) - static_cast<int>(k);

  // The uncertainty: the covariance (J^T J)^-1 of the residuals' Jacobian at the optimum, in the
  // scaled keys (well conditioned), times the measurements' variance: 1 for weighted residuals,
  // chi2 / dof (the residuals' own scatter) for unweighted ones; C_v = S C_x S, S = diag(scale).
  std::vector<double> r0(n);
  std::vector<double> jac(n * k);
  double* jac_ptr = jac.data();
  const double* x_ptr = x.data();
  const SeriesResiduals at_best(static_cast<int>(k), static_cast<int>(n), many, opt.jacobian_step, xlo, xhi);
  res.sd.assign(k, kNaN);
  res.covariance.assign(k, std::vector<double>(k, kNaN));
  if (!at_best.Evaluate(&x_ptr, r0.data(), &jac_ptr)) {
    res.message = "the uncertainty is not determined: a series of the Jacobian failed (" + failure + ")";
  } else {
    Eigen::MatrixXd J(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(k));
    for (std::size_t i = 0; i < n; ++i)
      for (std::size_t j = 0; j < k; ++j) J(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = jac[i * k + j];
    const Eigen::MatrixXd JtJ = J.transpose() * J;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(JtJ);
    const double smax = svd.singularValues()(0);
    const double smin = svd.singularValues()(static_cast<Eigen::Index>(k) - 1);
    const double variance = data.weighted ? 1.0 : (res.dof > 0 ? res.chi2 / res.dof : kNaN);
    if (!(smax > 0 && smin > 1e-12 * smax)) {
      res.message = "the uncertainty is not determined: the data do not separate the fitted keys (singular Jacobian)";
    } else if (!std::isfinite(variance)) {
      res.message = "the uncertainty is not determined: as many fitted keys as unweighted values";
    } else {
      Eigen::VectorXd S(static_cast<Eigen::Index>(k));
      for (std::size_t j = 0; j < k; ++j) S(static_cast<Eigen::Index>(j)) = scale[j];
      const Eigen::MatrixXd C = S.asDiagonal() * JtJ.inverse() * S.asDiagonal() * variance;
      for (std::size_t i = 0; i < k; ++i) {
        res.sd[i] = std::sqrt(C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(i)));
        for (std::size_t j = 0; j < k; ++j)
          res.covariance[i][j] = C(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j));
      }
    }
  }

  // the fitted model's curve for the figure: every tenth of X/X0 and the data's states
  std::vector<double> curve = xs;
  for (int i = 9; i >= 1; --i) curve.push_back(i / 10.0);
  curve = with_fresh_first(curve);
  std::sort(curve.begin() + 1, curve.end(), std::greater<>());
  runner.run(fitted_params, opt.resolution, curve);
  res.curve_folder = runner.folder(fitted_params, opt.resolution, curve);
  res.series_run = runner.series_run();
  res.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // the files
  std::string fit_text;
  for (std::size_t i = 0; i < k; ++i)
    fit_text += fmt::format("{}{} = {:.6g} +- {:.2g}{}", i ? ", " : "", opt.fit[i].key, res.best[i], res.sd[i],
                            find_spec(opt.fit[i].key)->unit == "-" ? "" : " " + find_spec(opt.fit[i].key)->unit);
  std::string csv = fmt::format(
      "# celldry {} calibration, cell {} at {} resolution, data {}; fitted {}; chi2 = {:.6g} ({} values, {} dof{}); "
      "model = the fitted model's value, residual = model - measured\n",
      version_string(), p.cell_name, to_string(opt.resolution), data.path, fit_text, res.chi2, n, res.dof,
      data.weighted ? ", weighted by the uncertainties" : ", unweighted");
  csv += provenance_comment(fitted_params);
  csv += "line,x_over_x0,quantity,measured,measured_sd,model,residual\n";
  for (std::size_t i = 0; i < n; ++i) {
    const auto& d = data.values[i];
    csv += fmt::format("{},{:g},{},{:.6f},{},{:.6f},{:+.6f}\n", d.line, d.x_over_x0, quantity_name(d.quantity), d.value,
                       d.sd > 0 ? fmt::format("{:.6f}", d.sd) : "", res.model[i], res.residuals[i]);
  }
  write_file_atomic((fs::path(opt.out_dir) / "calibration.csv").string(), csv);

  nlohmann::json j;
  j["celldry_version"] = version_string();
  j["seed"] = p.seed;
  j["cell"] = p.cell_name;
  j["resolution"] = to_string(opt.resolution);
  j["data"] = data.path;
  j["weighted"] = data.weighted;
  j["optimiser"] = "Ceres Levenberg-Marquardt, central-difference Jacobian";
  j["solver_message"] = res.solver_message;
  j["iterations"] = res.iterations;
  j["stop_reason"] = res.stop_reason;
  j["evaluations"] = res.evaluations;
  j["series_run"] = res.series_run;
  j["chi2"] = res.chi2;
  j["dof"] = res.dof;
  j["uncertainty_note"] = res.message;
  j["wall_time_s"] = res.wall_time;
  j["fitted_series"] = fs::relative(res.best_folder, opt.out_dir).string();
  j["curve_series"] = fs::relative(res.curve_folder, opt.out_dir).string();
  for (std::size_t i = 0; i < k; ++i) {
    nlohmann::json f;
    f["key"] = opt.fit[i].key;
    f["unit"] = find_spec(opt.fit[i].key)->unit;
    f["start"] = opt.fit[i].start;
    f["lower"] = opt.fit[i].lower;
    f["upper"] = opt.fit[i].upper;
    f["value"] = res.best[i];
    f["sd"] = std::isfinite(res.sd[i]) ? nlohmann::json(res.sd[i]) : nlohmann::json();
    j["fit"].push_back(f);
  }
  nlohmann::json cov = nlohmann::json::array();
  for (const auto& row : res.covariance) {
    nlohmann::json r = nlohmann::json::array();
    for (const double c : row) r.push_back(std::isfinite(c) ? nlohmann::json(c) : nlohmann::json());
    cov.push_back(r);
  }
  j["covariance"] = cov;
  j["history"] = history;
  j["parameters"] = params_to_json(fitted_params);
  write_file_atomic((fs::path(opt.out_dir) / "calibration.json").string(), j.dump(2) + "\n");

  Params fitted = fitted_params;
  fitted.cell_name = opt.preset_name.empty() ? p.cell_name + "-fitted" : opt.preset_name;
  std::string provenance = fmt::format(
      "{}: a preset fitted by celldry {} calibrate from {} ({} resolution)\n"
      "data: {} ({} values{})\n"
      "fit: {}\n"
      "chi2 = {:.6g} with {} degrees of freedom; residuals (model - measured) per value in calibration.csv:\n",
      fitted.cell_name, version_string(), p.cell_name, to_string(opt.resolution), data.path, n,
      data.weighted ? ", weighted by their uncertainties" : "", fit_text, res.chi2, res.dof);
  for (std::size_t i = 0; i < n; ++i)
    provenance += fmt::format("  X/X0 = {:g} {}: measured {:.4f}, model {:.4f}, residual {:+.4f}\n",
                              data.values[i].x_over_x0, quantity_name(data.values[i].quantity), data.values[i].value,
                              res.model[i], res.residuals[i]);
  write_file_atomic((fs::path(opt.out_dir) / (fitted.cell_name + ".toml")).string(), preset_toml(fitted, provenance));
  return res;
}

}  // namespace celldry
