// The moisture series and the paper replication at coarse resolution (label "long"): the files
// they write, the shape of the results, and that a failed state is recorded while the others stay.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "run/paper.hpp"
#include "test_util.hpp"

using namespace celldry;
namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// CSV rows (comment lines skipped) as maps from the header's column names.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream f(p);
  std::string line;
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, ',')) out.push_back(item);
    return out;
  };
  while (std::getline(f, line)) {
    if (line.empty() || line[0] == '#') continue;
    if (header.empty()) { header = split(line); continue; }
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < std::min(cells.size(), header.size()); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

fs::path fresh_dir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("celldry-test-" + name);
  fs::remove_all(d);
  return d;
}

}  // namespace

TEST(Series, CoarseAppleShrinksMonotonicallyAndEveryStateIsConsistent) {
  const fs::path dir = fresh_dir("series");
  const std::vector<double> xs = {1.0, 0.7, 0.4, 0.1};
  const auto r = write_series(load_params("apple"), Resolution::Coarse, xs, SeriesOutput{dir.string(), {}, {}, {}, 0, 0, false});
  EXPECT_TRUE(r.all_ok());
  const auto rows = read_csv(dir / "series.csv");
  ASSERT_EQ(rows.size(), xs.size());
  double prev_d = 2, prev_a = 2;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    EXPECT_DOUBLE_EQ(std::stod(row.at("x_over_x0")), xs[i]);
    EXPECT_EQ(row.at("steady"), "true") << row.at("stop_reason");
    const double d = std::stod(row.at("diameter_ratio")), a = std::stod(row.at("area_ratio"));
    EXPECT_LT(std::abs(std::stod(row.at("mce"))), 0.01) << "X/X0 = " << xs[i];
    if (i == 0) {
      EXPECT_DOUBLE_EQ(d, 1.0);
      EXPECT_DOUBLE_EQ(a, 1.0);
      EXPECT_DOUBLE_EQ(std::stod(row.at("perimeter_ratio")), 1.0);
      EXPECT_DOUBLE_EQ(std::stod(row.at("roundness_ratio")), 1.0);
      EXPECT_DOUBLE_EQ(std::stod(row.at("volume_ratio")), 1.0);
    } else {
      EXPECT_LT(d, prev_d) << "X/X0 = " << xs[i];
      EXPECT_LT(a, prev_a) << "X/X0 = " << xs[i];
    }
    EXPECT_NEAR(std::stod(row.at("roundness_ratio")), 1.0, 0.02);
    EXPECT_NEAR(std::stod(row.at("turgor_kpa")), 200.0 * xs[i], 1e-9);
    prev_d = d;
    prev_a = a;
  }
  // one summary per state, with the parameters, version and seed
  for (double x : xs) {
    const auto j = nlohmann::json::parse(read(dir / state_dir_name(x) / "summary.json"));
    EXPECT_EQ(j.at("cell"), "apple");
    EXPECT_TRUE(j.contains("celldry_version"));
    EXPECT_TRUE(j.contains("seed"));
    EXPECT_TRUE(j.at("parameters").contains("cell.radius_um"));
    EXPECT_EQ(j.at("projected").at("views").size(), 3u);
  }
}

