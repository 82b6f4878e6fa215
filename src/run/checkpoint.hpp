// Checkpoints: everything that evolves, in a versioned binary file written atomically, so that a
// restarted run continues bit for bit. Layout (io/archive.hpp, little-endian as the machine
// writes it):
//   "CELLDRYCKPT\0" | u32 format version | the Checkpoint's fields, in the order of its
//   serialize routine (checkpoint.cpp) | u64 FNV-1a of all the bytes before it.
// A file of another format version, a truncated or a corrupted file is refused with IoError.
#pragma once
#include <cstdint>
#include <string>

#include "run/simulation.hpp"

namespace celldry {

/// The version of the layout; a file of another is refused. 4: systems of several cells (per-cell
/// drying state, smoothing length and monitor samples); 5: water-loss drying state; 6: the
/// middle-lamella bonds broken so far (tissue); 7: the sealed content of the compression test; 8:
/// whether the state's fluid has been packed again (procedure.fluid_repack_iterations).
constexpr std::uint32_t kCheckpointFormat = 8;

struct Checkpoint {
  std::string celldry_version;
  std::string parameters_json;  // every cell's resolved configuration (a JSON array): must match on restart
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

/// Throws InputError (naming `source`, e.g. --checkpoint-every) unless `every` is 0 (no checkpoints)
/// or a multiple of numerics.check_interval, where a checkpoint can be taken.
void check_checkpoint_every(std::int64_t every, const Params& p, const std::string& source);

/// Throws InputError naming the first differing parameter if the checkpoint was written by another
/// celldry version or with a different configuration or resolution than `model`.
void require_same_configuration(const Checkpoint& c, const Model& model, const std::string& path);

}  // namespace celldry
