// Checkpoints and restart (label "long"): an interrupted and restarted run ends bit for bit where
// the uninterrupted one ends; damaged or foreign checkpoints and other configurations are refused.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/checkpoint.hpp"

using namespace celldry;
namespace fs = std::filesystem;

namespace {

struct Interrupted : std::runtime_error {
  Interrupted() : std::runtime_error("interrupted") {}
};

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

void expect_identical(const State& a, const State& b) {
  EXPECT_TRUE(same_bits(a.xf, b.xf));
  EXPECT_TRUE(same_bits(a.vf, b.vf));
  EXPECT_TRUE(same_bits(a.rho, b.rho));
  EXPECT_TRUE(same_bits(a.mass, b.mass));
  EXPECT_TRUE(same_bits(a.xw, b.xw));
  EXPECT_TRUE(same_bits(a.vw, b.vw));
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(std::memcmp(&a.time, &b.time, sizeof(double)), 0);
}

fs::path tmp(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("celldry-test-restart-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace

TEST(Restart, InterruptedAndRestartedRunEqualsTheUninterruptedOneBitForBit) {
  Model m;
  State s0;
  initialise(load_params("apple"), Resolution::Coarse, m, s0);
  // the uninterrupted reference: fresh state, then X/X0 = 0.5 (the drying ramp is crossed)
  Simulation ref(m, s0);
  ref.set_moisture(1.0);
  ASSERT_TRUE(ref.run_to_steady().steady);
  ref.record_fresh_reference();
  Simulation fresh_steady = ref;
  ref.set_moisture(0.5);
  const RunOutcome full = ref.run_to_steady();
  ASSERT_TRUE(full.steady) << full.message;

  // the same dried state, checkpointed every 2000 steps and killed at step 7300 (mid-ramp)
  const fs::path dir = tmp("bits");
  const std::string ck = (dir / "checkpoint.ckpt").string();
  Simulation a = fresh_steady;
  a.set_moisture(0.5);
  a.set_checkpointer(2000, [&](const Simulation& s, const RunMonitor& mon) { write_checkpoint(ck, make_checkpoint(s, mon)); });
  a.set_observer(7300, [](const Simulation& s) {
    if (s.state().step == 7300) throw Interrupted();
  });
  EXPECT_THROW(a.run_to_steady(), Interrupted);
  ASSERT_TRUE(fs::exists(ck));
  ASSERT_TRUE(fs::exists(ck + ".prev"));  // the last two are kept

  const Checkpoint c = read_checkpoint(ck);
  EXPECT_EQ(c.state.step, 6000);
  require_same_configuration(c, m, ck);  // same model: accepted
  Simulation b(m, s0);  // a new process: a bare simulation of the same model
  b.restore(c.state, c.lists);
  const RunOutcome rest = b.run_to_steady({}, &c.monitor);
  ASSERT_TRUE(rest.steady) << rest.message;
  EXPECT_EQ(rest.steps, full.steps);
  EXPECT_EQ(rest.history.size(), full.history.size());
  expect_identical(b.state(), ref.state());
}

TEST(Restart, DamagedForeignOrOtherVersionCheckpointsAreRefused) {
  Model m;
  State s0;
  initialise(load_params("apple"), Resolution::Coarse, m, s0);
  Simulation sim(m, s0);
  const fs::path dir = tmp("damaged");
  const std::string path = (dir / "c.ckpt").string();
  write_checkpoint(path, make_checkpoint(sim, RunMonitor{}));
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  auto write = [&](const std::string& name, const std::string& b) {
    const std::string p = (dir / name).string();
    std::ofstream(p, std::ios::binary) << b;
    return p;
  };
  auto message = [&](const std::string& p) {
    try {
      read_checkpoint(p);
    } catch (const IoError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  std::string flipped = bytes;
  flipped[bytes.size() / 2] ^= 0x5a;
  EXPECT_NE(message(write("flipped.ckpt", flipped)).find("checksum"), std::string::npos);
  EXPECT_NE(message(write("short.ckpt", bytes.substr(0, bytes.size() / 3))).find("checksum"), std::string::npos);
  EXPECT_NE(message(write("foreign.ckpt", "not a checkpoint at all, just text")).find("not a celldry checkpoint"),
            std::string::npos);
  EXPECT_NE(message((dir / "missing.ckpt").string()).find("cannot be opened"), std::string::npos);
  EXPECT_EQ(message(path), "accepted");
}

TEST(Restart, ACheckpointOfAnotherConfigurationIsRefusedNamingTheKey) {
  Model m;
  State s0;
  initialise(load_params("apple"), Resolution::Coarse, m, s0);
  const Checkpoint c = make_checkpoint(Simulation(m, s0), RunMonitor{});
  Model other;
  State s1;
  initialise(load_params("apple", {"fluid.viscosity_pa_s=0.2"}), Resolution::Coarse, other, s1);
  try {
    require_same_configuration(c, other, "x.ckpt");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("fluid.viscosity_pa_s"), std::string::npos) << e.what();
  }
}
