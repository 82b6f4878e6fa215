#include "run/study.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>

#include <omp.h>

#include <fmt/format.h>

#include "core/error.hpp"
#include "io/files.hpp"
#include "run/concurrent.hpp"
#include "run/summary.hpp"

namespace celldry {
namespace fs = std::filesystem;

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// 64-bit FNV-1a: a stable hash of a text (the same on every machine and build).
std::uint64_t fnv1a(const std::string& s) {
  std::uint64_t h = 14695981039346656037ull;
  for (const unsigned char c : s) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

std::string num(double v, int digits = 6) { return std::isfinite(v) ? fmt::format("{:.{}f}", v, digits) : "nan"; }
}  // namespace

const char* quantity_name(Quantity q) {
  switch (q) {
    case Quantity::area_ratio: return "area_ratio";
    case Quantity::diameter_ratio: return "diameter_ratio";
    case Quantity::perimeter_ratio: return "perimeter_ratio";
    case Quantity::roundness_ratio: return "roundness_ratio";
    case Quantity::volume_ratio: return "volume_ratio";
    case Quantity::mce: return "mce";
  }
  return "?";
}

double quantity_at(const SeriesResult& r, std::size_t k, Quantity q) {
  const Ratios x = ratios(r.fresh, r.states.at(k));  // NaN where either state failed
  switch (q) {
    case Quantity::area_ratio: return x.A;
    case Quantity::diameter_ratio: return x.D;
    case Quantity::perimeter_ratio: return x.P;
    case Quantity::roundness_ratio: return x.R;
    case Quantity::volume_ratio: return x.V;
    case Quantity::mce: return x.mce;
  }
  return kNaN;
}

void set_study_key(Params& p, const std::string& key, double value) {
  const bool at_equilibrium = p.osmotic_potential == -p.turgor;
  find_spec(key)->set_real(p, value);
  if (!at_equilibrium) return;
  if (key == "cell.turgor_kpa") p.osmotic_potential = -p.turgor;
  if (key == "cell.osmotic_potential_kpa") p.turgor = -p.osmotic_potential;
}

std::vector<double> with_fresh_first(const std::vector<double>& states) {
  std::vector<double> xs = {1.0};
  for (const double x : states)
    if (x != 1.0 && std::find(xs.begin(), xs.end(), x) == xs.end()) xs.push_back(x);
  return xs;
}

// ---- SeriesRunner ----

SeriesRunner::SeriesRunner(std::string dir, LogFn log, ProgressFn progress, int jobs)
    : dir_(std::move(dir)), log_(std::move(log)), progress_(std::move(progress)), jobs_(std::max(1, jobs)) {}

std::string SeriesRunner::folder(const Params& p, Resolution res, const std::vector<double>& states) const {
  std::string text = params_to_json(p).dump() + "|" + to_string(res);
  for (const double x : with_fresh_first(states)) text += fmt::format("|{:.17g}", x);
  return (fs::path(dir_) / "runs" / fmt::format("{:016x}", fnv1a(text))).string();
}

const SeriesResult& SeriesRunner::run(const Params& p, Resolution res, const std::vector<double>& states) {
  const std::string dir = folder(p, res, states);
  const auto xs = with_fresh_first(states);
  {
    std::unique_lock<std::mutex> lock(mutex_);
    finished_.wait(lock, [&] { return !running_.count(dir); });  // the same series asked by another thread
    if (const auto it = done_.find(dir); it != done_.end()) return it->second;
    running_.insert(dir);
  }
  SeriesOutput out;
  out.dir = dir;
  out.log = log_;
  out.progress = progress_;
  out.jobs = jobs_;
  out.checkpoint_every = 0;  // the finished states are the cache; an interrupted one starts again
  const bool all_there = std::all_of(xs.begin(), xs.end(), [&](double x) {
    return fs::exists(fs::path(dir) / state_dir_name(x) / "final.ckpt");
  });
  SeriesResult r;
  try {
    r = write_series(p, res, xs, out);
  } catch (...) {
    const std::lock_guard<std::mutex> lock(mutex_);
    running_.erase(dir);
    finished_.notify_all();
    throw;
  }
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!all_there) ++runs_;
  running_.erase(dir);
  finished_.notify_all();
  return done_[dir] = std::move(r);
}

// ---- convergence ----

int parse_level(const std::string& text, const Params& p) {
  if (text == "coarse") return p.coarse_n_wall;
  if (text == "paper") return p.n_wall;
  if (text == "2x") return 4 * p.n_wall;
  const auto n = parse_number<long>(text);
  if (!n || *n < 12 || *n > 10000000)
    throw InputError(fmt::format("--levels: '{}' is not allowed; allowed: a wall-particle count from 12 to 1e7, or "
                                 "coarse ({}), paper ({}) or 2x ({})",
                                 text, p.coarse_n_wall, p.n_wall, 4 * p.n_wall));
  return static_cast<int>(*n);
}

