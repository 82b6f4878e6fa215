// Particle files people open in OVITO and ParaView:
//  - extended XYZ (one or more frames): type (fluid, wall, virtual: OVITO's particle types), Z
//    (1, 6, 0: an element label for ASE, which needs one), id, cell_id (0-based), position [um],
//    velocity [m/s], density [kg/m^3], pressure [Pa], mass [kg], radius [um]; the simulated time
//    and units in each header;
//  - LAMMPS data file (atom_style bond, units micro: um, pg, us) carrying the wall bonds;
//  - VTK XML PolyData (.vtp): fluid as vertices, wall as triangles, per-point fields (id, kind,
//    cell_id, velocity, density, pressure, mass); a .pvd
//    collection indexes frames by simulated time.
// Particle ids are stable across frames: fluid 1..nf, wall nf+1..nf+nw, virtual (bond-midpoint)
// sites after them.
#pragma once
#include <string>
#include <vector>

#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

enum class ParticleKind { Fluid = 0, Wall = 1, Virtual = 2 };

/// One particle of a frame, in SI units.
struct DumpParticle {
  ParticleKind kind;
  long id;
  int cell;  // the cell, from 0
  Vec3 x, v;
  double density, pressure, mass;
};

// `pressure` is every fluid particle's absolute pressure [Pa] (physics/pressure.hpp): the files
// write what they are given and evaluate no physics.

/// All particles of the state in id order (virtual sites when the model has them).
std::vector<DumpParticle> dump_particles(const Model& m, const State& s, const std::vector<double>& pressure);

/// One extended-XYZ frame (text, ends with a newline).
std::string xyz_frame(const Model& m, const State& s, const std::vector<double>& pressure);
/// LAMMPS data file of the state with the wall bonds.
std::string lammps_data(const Model& m, const State& s);
/// VTK XML PolyData (ASCII) of the state.
std::string vtp_file(const Model& m, const State& s, const std::vector<double>& pressure);
/// ParaView collection: (simulated time [s], file name relative to the .pvd) per frame.
std::string pvd_file(const std::vector<std::pair<double, std::string>>& frames);

/// Crash snapshot after a numerical failure: DIR/crash_last_good.{xyz,data,vtp,pvd} (the state at
/// the last health check that passed) and DIR/crash_at_failure.xyz (the state at the failure, with
/// an `offending` column: 1 for the particles the health check named, or the corners of the
/// triangles it named).
void write_crash_snapshot(const Model& m, const State& last_good, const std::vector<double>& last_good_pressure,
                          const State& at_failure, const std::vector<double>& failure_pressure,
                          const std::string& id_kind, const std::vector<int>& ids, const std::string& dir);

/// Writes final.xyz, final.data and final.vtp (+ final.pvd) of the state into dir, atomically.
void write_snapshot(const Model& m, const State& s, const std::vector<double>& pressure, const std::string& dir,
                    const std::string& stem = "final");

/// Trajectory of one state: appends XYZ frames to DIR/trajectory.xyz and writes
/// DIR/trajectory/frame_<n>.vtp with DIR/trajectory.pvd rewritten after every frame.
class TrajectoryWriter {
 public:
  explicit TrajectoryWriter(std::string dir);
  void write(const Model& m, const State& s, const std::vector<double>& pressure);
  int frames() const { return static_cast<int>(frames_.size()); }

 private:
  std::string dir_;
  std::vector<std::pair<double, std::string>> frames_;
};

}  // namespace celldry
