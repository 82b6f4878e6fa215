#include "run/checkpoint.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/archive.hpp"
#include "io/files.hpp"
#include "run/summary.hpp"

namespace celldry {
namespace {

constexpr char kMagic[12] = {'C', 'E', 'L', 'L', 'D', 'R', 'Y', 'C', 'K', 'P', 'T', '\0'};

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) { h ^= c; h *= 1099511628211ull; }
  return h;
}

/// Every cell's configuration, as the checkpoint records it.
nlohmann::json cells_json(const Model& m) {
  nlohmann::json cells = nlohmann::json::array();
  for (const auto& c : m.cells) cells.push_back(params_to_json(c.p));
  return cells;
}

}  // namespace

// One routine per checkpointed struct, for writing and reading alike (io/archive.hpp); structs
// of plain values (CellState, CellSample, PhaseTimes) are stored as their bytes.
template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, State>, int> = 0>
void serialize(Ar& ar, S& s) {
  ar(s.xf), ar(s.vf), ar(s.rho), ar(s.mass), ar(s.xw), ar(s.vw), ar(s.bond_ref), ar(s.cells), ar(s.lamella_broken_at);
  ar(s.time), ar(s.step), ar(s.ramp_time), ar(s.damped), ar(s.verify_from), ar(s.repacked_at);
  if constexpr (Ar::reading)
    if (s.vf.size() != s.xf.size() || s.rho.size() != s.xf.size() || s.mass.size() != s.xf.size() ||
        s.vw.size() != s.xw.size())
      ar.fail("particle arrays of different lengths");
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, IntegratorState>, int> = 0>
void serialize(Ar& ar, S& c) {
  ar(c.lists_valid), ar(c.xf_ref), ar(c.xw_ref), ar(c.h_ref), ar(c.fluid_acceleration), ar(c.wall_force);
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, MonitorSample>, int> = 0>
void serialize(Ar& ar, S& m) {
  ar(m.step), ar(m.time), ar(m.cells);
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, RunMonitor>, int> = 0>
void serialize(Ar& ar, S& m) {
  ar(m.history), ar(m.oscillating_checks), ar(m.wall_time);
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, HealthReport>, int> = 0>
void serialize(Ar& ar, S& h) {
  ar(h.ok), ar(h.criterion), ar(h.message), ar(h.particle_ids), ar(h.id_kind), ar(h.leaked_fluid);
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, RunOutcome>, int> = 0>
void serialize(Ar& ar, S& o) {
  ar(o.steady), ar(o.stop_reason), ar(o.message), ar(o.steps), ar(o.simulated_time), ar(o.wall_time), ar(o.health);
  ar(o.history), ar(o.phases), ar(o.particles), ar(o.steps_this_run), ar(o.threads), ar(o.kernel_isa);
  ar(o.time_step), ar(o.damping_off_at);
}

template <class Ar, class S, std::enable_if_t<std::is_same_v<std::remove_const_t<S>, Checkpoint>, int> = 0>
void serialize(Ar& ar, S& c) {
  ar(c.celldry_version), ar(c.parameters_json), ar(c.resolution), ar(c.state), ar(c.lists), ar(c.monitor);
  ar(c.finished), ar(c.outcome);
}

Checkpoint make_checkpoint(const Simulation& sim, const RunMonitor& monitor) {
  Checkpoint c;
  c.celldry_version = version_string();
  c.parameters_json = cells_json(sim.model()).dump();
  c.resolution = to_string(sim.model().resolution);
  c.state = sim.state();
  c.lists = sim.integrator_state();
  c.monitor = monitor;
  return c;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  ArchiveWriter w;
  w.raw(kMagic, sizeof(kMagic));
  w(kCheckpointFormat);
  w(c);
  w(fnv1a(w.bytes()));
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::exists(path, ec)) fs::rename(path, path + ".prev", ec);  // keep the previous checkpoint
  write_file_atomic(path, w.bytes());
}

Checkpoint read_checkpoint(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(fmt::format("checkpoint '{}' cannot be opened", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string b = ss.str();
  const std::string body = b.size() >= 8 ? b.substr(0, b.size() - 8) : std::string();
  ArchiveReader r(body, path);
  if (b.size() < sizeof(kMagic) + 12 || std::memcmp(b.data(), kMagic, sizeof(kMagic)) != 0)
    r.fail("not a celldry checkpoint");
  std::uint64_t stored;
  std::memcpy(&stored, b.data() + b.size() - 8, 8);
  if (stored != fnv1a(body)) r.fail("the checksum does not match (corrupted or incompletely written file)");
  char magic[sizeof(kMagic)];
  r.raw(magic, sizeof(kMagic));
  std::uint32_t format = 0;
  r(format);
  if (format != kCheckpointFormat)
    r.fail(fmt::format("format version {}; this celldry reads version {}", format, kCheckpointFormat));
  Checkpoint c;
  r(c);
  if (r.at() != body.size()) r.fail("unexpected bytes after the data");
  return c;
}

void require_same_configuration(const Checkpoint& c, const Model& model, const std::string& path) {
  if (c.celldry_version != version_string())
    throw InputError(fmt::format("checkpoint '{}' was written by celldry {}, this is celldry {}; allowed: the same "
                                 "version, or a new output folder (or --no-resume)",
                                 path, c.celldry_version, version_string()));
  if (c.resolution != to_string(model.resolution))
    throw InputError(fmt::format("checkpoint '{}' was written at {} resolution, this run is at {}; allowed: the same "
                                 "resolution, or a new output folder (or --no-resume)",
                                 path, c.resolution, to_string(model.resolution)));
  const auto now = cells_json(model);
  const auto then = nlohmann::json::parse(c.parameters_json, nullptr, false);
  if (then.is_discarded() || !then.is_array())
    throw IoError(fmt::format("checkpoint '{}': its parameter record is not a JSON array", path));
  if (then.size() != now.size())
    throw InputError(fmt::format("checkpoint '{}' was written for a system of {} cells, this run has {}; allowed: the "
                                 "same system, or a new output folder (or --no-resume)",
                                 path, then.size(), now.size()));
  for (std::size_t cell = 0; cell < now.size(); ++cell)
    for (auto it = now[cell].begin(); it != now[cell].end(); ++it) {
      const auto& was = then[cell];
      if (was.contains(it.key()) && was.at(it.key()) == it.value()) continue;
      throw InputError(fmt::format(
          "checkpoint '{}' was written with {}{} = {}, this run has {}; allowed: the same configuration, or a new "
          "output folder (or --no-resume)",
          path, now.size() > 1 ? fmt::format("cell {}: ", cell) : "", it.key(),
          was.contains(it.key()) ? was.at(it.key()).dump() : std::string("(absent)"), it.value().dump()));
    }
}

void check_checkpoint_every(std::int64_t every, const Params& p, const std::string& source) {
  if (every < 0 || (every > 0 && every % p.check_interval != 0))
    throw InputError(fmt::format("{} = {} is not allowed; allowed: 0 (none) or a multiple of numerics.check_interval = {}",
                                 source, every, p.check_interval));
}

}  // namespace celldry