std::vector<int> parse_levels(const std::vector<std::string>& texts, const Params& p) {
  std::vector<int> levels;
  for (const auto& t : texts) levels.push_back(parse_level(t, p));
  std::sort(levels.begin(), levels.end());
  levels.erase(std::unique(levels.begin(), levels.end()), levels.end());
  if (levels.size() < 2) {
    std::string given;
    for (const auto& t : texts) given += (given.empty() ? "" : ",") + t;
    throw InputError(fmt::format("--levels = '{}': {} distinct level; allowed: two or more (three for a Richardson "
                                 "estimate)",
                                 given, levels.size()));
  }
  return levels;
}

Richardson richardson(const std::vector<double>& h, const std::vector<double>& f) {
  Richardson r;
  if (h.size() < 3 || f.size() != h.size()) {
    r.note = "needs three levels";
    return r;
  }
  const std::size_t n = h.size();
  const double h1 = h[n - 3], h2 = h[n - 2], h3 = h[n - 1];
  const double f1 = f[n - 3], f2 = f[n - 2], f3 = f[n - 1];
  if (!(std::isfinite(f1) && std::isfinite(f2) && std::isfinite(f3))) {
    r.note = "a level failed";
    return r;
  }
  if (!(h1 > h2 && h2 > h3)) {
    r.note = "levels not distinct";
    return r;
  }
  const double d12 = f1 - f2, d23 = f2 - f3;
  if (d23 == 0 || d12 == 0) {
    r.note = "no change between levels";
    return r;
  }
  const double q = d12 / d23;
  if (q < 0) {
    r.note = "changes alternate in sign (not monotone)";
    return r;
  }
  const auto g = [&](double p) { return (std::pow(h1, p) - std::pow(h2, p)) / (std::pow(h2, p) - std::pow(h3, p)); };
  double lo = 0.1, hi = 10.0;
  if (q < g(lo)) {
    r.note = "observed order below 0.1";
    return r;
  }
  if (q > g(hi)) {
    r.note = "observed order above 10";
    return r;
  }
  for (int it = 0; it < 200 && hi - lo > 1e-12; ++it) {
    const double mid = 0.5 * (lo + hi);
    (g(mid) < q ? lo : hi) = mid;
  }
  r.order = 0.5 * (lo + hi);
  const double a2 = std::pow(h2, r.order), a3 = std::pow(h3, r.order);
  r.value = f3 + (f3 - f2) * a3 / (a2 - a3);
  r.ok = true;
  return r;
}

bool ConvergenceResult::all_ok() const {
  for (const auto& l : levels)
    if (!l.series.all_ok()) return false;
  return true;
}

ConvergenceResult run_convergence(const Params& p, const ConvergenceOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  ConvergenceResult r;
  r.states = with_fresh_first(opt.states);
  for (const int n_wall : opt.levels) {
    const Params q = at_wall_count(p, n_wall);
    if (opt.log)
      opt.log(fmt::format("level {} wall particles: {} fluid particles, h0 = {:.4g} um", n_wall, q.n_fluid,
                          q.smoothing_length * 1e6));
    SeriesOutput out;
    out.dir = (fs::path(opt.out_dir) / fmt::format("level_{}", n_wall)).string();
    out.log = opt.log;
    out.progress = opt.progress;
    out.jobs = opt.jobs;
    out.resume = opt.resume;
    ConvergenceLevel l;
    l.n_wall = n_wall;
    l.n_fluid = q.n_fluid;
    l.h0 = q.smoothing_length;
    l.series = write_series(q, Resolution::Paper, r.states, out);
    r.levels.push_back(std::move(l));
  }
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic((fs::path(opt.out_dir) / "convergence.csv").string(), convergence_csv(r, p));
  write_file_atomic((fs::path(opt.out_dir) / "richardson.csv").string(), richardson_csv(r, p));
  return r;
}

