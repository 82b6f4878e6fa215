#include "io/checkpoint.hpp"

#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <type_traits>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "io/summary.hpp"

namespace celldry {
namespace {

constexpr char kMagic[12] = {'C', 'E', 'L', 'L', 'D', 'R', 'Y', 'C', 'K', 'P', 'T', '\0'};

std::uint64_t fnv1a(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : bytes) { h ^= c; h *= 1099511628211ull; }
  return h;
}

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    out_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void str(const std::string& s) { pod<std::uint64_t>(s.size()); out_.append(s); }
  template <class T>
  void vec(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod<std::uint64_t>(v.size());
    if (!v.empty()) out_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

class Reader {
 public:
  Reader(const std::string& b, std::string path) : b_(b), path_(std::move(path)) {}
  template <class T>
  T pod() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, b_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = pod<std::uint64_t>();
    need(n);
    std::string s = b_.substr(at_, n);
    at_ += n;
    return s;
  }
  template <class T>
  std::vector<T> vec() {
    const auto n = pod<std::uint64_t>();
    if (n > b_.size() / sizeof(T) + 1) fail("an array length is impossible");
    need(n * sizeof(T));
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), b_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  std::size_t at() const { return at_; }
  [[noreturn]] void fail(const std::string& why) const {
    throw IoError(fmt::format("checkpoint '{}' cannot be read: {}", path_, why));
  }

 private:
  void need(std::size_t n) const {
    if (at_ + n > b_.size()) fail("the file is truncated");
  }
  const std::string& b_;
  std::string path_;
  std::size_t at_ = 0;
};

void put_state(Writer& w, const State& s) {
  w.vec(s.xf); w.vec(s.vf); w.vec(s.rho); w.vec(s.mass);
  w.vec(s.xw); w.vec(s.vw); w.pod(s.wall_mass); w.vec(s.bond_ref);
  w.pod(s.h); w.pod(s.time); w.pod(s.step);
  for (double v : {s.x_over_x0, s.turgor, s.osmotic, s.contraction_factor, s.turgor_from, s.turgor_to, s.osmotic_from,
                   s.osmotic_to, s.factor_from, s.factor_to, s.ramp_time, s.verify_from})
    w.pod(v);
  w.pod<std::uint8_t>(s.damped ? 1 : 0);
}

State get_state(Reader& r) {
  State s;
  s.xf = r.vec<Vec3>(); s.vf = r.vec<Vec3>(); s.rho = r.vec<double>(); s.mass = r.vec<double>();
  s.xw = r.vec<Vec3>(); s.vw = r.vec<Vec3>(); s.wall_mass = r.pod<double>(); s.bond_ref = r.vec<double>();
  s.h = r.pod<double>(); s.time = r.pod<double>(); s.step = r.pod<std::int64_t>();
  for (double* v : {&s.x_over_x0, &s.turgor, &s.osmotic, &s.contraction_factor, &s.turgor_from, &s.turgor_to,
                    &s.osmotic_from, &s.osmotic_to, &s.factor_from, &s.factor_to, &s.ramp_time, &s.verify_from})
    *v = r.pod<double>();
  s.damped = r.pod<std::uint8_t>() != 0;
  if (s.vf.size() != s.xf.size() || s.rho.size() != s.xf.size() || s.mass.size() != s.xf.size() ||
      s.vw.size() != s.xw.size())
    r.fail("particle arrays of different lengths");
  return s;
}

}  // namespace

Checkpoint make_checkpoint(const Simulation& sim, const RunMonitor& monitor) {
  Checkpoint c;
  c.celldry_version = version_string();
  c.parameters_json = params_to_json(sim.model().p).dump();
  c.resolution = to_string(sim.model().resolution);
  c.state = sim.state();
  c.lists = sim.integrator_state();
  c.monitor = monitor;
  return c;
}

