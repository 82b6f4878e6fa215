// Checkpoints (issue 6): everything that evolves, in a versioned binary file written atomically,
// so that a restarted run continues bit for bit. Layout (little-endian, as the machine writes it):
//   "CELLDRYCKPT\0" | u32 format version | string celldry version | string parameters (JSON) |
//   string resolution | state | integrator state (list reference, accelerations) | monitor | outcome |
//   u64 FNV-1a of all
//   the bytes before it.
// A file of another format version, a truncated or a corrupted file is refused with IoError.
#pragma once
#include <cstdint>
#include <string>

#include "run/simulation.hpp"

namespace celldry {

constexpr std::uint32_t kCheckpointFormat = 3;  // 2: the relaxation stage (State::damped, verify_from); 3: the run's threads and kernel instruction set

struct Checkpoint {
  std::string celldry_version;
  std::string parameters_json;  // params_to_json(model.p).dump(): must match on restart
  std::string resolution;
  State state;
  IntegratorState lists;
  RunMonitor monitor;
  bool finished = false;  // a finished state (steady or failed): `outcome` is its result
  RunOutcome outcome;
};

Checkpoint make_checkpoint(const Simulation& sim, const RunMonitor& monitor);

/// Writes atomically (temporary file, then rename); the file it replaces is kept as path + ".prev",
/// so the last two checkpoints exist. Throws IoError.
void write_checkpoint(const std::string& path, const Checkpoint& c);
/// Throws IoError for a missing, foreign, truncated or corrupted file.
Checkpoint read_checkpoint(const std::string& path);

/// Throws InputError naming the first differing parameter if the checkpoint was written by another
/// celldry version or with a different configuration or resolution than `model`.
void require_same_configuration(const Checkpoint& c, const Model& model, const std::string& path);

}  // namespace celldry