std::string convergence_csv(const ConvergenceResult& r, const Params& p) {
  std::string out = fmt::format(
      "# celldry {} resolution convergence, cell {}; one row per level and state; wall spacing relative to the "
      "paper's (1/sqrt(n_wall / cell.n_wall)); ratios normalised by the same level's fresh state; the series of "
      "each level is in level_<n_wall>/\n",
      version_string(), p.cell_name);
  out += provenance_comment(p);
  out += "n_wall,n_fluid,h0_um,relative_spacing,x_over_x0,steady,stop_reason,area_ratio,diameter_ratio,"
         "perimeter_ratio,roundness_ratio,volume_ratio,mce,steps,wall_time_s\n";
  for (const auto& l : r.levels)
    for (std::size_t k = 0; k < l.series.states.size(); ++k) {
      const StateResult& s = l.series.states[k];
      out += fmt::format("{},{},{:.6g},{:.6f},{:g},{},{},{},{},{},{},{},{},{},{:.2f}\n", l.n_wall, l.n_fluid,
                         l.h0 * 1e6, std::sqrt(static_cast<double>(p.n_wall) / l.n_wall), s.x_over_x0,
                         s.ok() ? "true" : "false", s.outcome.stop_reason,
                         num(quantity_at(l.series, k, Quantity::area_ratio)),
                         num(quantity_at(l.series, k, Quantity::diameter_ratio)),
                         num(quantity_at(l.series, k, Quantity::perimeter_ratio)),
                         num(quantity_at(l.series, k, Quantity::roundness_ratio)),
                         num(quantity_at(l.series, k, Quantity::volume_ratio)), num(quantity_at(l.series, k, Quantity::mce)),
                         s.outcome.steps, s.outcome.wall_time);
    }
  return out;
}

std::string richardson_csv(const ConvergenceResult& r, const Params& p) {
  std::string out = fmt::format(
      "# celldry {} Richardson estimates, cell {}: the converged value of each quantity from its three finest "
      "levels, f(h) = f0 + C h^p with h the wall spacing; finest = the finest level's value, change_last = its "
      "change from the level before; estimate and order empty where the note says why\n",
      version_string(), p.cell_name);
  out += provenance_comment(p);
  out += "x_over_x0,quantity,finest,change_last,estimate,order,note\n";
  std::vector<double> h;
  for (const auto& l : r.levels) h.push_back(1.0 / std::sqrt(static_cast<double>(l.n_wall)));
  for (std::size_t k = 0; k < r.states.size(); ++k)
    for (const Quantity q : {Quantity::area_ratio, Quantity::diameter_ratio, Quantity::perimeter_ratio,
                             Quantity::roundness_ratio, Quantity::volume_ratio, Quantity::mce}) {
      if (r.states[k] == 1.0 && q != Quantity::mce) continue;  // the fresh ratios are 1 by definition
      std::vector<double> f;
      for (const auto& l : r.levels) f.push_back(quantity_at(l.series, k, q));
      const Richardson e = richardson(h, f);
      const double change = f.size() >= 2 ? f[f.size() - 1] - f[f.size() - 2] : kNaN;
      out += fmt::format("{:g},{},{},{},{},{},{}\n", r.states[k], quantity_name(q), num(f.empty() ? kNaN : f.back()),
                         num(change), e.ok ? num(e.value) : "", e.ok ? fmt::format("{:.3f}", e.order) : "",
                         e.ok ? "" : e.note);
    }
  return out;
}

// ---- sensitivity ----

std::vector<std::string> default_sensitivity_keys(const Params& p) {
  // the keys of the drying law in use: the contraction's under the paper's, the held water's and
  // the permeability's (which sets no steady state under the paper's law, but is reported as such)
  const bool water_loss = p.drying == Drying::water_loss;
  std::vector<std::string> keys;
  for (const char* k : {"cell.wall_thickness_um", "cell.shear_modulus_mpa", "cell.turgor_kpa"}) keys.emplace_back(k);
  if (water_loss) {
    for (const char* k : {"cell.dry_matter_fraction", "cell.dry_matter_density_kg_m3", "wall.hygro_shrinkage"})
      keys.emplace_back(k);
  } else {
    for (const char* k : {"cell.contraction_a", "cell.contraction_b", "wall.contraction_stiffness_n_per_m",
                          "fluid.permeability_m_per_pa_s"})
      keys.emplace_back(k);
  }
  for (const char* k : {"fluid.compression_modulus_mpa", "wall.bending_stiffness"}) keys.emplace_back(k);
  std::erase_if(keys, [&](const std::string& k) { return find_spec(k)->get_real(p) == 0.0; });
  return keys;
}

const ParamSpec& require_real_key(const std::string& key, const std::string& source) {
  const ParamSpec* s = find_spec(key);
  if (!s)
    throw InputError(fmt::format("{}: '{}' is not a configuration key; allowed: a key of 'celldry schema'", source, key));
  if (s->kind != ParamSpec::Kind::Real)
    throw InputError(fmt::format("{}: '{}' is not a real-valued key; allowed: a key with a continuous value "
                                 "('celldry schema' lists them with their units)",
                                 source, key));
  return *s;
}

void check_relative_step(const Params& p, const std::string& key, double step, const std::string& source) {
  const ParamSpec& s = require_real_key(key, source);
  const double v = s.get_real(p);
  if (v == 0.0)
    throw InputError(fmt::format("{}: '{}' is 0 here, so a relative step is not defined; allowed: a key whose value "
                                 "is not 0 (set one with --set)",
                                 source, key));
  for (const double f : {1.0 - step, 1.0 + step})
    if (!out_of_bounds(s, v * f).empty())
      throw InputError(fmt::format("{}: '{}' = {:g} scaled by {:g} gives {:g}, outside its bounds ({}); allowed: a "
                                   "smaller step",
                                   source, key, v, f, v * f, allowed_text(s)));
}

