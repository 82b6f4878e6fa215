// The studies' own pieces, without running a cell: resolution levels, the Richardson estimate,
// the data files and fit keys of calibrate, the relative steps of sensitivity, the fitted
// preset's TOML and the runner's cache folders.
#include <cmath>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>

#include "config/params.hpp"
#include "core/error.hpp"
#include "run/calibrate.hpp"
#include "run/study.hpp"
#include "state/size.hpp"

using namespace celldry;

namespace {

/// The InputError's message of `f`, or "" if it did not throw one.
template <class F>
std::string input_error(F f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

}  // namespace

TEST(Levels, ThePaperCountIsThePaperResolutionAndTheCoarseCountTheCoarseOne) {
  const Params p = load_params("apple");
  const Params paper = at_wall_count(p, p.n_wall);
  EXPECT_EQ(paper.n_wall, p.n_wall);
  EXPECT_EQ(paper.n_fluid, p.n_fluid);
  EXPECT_EQ(paper.smoothing_length, p.smoothing_length);
  EXPECT_EQ(paper.time_step, p.time_step);
  const Params coarse = at_wall_count(p, p.coarse_n_wall);
  const CellCounts c = cell_counts(p, Resolution::Coarse);
  EXPECT_EQ(coarse.n_wall, c.n_wall);
  EXPECT_EQ(coarse.n_fluid, c.n_fluid);
  EXPECT_EQ(coarse.smoothing_length, c.h0);
  EXPECT_EQ(coarse.time_step, p.time_step);
  // twice the linear resolution: 4x the wall, 8x the fluid, half of h, a quarter of the time step
  const Params fine = at_wall_count(p, 4 * p.n_wall);
  EXPECT_EQ(fine.n_fluid, 8 * p.n_fluid);
  EXPECT_DOUBLE_EQ(fine.smoothing_length, 0.5 * p.smoothing_length);
  EXPECT_DOUBLE_EQ(fine.time_step, 0.25 * p.time_step);
  EXPECT_NO_THROW(validate(fine, "test"));
  EXPECT_EQ(parse_level("2x", p), 4 * p.n_wall);
  EXPECT_EQ(parse_level("paper", p), p.n_wall);
  EXPECT_EQ(parse_level("coarse", p), p.coarse_n_wall);
  EXPECT_EQ(parse_level("1234", p), 1234);
  EXPECT_TRUE(contains(input_error([&] { parse_level("12x", p); }), "'12x' is not allowed"));
  EXPECT_TRUE(contains(input_error([&] { parse_level("5", p); }), "from 12"));
}

TEST(Richardson, RecoversTheLimitAndOrderOfAPowerLawOnUnevenLevels) {
  // f(h) = 0.8 + 0.3 h^1.7 on spacings that do not shrink by a constant ratio
  const std::vector<double> h = {1.0 / std::sqrt(600.0), 1.0 / std::sqrt(2067.0), 1.0 / std::sqrt(8268.0)};
  std::vector<double> f;
  for (const double x : h) f.push_back(0.8 + 0.3 * std::pow(x, 1.7));
  const Richardson r = richardson(h, f);
  ASSERT_TRUE(r.ok) << r.note;
  EXPECT_NEAR(r.order, 1.7, 1e-8);
  EXPECT_NEAR(r.value, 0.8, 1e-10);
  // from above as well as from below
  for (auto& v : f) v = 1.6 - v;
  const Richardson s = richardson(h, f);
  ASSERT_TRUE(s.ok);
  EXPECT_NEAR(s.value, 0.8, 1e-10);
}

TEST(Richardson, GivesNoEstimateWhereTheLevelsDoNotConvergeMonotonely) {
  const std::vector<double> h = {0.04, 0.02, 0.01};
  EXPECT_FALSE(richardson(h, {0.81, 0.80, 0.81}).ok);
  EXPECT_TRUE(contains(richardson(h, {0.81, 0.80, 0.81}).note, "alternate"));
  EXPECT_FALSE(richardson(h, {0.8, 0.8, 0.8}).ok);
  EXPECT_FALSE(richardson({0.04, 0.02}, {0.8, 0.81}).ok);
  EXPECT_FALSE(richardson(h, {0.8, std::nan(""), 0.81}).ok);
  // changes that grow on refinement: an order below 0.1
  EXPECT_FALSE(richardson(h, {0.80, 0.801, 0.81}).ok);
}

TEST(CalibrationData, ReadsValuesUncertaintiesAndEmptyCells) {
  const CalibrationData d = parse_calibration_data(
      "# measured\n"
      "x_over_x0, diameter_ratio, diameter_ratio_sd, area_ratio, area_ratio_sd\n"
      "0.5, 0.9, 0.01, , \n"
      "0.1, 0.8, 0.02, 0.64, 0.03\n",
      "data.csv");
  ASSERT_EQ(d.values.size(), 3u);
  EXPECT_TRUE(d.weighted);
  EXPECT_EQ(d.values[0].line, 3);
  EXPECT_EQ(d.values[0].quantity, Quantity::diameter_ratio);
  // a row's values in the order area, diameter, perimeter, roundness, volume
  EXPECT_EQ(d.values[1].quantity, Quantity::area_ratio);
  EXPECT_DOUBLE_EQ(d.values[1].value, 0.64);
  EXPECT_DOUBLE_EQ(d.values[1].sd, 0.03);
  EXPECT_DOUBLE_EQ(d.values[2].value, 0.8);
  EXPECT_EQ(d.states(), (std::vector<double>{1.0, 0.5, 0.1}));
  const CalibrationData u = parse_calibration_data("x_over_x0,diameter_ratio\n0.1,0.8\n", "u.csv");
  EXPECT_FALSE(u.weighted);
}

TEST(CalibrationData, RefusesBadFilesNamingTheFileLineAndColumn) {
  const auto err = [](const std::string& text) { return input_error([&] { parse_calibration_data(text, "d.csv"); }); };
  EXPECT_TRUE(contains(err("diameter_ratio\n0.8\n"), "d.csv:1: no column x_over_x0"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter\n0.1,0.8\n"), "d.csv:1: column 2 'diameter' is not known"));
  EXPECT_TRUE(contains(err("x_over_x0\n0.1\n"), "no measured column"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n0.1,abc\n"), "d.csv:2: column 2 diameter_ratio = 'abc' is not a number"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n1.5,0.8\n"), "d.csv:2: column 1 x_over_x0 = 1.5 is not allowed"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n0,0.8\n"), "allowed: 0 < X/X0 <= 1"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n0.1,0.8,3\n"), "d.csv:2: 3 values, the header has 2 columns"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n0.1,-0.8\n"), "allowed: a positive ratio"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio_sd\n0.1,0.1\n"), "has no column 'diameter_ratio'"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio,diameter_ratio_sd\n0.5,0.9,0.01\n0.1,0.8,\n"),
                       "d.csv:3: a value without its uncertainty"));
  EXPECT_TRUE(contains(err("# only a comment\n"), "no header line"));
  EXPECT_TRUE(contains(err("x_over_x0,diameter_ratio\n"), "no measured values"));
  EXPECT_TRUE(contains(input_error([] { read_calibration_data("/nonexistent/data.csv"); }),
                       "--data /nonexistent/data.csv: cannot open"));
}

