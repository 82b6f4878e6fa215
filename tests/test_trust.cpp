// The studies end to end at coarse resolution (long): calibration recovers the parameters that
// made its synthetic data, sensitivity signs follow the physics, and a convergence level at the
// coarse count is the coarse resolution.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>

#include <unistd.h>

#include <gtest/gtest.h>

#include "config/params.hpp"
#include "core/error.hpp"
#include "run/calibrate.hpp"
#include "run/study.hpp"

using namespace celldry;
namespace fs = std::filesystem;

namespace {

std::string fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("celldry-trust-" + name + "-" + std::to_string(::getpid()));
  fs::remove_all(d);
  return d.string();
}

const std::vector<double> kStates = {0.7, 0.4, 0.1};

/// Synthetic measurements: the model's own D/D0 and A/A0 at kStates for `p`, plus a seeded
/// uniform noise of +-noise on every value (uncertainty noise / sqrt(3), the noise's sd).
CalibrationData synthetic(const Params& p, const std::string& dir, double noise, unsigned seed) {
  SeriesRunner runner(dir, {}, {}, 1);
  const SeriesResult& s = runner.run(p, Resolution::Coarse, kStates);
  EXPECT_TRUE(s.all_ok());
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-noise, noise);
  CalibrationData d;
  d.path = "synthetic";
  d.weighted = noise > 0;
  for (std::size_t k = 1; k < s.states.size(); ++k)
    for (const Quantity q : {Quantity::diameter_ratio, Quantity::area_ratio}) {
      CalibrationData::Value v;
      v.x_over_x0 = s.states[k].x_over_x0;
      v.quantity = q;
      v.value = quantity_at(s, k, q) + (noise > 0 ? u(rng) : 0.0);
      v.sd = noise > 0 ? noise / std::sqrt(3.0) : 0.0;
      d.values.push_back(v);
    }
  return d;
}

CalibrationOptions coarse_fit(const Params& p, const std::vector<std::string>& keys, const std::string& dir) {
  CalibrationOptions o;
  o.resolution = Resolution::Coarse;
  o.fit = parse_fit_keys(p, keys, {});
  o.out_dir = dir;
  return o;
}

}  // namespace

TEST(Calibration, RecoversTheContractionFactorFromTheModelsOwnData) {
  const std::string dir = fresh_dir("one");
  Params truth = load_params("apple");
  apply_override(truth, "cell.contraction_a=0.15");
  const CalibrationData data = synthetic(truth, dir, 0.0, 1);
  const Params start = load_params("apple");  // a = 0.2
  const CalibrationResult r = run_calibration(start, data, coarse_fit(start, {"cell.contraction_a"}, dir));
  std::printf("one key: a = %.6f +- %.2g, chi2 %.3g, %d iterations, %d evaluations\n", r.best[0], r.sd[0], r.chi2,
              r.iterations, r.evaluations);
  EXPECT_EQ(r.stop_reason, "converged");
  EXPECT_NEAR(r.best[0], 0.15, 0.01 * 0.15);
  EXPECT_LT(r.chi2, 1e-8);
  // the files: per-value residuals, the fit record, and a preset that reads back with the fitted value
  EXPECT_TRUE(fs::exists(fs::path(dir) / "calibration.csv"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "calibration.json"));
  const Params fitted = load_params((fs::path(dir) / "apple-fitted.toml").string());
  EXPECT_EQ(fitted.cell_name, "apple-fitted");
  EXPECT_DOUBLE_EQ(fitted.contraction_a, r.best[0]);
  // the Jacobian's series side by side: the same fit, bit for bit
  CalibrationOptions two = coarse_fit(start, {"cell.contraction_a"}, dir + "-jobs2");
  two.jobs = 2;
  const CalibrationResult r2 = run_calibration(start, data, two);
  EXPECT_EQ(r2.best[0], r.best[0]);
  EXPECT_EQ(r2.sd[0], r.sd[0]);
  EXPECT_EQ(r2.iterations, r.iterations);
  fs::remove_all(dir);
  fs::remove_all(two.out_dir);
}

TEST(Calibration, RecoversTwoParameters) {
  // a and k_wc: k_wc sets how far each bond stays above its target against the wall's
  // compression, which grows as the cell dries, so the two are told apart by the states together
  // at half the coarse wall count: the fit recovers the parameters of data made at its own
  // resolution, and each of its series costs half as much
  const std::string dir = fresh_dir("two");
  Params truth = load_params("apple");
  apply_override(truth, "numerics.coarse_n_wall=300");
  apply_override(truth, "cell.contraction_a=0.15");
  apply_override(truth, "wall.contraction_stiffness_n_per_m=15000");
  const CalibrationData data = synthetic(truth, dir, 0.0, 1);
  Params start = load_params("apple");  // a = 0.2, k_wc = 1e4 N/m
  apply_override(start, "numerics.coarse_n_wall=300");
  const CalibrationResult r = run_calibration(
      start, data, coarse_fit(start, {"cell.contraction_a", "wall.contraction_stiffness_n_per_m"}, dir));
  std::printf("two keys: a = %.6f +- %.2g, k_wc = %.1f +- %.2g N/m, chi2 %.3g, %d iterations, %d evaluations\n",
              r.best[0], r.sd[0], r.best[1], r.sd[1], r.chi2, r.iterations, r.evaluations);
  EXPECT_NEAR(r.best[0], 0.15, 0.01 * 0.15);
  EXPECT_NEAR(r.best[1], 15000, 0.01 * 15000);
  fs::remove_all(dir);
}

