// Checkpoints and restart (label "long"): an interrupted and restarted run ends bit for bit where
// the uninterrupted one ends; damaged or foreign checkpoints and other configurations are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "run/setup.hpp"
#include "core/error.hpp"
#include "run/checkpoint.hpp"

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

namespace {

/// The uninterrupted reference: the fresh state, then X/X0 = 0.5 (the drying ramp is crossed).
struct Reference {
  Model m;
  State s0;
  Simulation fresh_steady;
  Simulation dried;
  RunOutcome full;
};

Reference reference(const std::string& method, std::vector<std::string> sets = {}) {
  Model m;
  State s0;
  sets.push_back("steady.method=" + method);
  initialise(load_params("apple", sets), Resolution::Coarse, m, s0);
  Simulation ref(m, s0);
  ref.set_moisture(1.0);
  EXPECT_TRUE(ref.run_to_steady().steady);
  ref.record_fresh_reference();
  Simulation fresh_steady = ref;
  ref.set_moisture(0.5);
  RunOutcome full = ref.run_to_steady();
  EXPECT_TRUE(full.steady) << full.message;
  return Reference{m, s0, fresh_steady, ref, full};
}

/// The same dried state, checkpointed every `every` steps and killed at step `kill`; then a new
/// bare simulation restores the last checkpoint (expected at step `expect_at`) and finishes.
void expect_restart_is_bit_for_bit(const Reference& r, const std::string& name, std::int64_t every,
                                   std::int64_t kill, std::int64_t expect_at, bool expect_damped) {
  SCOPED_TRACE(name);
  const fs::path dir = tmp(name);
  const std::string ck = (dir / "checkpoint.ckpt").string();
  Simulation a = r.fresh_steady;
  a.set_moisture(0.5);
  a.set_checkpointer(every, [&](const Simulation& s, const RunMonitor& mon) { write_checkpoint(ck, make_checkpoint(s, mon)); });
  a.set_observer(kill, [kill](const Simulation& s) {
    if (s.state().step == kill) throw Interrupted();
  });
  EXPECT_THROW(a.run_to_steady(), Interrupted);
  ASSERT_TRUE(fs::exists(ck));
  ASSERT_TRUE(fs::exists(ck + ".prev"));  // the last two are kept

  const Checkpoint c = read_checkpoint(ck);
  EXPECT_EQ(c.state.step, expect_at);
  EXPECT_EQ(c.state.damped, expect_damped);
  require_same_configuration(c, r.m, ck);  // same model: accepted
  Simulation b(r.m, r.s0);  // a new process: a bare simulation of the same model
  b.restore(c.state, c.lists);
  const RunOutcome rest = b.run_to_steady({}, &c.monitor);
  ASSERT_TRUE(rest.steady) << rest.message;
  EXPECT_EQ(rest.steps, r.full.steps);
  EXPECT_EQ(rest.history.size(), r.full.history.size());
  EXPECT_EQ(rest.damping_off_at, r.full.damping_off_at);
  expect_identical(b.state(), r.dried.state());
}

}  // namespace

TEST(Restart, InterruptedAndRestartedRunEqualsTheUninterruptedOneBitForBit) {
  // the paper-faithful dynamic method: killed at step 7300, mid-ramp
  const Reference r = reference("dynamic");
  expect_restart_is_bit_for_bit(r, "bits", 2000, 7300, 6000, false);
}

TEST(Restart, RelaxationMethodRestartsBitForBitInBothStages) {
  const Reference r = reference("relaxation");
  ASSERT_GT(r.full.damping_off_at, 0.0);
  const int interval = r.m.p.check_interval;
  const auto off = static_cast<std::int64_t>(std::llround(r.full.damping_off_at / r.m.dt));  // a check step
  ASSERT_EQ(off % interval, 0);
  ASSERT_GT(r.full.steps, off);
  // killed during the undamped verification: restored from the check at which the damping went off
  expect_restart_is_bit_for_bit(r, "bits-verify", interval, off + interval / 2, off, false);
  // killed during the damped stage: restored from the check before it
  ASSERT_GE(off, 2 * interval) << "the damped stage is too short to be interrupted in this test";
  expect_restart_is_bit_for_bit(r, "bits-damped", interval, off - interval / 2, off - interval, true);
}

TEST(Restart, SummationDensityRestartsBitForBit) {
  // the summed density is recomputed from the restored positions and masses, and the fluid-wall
  // lists from the checkpoint's reference positions: the same steps as without the interruption
  const Reference r = reference("relaxation", {"fluid.density_method=summation", "procedure.fluid_packing_iterations=100"});
  const int interval = r.m.p.check_interval;
  const auto off = static_cast<std::int64_t>(std::llround(r.full.damping_off_at / r.m.dt));
  ASSERT_GE(off, 2 * interval);
  expect_restart_is_bit_for_bit(r, "bits-summation", interval, off - interval / 2, off - interval, true);
}

TEST(Restart, TheConsistentFluidRestartsBitForBitAfterItsRepacking) {
  // consistent_fluid_sets(): the fluid is packed again once the damped stage first settles. A run
  // restored from a check after the re-packing must not pack again (State::repacked_at is
  // checkpointed), and its steady window must still start at the re-packing
  const Reference r = reference("relaxation", consistent_fluid_sets());
  const State& end = r.dried.state();
  ASSERT_GT(end.repacked_at, 0.0);
  const int interval = r.m.p.check_interval;
  const auto repacked = static_cast<std::int64_t>(std::llround(end.repacked_at / r.m.dt));
  const auto off = static_cast<std::int64_t>(std::llround(r.full.damping_off_at / r.m.dt));
  ASSERT_GE(off, repacked + interval) << "no check between the re-packing and the end of the damped stage";
  expect_restart_is_bit_for_bit(r, "bits-repacked", interval, repacked + interval / 2, repacked, true);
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