SensitivityResult run_sensitivity(const Params& p, const SensitivityOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!(opt.step > 0 && opt.step < 0.5))
    throw InputError(fmt::format("--step = {:g} is not allowed; allowed: 0 < step < 0.5", opt.step));
  const std::vector<std::string> keys = opt.keys.empty() ? default_sensitivity_keys(p) : opt.keys;
  for (const auto& k : keys) check_relative_step(p, k, opt.step, "--keys");
  const std::vector<double> xs = with_fresh_first(opt.states);
  if (xs.size() < 2)
    throw InputError("--states: no dried state; allowed: at least one X/X0 below 1 (the ratios are to the fresh state)");
  // every perturbed configuration is built and checked before anything runs
  std::vector<std::pair<Params, Params>> perturbed;
  for (const auto& key : keys) {
    Params lo = p, hi = p;
    const double v = find_spec(key)->get_real(p);
    set_study_key(lo, key, v * (1.0 - opt.step));
    set_study_key(hi, key, v * (1.0 + opt.step));
    validate(lo, "--keys " + key);
    validate(hi, "--keys " + key);
    perturbed.emplace_back(lo, hi);
  }
  // the base and the 2 per key are independent series: up to opt.jobs run side by side, sharing
  // the threads, each running its states one after another
  SeriesRunner runner(opt.out_dir, opt.log, opt.progress, 1);
  std::vector<const Params*> all = {&p};
  for (const auto& [lo, hi] : perturbed) all.push_back(&lo), all.push_back(&hi);
  for_each_concurrently(static_cast<int>(all.size()), std::max(1, opt.jobs), omp_get_max_threads(),
                        [&](int i) { runner.run(*all[static_cast<std::size_t>(i)], opt.resolution, xs); });
  SensitivityResult r;
  const SeriesResult& base = runner.run(p, opt.resolution, xs);  // each from the runner's memory now
  r.base_ok = base.all_ok();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string& key = keys[i];
    const ParamSpec& s = *find_spec(key);
    const auto& [lo, hi] = perturbed[i];
    SensitivityEntry e;
    e.key = key;
    e.value = s.get_real(p);
    e.minus = s.get_real(lo);
    e.plus = s.get_real(hi);
    const SeriesResult& minus = runner.run(lo, opt.resolution, xs);
    const SeriesResult& plus = runner.run(hi, opt.resolution, xs);
    e.ok = minus.all_ok() && plus.all_ok() && r.base_ok;
    for (std::size_t k = 1; k < xs.size(); ++k)
      for (const Quantity q : {Quantity::diameter_ratio, Quantity::volume_ratio}) {
        SensitivityEntry::At a;
        a.x_over_x0 = xs[k];
        a.quantity = q;
        a.base = quantity_at(base, k, q);
        a.at_minus = quantity_at(minus, k, q);
        a.at_plus = quantity_at(plus, k, q);
        a.elasticity = (a.at_plus - a.at_minus) / (2.0 * opt.step * a.base);
        e.at.push_back(a);
      }
    r.entries.push_back(std::move(e));
  }
  r.series_run = runner.series_run();
  r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  write_file_atomic((fs::path(opt.out_dir) / "sensitivity.csv").string(), sensitivity_csv(r, p, opt));
  return r;
}

std::string sensitivity_csv(const SensitivityResult& r, const Params& p, const SensitivityOptions& opt) {
  std::string out = fmt::format(
      "# celldry {} sensitivity, cell {} at {} resolution: each key scaled by 1 - step and 1 + step (step {:g}), "
      "central differences; elasticity = (relative change of the quantity) / (relative change of the key) = "
      "(y_plus - y_minus) / (2 step y_base); key values in the file units of 'celldry schema'; at the turgor "
      "equilibrium Pi0 = -P_T0 the turgor and the osmotic potential move together; the series are in runs/<hash>/\n",
      version_string(), p.cell_name, to_string(opt.resolution), opt.step);
  out += provenance_comment(p);
  out += "key,unit,value,value_minus,value_plus,x_over_x0,quantity,base,at_minus,at_plus,elasticity,steady\n";
  for (const auto& e : r.entries)
    for (const auto& a : e.at)
      out += fmt::format("{},{},{:.9g},{:.9g},{:.9g},{:g},{},{},{},{},{},{}\n", e.key, find_spec(e.key)->unit, e.value,
                         e.minus, e.plus, a.x_over_x0, quantity_name(a.quantity), num(a.base), num(a.at_minus),
                         num(a.at_plus), num(a.elasticity, 5), e.ok ? "true" : "false");
  return out;
}

}  // namespace celldry