TEST(Calibration, TheTrueValueLiesWithinTheUncertaintyOfANoisyFit) {
  const std::string dir = fresh_dir("noise");
  Params truth = load_params("apple");
  apply_override(truth, "cell.contraction_a=0.15");
  const CalibrationData data = synthetic(truth, dir, 0.005, 7);
  const Params start = load_params("apple");
  const CalibrationResult r = run_calibration(start, data, coarse_fit(start, {"cell.contraction_a"}, dir));
  std::printf("noisy data: a = %.6f +- %.2g, chi2 %.3g with %d dof\n", r.best[0], r.sd[0], r.chi2, r.dof);
  ASSERT_TRUE(std::isfinite(r.sd[0]));
  EXPECT_GT(r.sd[0], 0);
  // within two standard uncertainties (a 95% interval)
  EXPECT_LT(std::abs(r.best[0] - 0.15), 2 * r.sd[0]) << "fit " << r.best[0] << " +- " << r.sd[0];
  // chi2 of weighted data near its number of degrees of freedom (uniform noise: well below 3x)
  EXPECT_LT(r.chi2, 3.0 * r.dof);
  fs::remove_all(dir);
}

TEST(Sensitivity, SignsFollowThePhysics) {
  const std::string dir = fresh_dir("sens");
  const Params p = load_params("apple");
  SensitivityOptions o;
  o.resolution = Resolution::Coarse;
  o.keys = {"cell.contraction_a", "cell.contraction_b", "wall.contraction_stiffness_n_per_m"};
  o.out_dir = dir;
  const SensitivityResult r = run_sensitivity(p, o);
  ASSERT_TRUE(r.base_ok);
  ASSERT_EQ(r.entries.size(), 3u);
  const auto d_at = [&](int e) {
    for (const auto& a : r.entries[static_cast<std::size_t>(e)].at)
      if (a.quantity == Quantity::diameter_ratio && a.x_over_x0 == 0.1) return a;
    ADD_FAILURE() << "no D/D0 entry";
    return SensitivityEntry::At{};
  };
  // a larger a shrinks more; a larger b less (the target is 1 - (a/b)(1 - X/X0))
  EXPECT_LT(d_at(0).elasticity, 0);
  EXPECT_GT(d_at(1).elasticity, 0);
  // only a/b sets the target: a's elasticity is minus b's, to first order
  EXPECT_NEAR(d_at(0).elasticity, -d_at(1).elasticity, 0.05 * std::abs(d_at(0).elasticity));
  // a stiffer contraction moves D/D0 toward the target factor 1 - (0.2/0.9)(0.9) = 0.8 (from above)
  const double target = 1.0 - (0.2 / 0.9) * 0.9;
  const auto k = d_at(2);
  ASSERT_GT(k.base, target);
  EXPECT_LT(k.at_plus, k.base);
  EXPECT_GT(k.at_minus, k.base);
  EXPECT_LT(std::abs(k.at_plus - target), std::abs(k.at_minus - target));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "sensitivity.csv"));
  // run again: every series is loaded from runs/, none is run
  const SensitivityResult again = run_sensitivity(p, o);
  EXPECT_EQ(r.series_run, 7);      // the base and two per key
  EXPECT_EQ(again.series_run, 0);  // all loaded
  EXPECT_EQ(again.entries[0].at[0].elasticity, r.entries[0].at[0].elasticity);
  // two series at a time give the same bits
  SensitivityOptions two = o;
  two.jobs = 2;
  two.out_dir = dir + "-jobs2";
  const SensitivityResult side_by_side = run_sensitivity(p, two);
  for (std::size_t e = 0; e < r.entries.size(); ++e)
    for (std::size_t a = 0; a < r.entries[e].at.size(); ++a) {
      EXPECT_EQ(side_by_side.entries[e].at[a].at_minus, r.entries[e].at[a].at_minus);
      EXPECT_EQ(side_by_side.entries[e].at[a].at_plus, r.entries[e].at[a].at_plus);
    }
  fs::remove_all(dir);
  fs::remove_all(two.out_dir);
}

TEST(Convergence, ALevelAtTheCoarseCountIsTheCoarseResolution) {
  const std::string dir = fresh_dir("conv");
  const Params p = load_params("apple");
  ConvergenceOptions o;
  o.levels = {150, 300, p.coarse_n_wall};
  o.states = {1.0, 0.1};
  o.out_dir = dir;
  const ConvergenceResult r = run_convergence(p, o);
  ASSERT_EQ(r.levels.size(), 3u);
  EXPECT_TRUE(r.all_ok());
  SeriesRunner runner(dir + "/coarse", {}, {}, 1);
  const SeriesResult& coarse = runner.run(p, Resolution::Coarse, {1.0, 0.1});
  EXPECT_EQ(quantity_at(r.levels[2].series, 1, Quantity::diameter_ratio), quantity_at(coarse, 1, Quantity::diameter_ratio));
  EXPECT_EQ(quantity_at(r.levels[2].series, 1, Quantity::volume_ratio), quantity_at(coarse, 1, Quantity::volume_ratio));
  EXPECT_EQ(r.levels[2].series.states[1].outcome.steps, coarse.states[1].outcome.steps);
  EXPECT_TRUE(fs::exists(fs::path(dir) / "convergence.csv"));
  EXPECT_TRUE(fs::exists(fs::path(dir) / "richardson.csv"));
  fs::remove_all(dir);
}