void write_checkpoint(const std::string& path, const Checkpoint& c) {
  Writer w;
  w.bytes().append(kMagic, sizeof(kMagic));
  w.pod(kCheckpointFormat);
  w.str(c.celldry_version);
  w.str(c.parameters_json);
  w.str(c.resolution);
  put_state(w, c.state);
  w.pod<std::uint8_t>(c.lists.lists_valid ? 1 : 0);
  w.vec(c.lists.xf_ref); w.vec(c.lists.xw_ref); w.pod(c.lists.h_ref);
  w.vec(c.lists.fluid_acceleration); w.vec(c.lists.wall_force);
  w.vec(c.monitor.history);
  w.pod(c.monitor.oscillating_checks);
  w.pod(c.monitor.wall_time);
  w.pod<std::uint8_t>(c.finished ? 1 : 0);
  const auto& o = c.outcome;
  w.pod<std::uint8_t>(o.steady ? 1 : 0);
  w.str(o.stop_reason); w.str(o.message);
  w.pod(o.steps); w.pod(o.simulated_time); w.pod(o.wall_time);
  w.pod<std::uint8_t>(o.health.ok ? 1 : 0);
  w.str(o.health.criterion); w.str(o.health.message); w.vec(o.health.particle_ids); w.pod(o.health.leaked_fluid);
  w.vec(o.history);
  w.pod(o.phases); w.pod(o.particles); w.pod(o.steps_this_run);
  w.pod(o.time_step); w.pod(o.damping_off_at);
  w.pod(o.threads); w.str(o.kernel_isa);
  w.pod(fnv1a(w.bytes()));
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
  Reader r(b, path);
  if (b.size() < sizeof(kMagic) + 12 || std::memcmp(b.data(), kMagic, sizeof(kMagic)) != 0)
    r.fail("not a celldry checkpoint");
  const std::string body = b.substr(0, b.size() - 8);
  std::uint64_t stored;
  std::memcpy(&stored, b.data() + b.size() - 8, 8);
  if (stored != fnv1a(body)) r.fail("the checksum does not match (corrupted or incompletely written file)");
  for (std::size_t i = 0; i < sizeof(kMagic); ++i) r.pod<char>();
  const auto format = r.pod<std::uint32_t>();
  if (format != kCheckpointFormat)
    r.fail(fmt::format("format version {}; this celldry reads version {}", format, kCheckpointFormat));
  Checkpoint c;
  c.celldry_version = r.str();
  c.parameters_json = r.str();
  c.resolution = r.str();
  c.state = get_state(r);
  c.lists.lists_valid = r.pod<std::uint8_t>() != 0;
  c.lists.xf_ref = r.vec<Vec3>(); c.lists.xw_ref = r.vec<Vec3>(); c.lists.h_ref = r.pod<double>();
  c.lists.fluid_acceleration = r.vec<Vec3>(); c.lists.wall_force = r.vec<Vec3>();
  c.monitor.history = r.vec<MonitorSample>();
  c.monitor.oscillating_checks = r.pod<int>();
  c.monitor.wall_time = r.pod<double>();
  c.finished = r.pod<std::uint8_t>() != 0;
  auto& o = c.outcome;
  o.steady = r.pod<std::uint8_t>() != 0;
  o.stop_reason = r.str(); o.message = r.str();
  o.steps = r.pod<std::int64_t>(); o.simulated_time = r.pod<double>(); o.wall_time = r.pod<double>();
  o.health.ok = r.pod<std::uint8_t>() != 0;
  o.health.criterion = r.str(); o.health.message = r.str(); o.health.particle_ids = r.vec<int>();
  o.health.leaked_fluid = r.pod<int>();
  o.history = r.vec<MonitorSample>();
  o.phases = r.pod<PhaseTimes>(); o.particles = r.pod<std::int64_t>(); o.steps_this_run = r.pod<std::int64_t>();
  o.time_step = r.pod<double>(); o.damping_off_at = r.pod<double>();
  o.threads = r.pod<int>(); o.kernel_isa = r.str();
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
  const auto now = params_to_json(model.p);
  const auto then = nlohmann::json::parse(c.parameters_json, nullptr, false);
  if (then.is_discarded()) throw IoError(fmt::format("checkpoint '{}': its parameter record is not JSON", path));
  for (auto it = now.begin(); it != now.end(); ++it)
    if (!then.contains(it.key()) || then.at(it.key()) != it.value())
      throw InputError(fmt::format(
          "checkpoint '{}' was written with {} = {}, this run has {}; allowed: the same configuration, or a new "
          "output folder (or --no-resume)",
          path, it.key(), then.contains(it.key()) ? then.at(it.key()).dump() : std::string("(absent)"),
          it.value().dump()));
}

}  // namespace celldry
