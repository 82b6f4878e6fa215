// The compression test (docs/model.md 15): a cell, or a tissue block, at any dryness, pressed
// between two rigid, flat, frictionless plates normal to z, in displacement steps each run to its
// steady state (the quasi-static test): undrained, drained, or timed (a closing speed and a hold,
// the water leaving through the wall meanwhile).
#pragma once
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "run/procedure.hpp"
#include "run/setup.hpp"

namespace celldry {

/// What the plates and the wall carry in one state of the test (measure_compression).
struct CompressionMeasurements {
  double lower = 0, upper = 0;  // the plates' faces [m]
  // the force the cell exerts on each plate, positive when it pushes the plate away (the lower
  // plate down, the upper plate up) [N]
  double force_lower = 0, force_upper = 0;
  // the contact area on each plate: the projected vertex areas (a third of each incident
  // triangle's) of the wall particles the plate pushes [m^2], and their number
  double area_lower = 0, area_upper = 0;
  int contacts_lower = 0, contacts_upper = 0;
  // sum over those wall particles of their cell's wall pressure times their area, each plate [N]:
  // the force a membrane between frictionless plates would put on it (F = P A)
  double pressure_force_lower = 0, pressure_force_upper = 0;
  // bending's part of each plate force [N]: at rest the plate's push on its contact particles
  // balances every other force on them, and this is the bending forces' share of that balance
  double bending_force_lower = 0, bending_force_upper = 0;
  // the same of the bonds' tension (stiff bond and contraction) [N]: the membrane's part
  double membrane_force_lower = 0, membrane_force_upper = 0;
  // the part of membrane_force_* from the bonds under compression (a negative tension: in a fresh
  // wall, shorter than their rest length), which push the contact particles onto the plate where
  // bonds in tension pull them off it [N]. A membrane in tension leaves a frictionless plate
  // tangentially and F = P A; a wall compressed along the contact line does not (docs/model.md 15).
  double membrane_compression_force_lower = 0, membrane_compression_force_upper = 0;
  double pressure = 0;        // the pressure on the wall: the cells' mean, volume-weighted [Pa]
  double fluid_pressure = 0;  // the SPH fluid's volume-weighted mean pressure [Pa]
  double volume = 0;          // the cells' volume inside their walls [m^3]
  double wall_area = 0;       // the cells' wall area, through which water leaves [m^2]
  double fluid_mass = 0;      // [kg]
  // the largest principal stretch of any wall triangle against its unstressed shape (the initial
  // mesh's bond lengths, times the rest factor of wall.hygro_shrinkage), the triangle and its
  // centroid [m]
  double max_stretch = 0;
  int max_stretch_triangle = -1;
  Vec3 max_stretch_at;
  // the smallest principal stretch of any wall triangle against the same shape, its triangle and
  // centroid [m]: below 1 the wall is compressed in that direction (a thin wall would wrinkle)
  double min_stretch = 0;
  int min_stretch_triangle = -1;
  Vec3 min_stretch_at;
  double wall_energy = 0;  // the walls' stored elastic energy: bonds, contraction, bending [J]
  double deepest_overlap = 0;  // the largest overlap of a wall particle into a plate's range [m]
  /// The plate force both plates agree on (their mean) [N].
  double force() const { return 0.5 * (force_lower + force_upper); }
  double area() const { return 0.5 * (area_lower + area_upper); }
  /// F / (P A) - 1 (0 without contact).
  double pressure_area_error() const {
    const double pa = 0.5 * (pressure_force_lower + pressure_force_upper);
    return pa > 0 ? force() / pa - 1.0 : 0.0;
  }
  /// The bending forces' share of P A [-].
  double bending_share() const {
    const double pa = 0.5 * (pressure_force_lower + pressure_force_upper);
    return pa > 0 ? 0.5 * (bending_force_lower + bending_force_upper) / pa : 0.0;
  }
  /// The bonds' tension's share of P A [-]: with the pressure's and bending's, what the plate force
  /// is made of at rest (the dashpot vanishes; the fluid pushes the wall only where it is within
  /// the wall-fluid gap).
  double membrane_share() const {
    const double pa = 0.5 * (pressure_force_lower + pressure_force_upper);
    return pa > 0 ? 0.5 * (membrane_force_lower + membrane_force_upper) / pa : 0.0;
  }
  /// The compressed bonds' part of membrane_share [-] (positive: onto the plates).
  double membrane_compression_share() const {
    const double pa = 0.5 * (pressure_force_lower + pressure_force_upper);
    return pa > 0 ? 0.5 * (membrane_compression_force_lower + membrane_compression_force_upper) / pa : 0.0;
  }
};

/// The plates of `s` and the wall's response, measured in state s of model m.
CompressionMeasurements measure_compression(const Model& m, const State& s);

/// Plates just touching the wall of state s, with the range and stiffness of p's compression.*
/// keys: each plate's push reaches the wall's extreme particle along z and no further.
Plates touching_plates(const Model& m, const State& s, const Params& p);

/// One row of the test: a plate position, and under drainage = timed a time, run to its steady
/// state.
struct CompressionStep {
  std::string phase;         // start | load | hold | unload
  double time = 0;           // the test's time, timed drainage (NaN in the undrained and drained limits) [s]
  double displacement = 0;   // the plates' total displacement from touching [m]
  double strain = 0;         // displacement over the uncompressed height
  // the water the cells hold: the sealed contents' mass (undrained, timed) or the fluid's
  // (drained) [kg]
  double content_mass = 0;
  // timed drainage, a step whose interval let water cross the wall: the cells' compliance dV/dP at
  // fixed plates (their sum) and the relaxation time C / (L_p A) of their pressure (the
  // volume-weighted mean), both measured over the interval; NaN otherwise
  double compliance = std::numeric_limits<double>::quiet_NaN();     // [m^3/Pa]
  double relaxation_time = std::numeric_limits<double>::quiet_NaN();  // [s]
  int solves = 0;          // the steady runs this row took (timed: the plates' move, then the water's)
  bool water_converged = true;  // timed: the water's secant iteration met its tolerance
  RunOutcome outcome;      // its time steps and wall time are the sums over the row's runs
  CompressionMeasurements measured;
  Measurements metrics;  // the cells' own measurements (volume, shape, MCE)
  bool ok() const { return outcome.steady; }
};

struct CompressionResult {
  StateResult fresh;                  // the fresh steady state
  std::optional<StateResult> dried;   // the dried state the test starts from (X/X0 < 1)
  std::vector<CompressionStep> steps;  // start, loading, then unloading
  double x_over_x0 = 1;
  double height = 0;  // the uncompressed height: the wall's extent along z [m]
  double plate_range = 0, plate_stiffness = 0, plate_damping = 0;  // the plates' law [m], [N/m], [N s/m]
  Drainage drainage = Drainage::undrained;
  double permeability = 0;  // timed: the wall's hydraulic conductivity L_p [m/(Pa s)]
  double speed = 0, hold = 0;  // timed: the plates' closing speed [m/s] and the hold [s]
  // the wall-failure indicator: the first step whose largest stretch passed
  // compression.failure_stretch (-1: none), with the strain of the step before it
  int failure_step = -1;
  double failure_strain_before = 0;
  double wall_time = 0;
  int n_cells = 0, n_fluid = 0, n_wall = 0;
  bool all_ok() const;
  const StateResult& start() const { return dried ? *dried : fresh; }
};

struct CompressionOutput {
  std::string dir;   // DIR/compression.csv, compression.json, step_<k>/final.*
  LogFn log;
  ProgressFn progress;
};

/// Runs the test p describes (compression.*) on the system `model`/`initial` (a cell or a tissue):
/// the fresh state, the dried state X/X0 = x (if x < 1), then the plates' steps, a hold and the
/// unloading. Writes its files to out.dir, the tables after every step. Throws InputError for a
/// combination it cannot run (drained or timed water-loss drying, a speed or a hold without timed
/// drainage, plates or a content too stiff for the time step).
CompressionResult run_compression(const Model& model, const State& initial, const Params& p, double x,
                                  const CompressionOutput& out);

/// Refuses, with an InputError naming the key, a combination run_compression cannot run (the
/// moisture x, drained or timed water-loss drying, a speed or a hold without timed drainage, plates
/// too stiff for the time step); run_compression calls it before anything runs.
void check_compression(const Model& model, const Params& p, double x);

/// The wall-failure indicator of r in words: where a triangle's stretch first passed
/// compression.failure_stretch (at the start, or between two steps' strains), or that none did.
std::string wall_failure_text(const CompressionResult& r, const Params& p);

/// compression.csv's text.
std::string compression_csv(const CompressionResult& r, const Params& p);

}  // namespace celldry
