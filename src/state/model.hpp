// The model: resolved parameters, the resolution actually used, the wall topology and every
// derived constant (wall-fluid gap, force prefactors, masses). Immutable during a run.
#pragma once
#include <string>
#include <vector>

#include "config/params.hpp"
#include "state/size.hpp"
#include "state/state.hpp"

namespace celldry {

struct TimeStepLimits {
  double sound_speed = 0;  // c0 = sqrt(n K / rho0) [m/s]
  double cfl = 0;          // 0.25 h / c0 [s]
  double viscous = 0;      // 0.125 h^2 rho0 / mu [s]
  double wall_spring = 0;  // 2 / omega_max of the undamped wall at its rest lengths [s]
  // Damped wall at its most contracted target length (X/X0 -> 0): velocity Verlet with the
  // bond damping taken at the half-step velocity is stable for omega^2 dt^2 + 2 c dt < 4, with
  // omega^2 and c the largest eigenvalues of the wall's stiffness and damping operators over the
  // particle mass (power iteration). The binding wall limit for dried states. [s]
  double wall_damped = 0;
  double omega_max = 0;    // [rad/s] at the most contracted state
  double damping_rate_max = 0;  // c [1/s]
  double coupling = 0;     // 2 / omega of a fluid particle on the wall-fluid repulsion at 0.9 r0 [s]
  double min() const;
};

struct Model {
  Params p;
  Resolution resolution = Resolution::Paper;
  int n_fluid = 0, n_wall = 0;
  double h0 = 0;              // smoothing length at this resolution [m]
  double R0 = 0;              // initial wall radius [m]
  double fluid_spacing = 0;   // initial fluid lattice spacing [m]
  double fluid_mass0 = 0;     // initial fluid particle mass [kg]
  double site_area = 0;       // wall area per wall particle 4 pi R0^2 / n_w [m^2]
  double r0 = 0, rcut = 0;    // wall-fluid gap and attraction cut-off [m]
  double f0_rep = 0, f0_att = 0;  // LJ prefactors [N m]
  bool virtual_sites = true;
  WallTopology top;
  std::vector<double> bond_coeff;  // stiff-bond prefactor c per bond [N]
  TimeStepLimits limits;
  /// The time step the integrator uses [s]: numerics.time_step_s under steady.method = dynamic,
  /// relaxation.time_step_safety * limits.min() under steady.method = relaxation.
  double dt = 0;
  bool relaxation() const { return p.relaxation(); }
};

/// Builds the model and the initial particle configuration (MODEL section 3). Throws InputError
/// if numerics.time_step_s (the dynamic method's step) exceeds a stability limit.
void initialise(const Params& p, Resolution res, Model& model, State& state);

}  // namespace celldry