TEST(Series, AFailedStateIsRecordedAndTheOthersAreKept) {
  const fs::path dir = fresh_dir("series-failed");
  const std::vector<double> xs = {1.0, 0.5, 0.1};
  SeriesOutput out{dir.string(), {}, {}, {}, 0, 0, false};
  // a NaN in one fluid particle of the X/X0 = 0.5 state only
  out.hooks.before_state = [](Simulation& sim, double x) {
    if (x == 0.5) sim.mutable_state().vf[5].y = std::nan("");
  };
  const auto r = write_series(load_params("apple"), Resolution::Coarse, xs, out);
  EXPECT_FALSE(r.all_ok());
  const auto rows = read_csv(dir / "series.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("steady"), "true");
  EXPECT_EQ(rows[1].at("steady"), "false");
  EXPECT_EQ(rows[1].at("stop_reason"), "non_finite");
  EXPECT_EQ(rows[1].at("diameter_ratio"), "nan");
  EXPECT_EQ(rows[2].at("steady"), "true");
  EXPECT_LT(std::stod(rows[2].at("diameter_ratio")), 1.0);
  const auto j = nlohmann::json::parse(read(dir / "state_0.5" / "summary.json"));
  EXPECT_EQ(j.at("stop_reason"), "non_finite");
  EXPECT_EQ(j.at("failure").at("ids"), nlohmann::json::array({5}));
  // crash snapshot: the last good state, and the failed state with the offending particle marked
  EXPECT_TRUE(fs::exists(dir / "state_0.5" / "crash_last_good.xyz"));
  EXPECT_TRUE(fs::exists(dir / "state_0.5" / "crash_last_good.vtp"));
  std::ifstream crash(dir / "state_0.5" / "crash_at_failure.xyz");
  std::string line;
  std::getline(crash, line);
  std::getline(crash, line);
  EXPECT_NE(line.find(":offending:I:1"), std::string::npos) << line;
  int marked = 0;
  long marked_id = 0;
  while (std::getline(crash, line)) {
    std::stringstream row(line);
    std::vector<std::string> cols;
    std::string c;
    while (row >> c) cols.push_back(c);
    // type Z id cell_id x y z vx vy vz density pressure mass radius offending
    if (cols.size() == 15 && cols.back() == "1") { ++marked; marked_id = std::stol(cols[2]); }
  }
  EXPECT_EQ(marked, 1);
  EXPECT_EQ(marked_id, 6);  // fluid particle 5 (0-based) has id 6
}

TEST(Paper, CoarseReplicationWritesWellFormedTable3AndReport) {
  const fs::path dir = fresh_dir("paper");
  PaperOptions opt;
  opt.resolution = Resolution::Coarse;
  opt.out_dir = dir.string();
  opt.alternative_cells = {"apple"};  // the alternatives' code path, at a quarter of the cost
  const auto r = run_paper(opt);
  EXPECT_TRUE(r.all_ok);
  const auto rows = read_csv(dir / "table3.csv");
  ASSERT_EQ(rows.size(), 16u);  // 4 cells x A/A0, D/D0, P/P0, R/R0
  const char* cells[4] = {"apple", "potato", "grape", "carrot"};
  const char* quantities[4] = {"A/A0", "D/D0", "P/P0", "R/R0"};
  for (int c = 0; c < 4; ++c)
    for (int q = 0; q < 4; ++q) {
      const auto& row = rows[4 * c + q];
      EXPECT_EQ(row.at("cell"), cells[c]);
      EXPECT_EQ(row.at("quantity"), quantities[q]);
      const double model = std::stod(row.at("model")), paper = std::stod(row.at("paper"));
      EXPECT_TRUE(std::isfinite(model));
      EXPECT_GT(model, 0.2);
      EXPECT_LE(model, 1.05);
      EXPECT_NEAR(std::stod(row.at("difference")), model - paper, 1e-4);
    }
  const std::string rep = read(dir / "report.md");
  for (const char* section : {"## Table 3", "## Every state", "## Qualitative checks", "## Alternative readings"})
    EXPECT_NE(rep.find(section), std::string::npos) << section;
  EXPECT_NE(rep.find("every state steady down to X/X0 = 0.1: met"), std::string::npos) << rep;
  for (const char* cell : cells) EXPECT_TRUE(fs::exists(dir / cell / "series.csv")) << cell;
  EXPECT_NE(rep.find("| no mass transfer (fluid.mass_transfer=false, relaxation.time_step_safety=0.5) | apple |"), std::string::npos) << rep;
  EXPECT_NE(rep.find("figures/diameter_all_cells.png"), std::string::npos);
}

TEST(Paper, TheWaterLossRunsTheTissueAndTheCompressionTestsAreReportedBesideThePaperModel) {
  // --water-loss: every cell's water-loss series in DIR/water_loss/<cell>, and a report section with
  // its turgor and shapes beside the paper model's D/D0 (X/X0 = 0.97: every cell keeps a turgor);
  // --tissue (here one block of two apple cells): DIR/tissue/<cell> and its section
  const fs::path dir = fresh_dir("paper_water_loss");
  PaperOptions opt;
  opt.resolution = Resolution::Coarse;
  opt.states = {1.0, 0.97, 0.1};
  opt.out_dir = dir.string();
  opt.alternatives = false;
  opt.link_figures = false;
  opt.water_loss = true;
  opt.water_loss_states = {1.0, 0.97};
  opt.tissue = true;
  opt.tissue_cells = {"apple"};
  opt.tissue_blocks = {2, 1, 1};
  // --compress (here the fresh cell and the fresh block, to strain 0.05 in one step):
  // DIR/compression/<test> and its section
  opt.compress = true;
  opt.compress_states = {1.0};
  // spheres, whose cells shrink as the single cell does (the default Voronoi cells are rounded
  // polyhedra, whose projected D/D0 differs from a sphere's by a few thousandths)
  opt.sets = celldry::testing::spheres({"compression.strain=0.05", "compression.steps=1"});
  opt.jobs = 2;
  const PaperResult r = run_paper(opt);
  EXPECT_TRUE(r.all_ok);
  ASSERT_EQ(r.water_loss.size(), 4u);
  // the tissue: under the contraction law each cell of the block shrinks as the single cell does
  ASSERT_EQ(r.tissue.size(), 1u);
  const SeriesResult& block = r.tissue[0].second;
  ASSERT_TRUE(block.all_ok());
  EXPECT_TRUE(fs::exists(dir / "tissue" / "apple" / "tissue.csv"));
  const SeriesResult& single = r.cells[0].second;
  ASSERT_EQ(r.cells[0].first, "apple");
  const double d_single = single.states[2].metrics.one_cell().projected.mean.diameter /
                          single.fresh.metrics.one_cell().projected.mean.diameter;
  for (std::size_t c = 0; c < 2; ++c)
    EXPECT_NEAR(block.states[2].metrics.cells[c].projected.mean.diameter / block.fresh.metrics.cells[c].projected.mean.diameter,
                d_single, 0.002)
        << c;
  const std::string tissue_rep = read(dir / "report.md");
  EXPECT_NE(tissue_rep.find("## Tissue (docs/model.md 14), coarse resolution"), std::string::npos) << tissue_rep;
  EXPECT_NE(tissue_rep.find("| apple | 0.1 | steady_state |"), std::string::npos) << tissue_rep;
  const std::string rep = read(dir / "report.md");
  // the compression tests: steady, the plates balanced, a force that follows the strain
  ASSERT_EQ(r.compression.size(), 2u);
  EXPECT_EQ(r.compression[0].first, "apple_state_1");
  EXPECT_EQ(r.compression[1].first, "apple_tissue_2x1x1_state_1");
  EXPECT_NE(rep.find("## Compression between two plates (docs/model.md 15), coarse resolution"), std::string::npos) << rep;
  for (const auto& [name, c] : r.compression) {
    ASSERT_TRUE(c.all_ok()) << name;
    ASSERT_EQ(c.steps.size(), 2u) << name;
    EXPECT_TRUE(fs::exists(dir / "compression" / name / "compression.csv")) << name;
    const CompressionMeasurements& m = c.steps.back().measured;
    EXPECT_NEAR(c.steps.back().strain, 0.05, 1e-12) << name;
    EXPECT_GT(m.force(), 100 * std::abs(c.steps.front().measured.force())) << name;
    EXPECT_NEAR(m.force_lower, m.force_upper, 1e-3 * m.force()) << name;
    EXPECT_NE(rep.find(fmt::format("| {} | 1 | 0.050 | yes | {:.4g} |", name, 1e3 * m.force())), std::string::npos)
        << name << "\n" << rep;
  }
  EXPECT_EQ(r.compression[1].second.n_cells, 2);
  EXPECT_NE(rep.find("## Drying by water loss"), std::string::npos) << rep;
  for (const auto& [cell, sr] : r.water_loss) {
    ASSERT_TRUE(sr.all_ok()) << cell;
    EXPECT_TRUE(fs::exists(dir / "water_loss" / cell / "series.csv")) << cell;
    const StateResult& dried = sr.states[1];
    EXPECT_GT(dried.turgor, 0.0) << cell;
    EXPECT_LT(dried.turgor, sr.fresh.turgor) << cell;
    EXPECT_NE(rep.find(fmt::format("| {} | 0.97 | steady_state | {:.1f} |", cell, dried.turgor / 1e3)), std::string::npos)
        << cell << "\n" << rep;
  }
}

// `paper --jobs`: the cells and the alternative runs side by side, each on its share of the
// threads, give the very files of one-after-the-other (every state is identical for any thread
// count); only the wall times differ.
TEST(Paper, SameFilesForAnyNumberOfJobs) {
  auto run = [](int jobs) {
    const fs::path dir = fresh_dir("paper_jobs_" + std::to_string(jobs));
    PaperOptions opt;
    opt.resolution = Resolution::Coarse;
    opt.states = {1.0, 0.1};
    opt.out_dir = dir.string();
    opt.alternative_cells = {"carrot"};
    opt.link_figures = false;
    opt.jobs = jobs;
    EXPECT_TRUE(run_paper(opt).all_ok);
    return dir;
  };
  const fs::path one = run(1), two = run(2);
  // the report without its wall times (the first paragraph's and every table's last column)
  auto without_times = [](std::string text) {
    text = std::regex_replace(text, std::regex(R"(Wall time: [0-9.]+ s in all \(the four series done after [0-9.]+ s)"), "Wall time: T");
    return std::regex_replace(text, std::regex(R"(\| [0-9]+\.[0-9] \|\n)"), "| T |\n");
  };
  EXPECT_EQ(without_times(read(one / "report.md")), without_times(read(two / "report.md")));
  EXPECT_EQ(read(one / "table3.csv"), read(two / "table3.csv"));
  int compared = 0;
  for (const char* cell : {"apple", "potato", "grape", "carrot"})
    for (const char* state : {"state_1", "state_0.1"}) {
      const fs::path f = fs::path(cell) / state / "final.xyz";
      ASSERT_TRUE(fs::exists(one / f)) << f;
      EXPECT_EQ(read(one / f), read(two / f)) << f;
      ++compared;
    }
  EXPECT_EQ(compared, 8);
}

// `series --jobs`: the dried states side by side (each from the fresh steady state, on its share
// of the threads), with a trajectory each, give the very files of one-after-the-other.
TEST(Series, SameFilesForAnyNumberOfJobs) {
  const std::vector<double> xs = {1.0, 0.7, 0.3, 0.1};
  auto run = [&](int jobs) {
    const fs::path dir = fresh_dir("series_jobs_" + std::to_string(jobs));
    SeriesOutput out;
    out.dir = dir.string();
    out.dump_every = 500;
    out.jobs = jobs;
    EXPECT_TRUE(write_series(load_params("apple"), Resolution::Coarse, xs, out).all_ok());
    return dir;
  };
  const fs::path one = run(1), two = run(3);
  int compared = 0;
  for (const char* state : {"state_1", "state_0.7", "state_0.3", "state_0.1"})
    for (const char* file : {"final.xyz", "history.csv", "trajectory.xyz"}) {
      const fs::path f = fs::path(state) / file;
      ASSERT_TRUE(fs::exists(one / f)) << f;
      EXPECT_EQ(read(one / f), read(two / f)) << f;
      ++compared;
    }
  EXPECT_EQ(compared, 12);
}