TEST(FitKeys, DefaultBoundsAndRefusals) {
  const Params p = load_params("apple");
  const auto fit = parse_fit_keys(p, {"cell.contraction_a"}, {});
  ASSERT_EQ(fit.size(), 1u);
  EXPECT_DOUBLE_EQ(fit[0].start, 0.2);
  EXPECT_DOUBLE_EQ(fit[0].lower, 0.1);
  EXPECT_DOUBLE_EQ(fit[0].upper, 0.4);
  const auto b = parse_fit_keys(p, {"cell.contraction_a"}, {"cell.contraction_a=0.05:0.3"});
  EXPECT_DOUBLE_EQ(b[0].lower, 0.05);
  EXPECT_DOUBLE_EQ(b[0].upper, 0.3);
  const auto err = [&](std::vector<std::string> keys, std::vector<std::string> bounds) {
    return input_error([&] { parse_fit_keys(p, keys, bounds); });
  };
  EXPECT_TRUE(contains(err({"cell.nothing"}, {}), "'cell.nothing' is not a configuration key"));
  EXPECT_TRUE(contains(err({"cell.n_wall"}, {}), "'cell.n_wall' is not a real-valued key"));
  EXPECT_TRUE(contains(err({"cell.name"}, {}), "'cell.name' is not a real-valued key"));
  EXPECT_TRUE(contains(err({}, {}), "no key"));
  EXPECT_TRUE(contains(err({"cell.contraction_a", "cell.contraction_a"}, {}), "given twice"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_a=0.3:0.5"}), "excludes the start value 0.2"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_a=0.3"}), "allowed: key=lower:upper"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_a=x:0.5"}), "not numbers"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_a=0.1:2"}), "outside the key's allowed range"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_b=0.1:0.95"}), "not a key of --fit"));
  EXPECT_TRUE(contains(err({"cell.contraction_a"}, {"cell.contraction_a=0.3:0.1"}), "is not below upper"));
}

TEST(Sensitivity, RelativeStepsStayInsideTheKeysBounds) {
  Params p = load_params("apple");
  EXPECT_NO_THROW(check_relative_step(p, "cell.contraction_a", 0.05, "--keys"));
  EXPECT_TRUE(contains(input_error([&] { check_relative_step(p, "wall.hygro_shrinkage", 0.05, "--keys"); }),
                       "is 0 here"));
  EXPECT_TRUE(contains(input_error([&] { check_relative_step(p, "cell.n_fluid", 0.05, "--keys"); }), "not a real-valued"));
  EXPECT_TRUE(contains(input_error([&] { check_relative_step(p, "nope", 0.05, "--keys"); }), "not a configuration key"));
  apply_override(p, "cell.contraction_b=0.99");
  EXPECT_TRUE(contains(input_error([&] { check_relative_step(p, "cell.contraction_b", 0.05, "--keys"); }),
                       "outside its bounds"));
  // the defaults leave out the keys that are 0 (no relative step)
  const auto keys = default_sensitivity_keys(load_params("apple"));
  EXPECT_NE(std::find(keys.begin(), keys.end(), "cell.contraction_a"), keys.end());
  EXPECT_EQ(std::find(keys.begin(), keys.end(), "wall.hygro_shrinkage"), keys.end());
}

TEST(FittedPreset, TheTomlReadsBackToTheSameParameters) {
  Params p = load_params("grape");
  apply_override(p, "cell.contraction_a=0.123456789");
  p.cell_name = "grape-test";
  const std::string toml = preset_toml(p, "fitted by a test\nsecond line");
  EXPECT_EQ(toml.rfind("# fitted by a test\n# second line\n", 0), 0u);
  const Params q = parse_params(toml, "fitted.toml");
  EXPECT_EQ(params_to_json(q), params_to_json(p));
}

TEST(SeriesRunner, TheCacheFolderFollowsEveryParameterAndTheStates) {
  const Params p = load_params("apple");
  const SeriesRunner r("/tmp/x", {}, {}, 1);
  const std::string a = r.folder(p, Resolution::Coarse, {1.0, 0.1});
  EXPECT_EQ(a, r.folder(p, Resolution::Coarse, {0.1}));  // the fresh state is always first
  EXPECT_NE(a, r.folder(p, Resolution::Paper, {1.0, 0.1}));
  EXPECT_NE(a, r.folder(p, Resolution::Coarse, {1.0, 0.5}));
  Params q = p;
  apply_override(q, "cell.contraction_a=0.2000000001");
  EXPECT_NE(a, r.folder(q, Resolution::Coarse, {1.0, 0.1}));
  EXPECT_EQ(a.rfind("/tmp/x/runs/", 0), 0u);
}

TEST(FittedPreset, TheShippedFittedPresetsAreValidAndNamedApart) {
  // presets/fitted/: calibrate's output for the paper's Table 3 (docs/calibration.md); each keeps its
  // own cell.name, so that nothing mistakes it for the default preset
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(preset_directory() + "/fitted")) {
    if (e.path().extension() != ".toml") continue;
    const Params p = load_params(e.path().string());
    EXPECT_EQ(p.cell_name, e.path().stem().string());
    EXPECT_NE(p.cell_name.find("-table3"), std::string::npos);
    ++n;
  }
  EXPECT_EQ(n, 2);
}
