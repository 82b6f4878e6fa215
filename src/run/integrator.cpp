#include "run/integrator.hpp"

#include "run/tissue.hpp"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "physics/cell_contact.hpp"
#include "physics/contraction.hpp"
#include "physics/pressure.hpp"
#include "run/health.hpp"
#include "run/tissue.hpp"

namespace celldry {

namespace {
using Clock = std::chrono::steady_clock;
}  // namespace

Integrator::Integrator(Model model, State state) : m_(std::move(model)), s_(std::move(state)) {
  for (const auto& c : m_.cells) wall_kick_.push_back(0.5 * m_.dt * (1.0 / c.wall_mass));
  smoothing_sums_.resize(m_.cells.size());
  refresh_forces();
}

void Integrator::update_smoothing_length(const Team& team) {
  const int nv = s_.n_wall();
  // h0 D/D0, D/D0 the wall's mean distance from its centroid over R0 (D0 the initial diameter
  // 2 R0). Both sums add each cell's vertices in index order, each thread its own block in turn
  // (the block its drift wrote), so h has the same bits for any team size.
  const auto cells_in = [&](int lo, int hi, auto&& add) {
    for (int c = 0; c < m_.n_cells(); ++c) {
      const int first = std::max(lo, m_.cells[c].wall.begin), last = std::min(hi, m_.cells[c].wall.end);
      if (first < last || team.rank == 0) add(c, first, last);
    }
  };
  team.in_rank_order(nv, [&](int lo, int hi) {
    cells_in(lo, hi, [&](int c, int first, int last) {
      Vec3 sum = team.rank == 0 || first == m_.cells[c].wall.begin ? Vec3{} : smoothing_sums_[c].position;
      for (int i = first; i < last; ++i) sum += s_.xw[i];
      smoothing_sums_[c].position = sum;
    });
  });
  team.in_rank_order(nv, [&](int lo, int hi) {
    cells_in(lo, hi, [&](int c, int first, int last) {
      const Vec3 centre = smoothing_sums_[c].position / m_.cells[c].n_wall();
      double sum = team.rank == 0 || first == m_.cells[c].wall.begin ? 0.0 : smoothing_sums_[c].distance;
      for (int i = first; i < last; ++i) sum += norm(s_.xw[i] - centre);
      smoothing_sums_[c].distance = sum;
    });
  });
  if (team.rank == 0)
    for (int c = 0; c < m_.n_cells(); ++c) {
      const CellModel& cell = m_.cells[c];
      s_.cells[c].h = cell.p.smoothing_follows_diameter ? cell.h0 * (smoothing_sums_[c].distance / cell.n_wall()) / cell.R0
                                                        : cell.h0;
    }
}

void Integrator::update_drying() {
  for (int k = 0; k < m_.n_cells(); ++k) {
    CellState& c = s_.cells[k];
    c.turgor = law::ramped(c.turgor_from, c.turgor_to, s_.time, s_.ramp_time);
    c.osmotic = law::ramped(c.osmotic_from, c.osmotic_to, s_.time, s_.ramp_time);
    c.contraction_factor = law::ramped(c.factor_from, c.factor_to, s_.time, s_.ramp_time);
    c.rest_factor = law::ramped(c.rest_factor_from, c.rest_factor_to, s_.time, s_.ramp_time);
    // water-loss drying: the fluid's masses follow the mass factor (all by the same ratio)
    const double mass_factor = law::ramped(c.mass_factor_from, c.mass_factor_to, s_.time, s_.ramp_time);
    if (mass_factor != c.mass_factor) {
      const double r = mass_factor / c.mass_factor;
      for (int i = m_.cells[k].fluid.begin; i < m_.cells[k].fluid.end; ++i) s_.mass[i] *= r;
      c.mass_factor = mass_factor;
    }
    // the wall's load: the turgor, or the pressure of a cell that holds its water
    c.traction = c.holds_water ? held_water_pressure(m_, s_, k) : c.sealed ? sealed_pressure(m_, s_, k) : c.turgor;
    // a sealed cell's SPH particles fill it at its gauge's reference (gauge_reference: the content's
    // pressure, or under the mirror the turgor at the sealing): their mass transfer's equilibrium
    // P = -Pi, as it is the turgor in any other state
    if (c.sealed) c.osmotic = -gauge_reference(m_, c);
  }
  // the compression test's plates move over the same ramp
  Plates& pl = s_.plates;
  if (pl.active) {
    pl.lower = law::ramped(pl.lower_from, pl.lower_to, s_.time, s_.ramp_time);
    pl.upper = law::ramped(pl.upper_from, pl.upper_to, s_.time, s_.ramp_time);
  }
}

void Integrator::form_lamella() {
  celldry::form_lamella(m_, s_, true);
  w_.tissue_rows_at_build = -1;  // the rows the tissue's forces reach include the bonded particles
  refresh_forces();
}

void Integrator::refresh_forces() {
  TeamBarrier barrier;
  update_smoothing_length(Team{barrier, 1, 0});
  compute_forces(m_, s_, w_, ForceSwitches{}, imposed_);
}

void Integrator::set_imposed_pressure(double pressure_pa) {
  imposed_.active = pressure_pa != 0.0;
  imposed_.pressure = pressure_pa;
  refresh_forces();
}

void Integrator::step(bool record_half_step) {
  const double dt = m_.dt;
  const int nf = s_.n_fluid(), nv = s_.n_wall();
  const int* wall_cell = m_.wall_cell.data();
  const double* wall_kick = wall_kick_.data();
  // relaxation stage: dv/dt = -rate v, integrated exactly over the step (operator splitting) after
  // the second half kick; a tissue's cells move against each other on much softer springs than a
  // wall's, and take their own, lower rate
  const bool damped = s_.damped;
  // the summation density of the positions the forces were computed at, or the continuity update
  const bool summation = m_.p.density_method == DensityMethod::summation;
  const double rate = m_.tissue.active() ? m_.p.tissue_damping_rate : m_.p.relaxation_rate;
  const double f = damped ? std::exp(-rate * dt) : 1.0;
  const auto second_half_kick = [&] {
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) {
      s_.vf[i] += w_.af[i] * (0.5 * dt);
      if (damped) s_.vf[i] *= f;
      s_.rho[i] = summation ? w_.density[i] : s_.rho[i] + w_.drho[i] * dt;
      s_.mass[i] += w_.dmass[i] * dt;
    }
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nv; ++i) {
      s_.vw[i] += w_.fw[i] * wall_kick[wall_cell[i]];
      if (damped) s_.vw[i] *= f;
    }
  };
  // One parallel region for the whole step: half kick and drift, the serial updates on one
  // thread, the forces (compute_forces_in_team), the second half kick. Only when the Verlet lists
  // have expired (rarely) does the region end after the list test, and the lists are rebuilt
  // outside it, the forces and the kick following in a second.
  auto t0 = Clock::now();
  TeamBarrier barrier;
  bool forces_done = false;
  Clock::time_point kick_start{};
  // the forces, then (when they are done) the second half kick; forces_done tells the caller
  const auto forces_and_kick = [&](const Team& team) {
    const bool done = compute_forces_in_team(m_, s_, w_, team, ForceSwitches{}, imposed_);
    if (done) {
      if (team.rank == 0) kick_start = Clock::now();
      second_half_kick();
    }
    if (team.rank == 0) forces_done = done;
  };
#pragma omp parallel
  {
    const Team team = Team::current(barrier);
#pragma omp for schedule(static) nowait
    for (int i = 0; i < nf; ++i) {
      s_.vf[i] += w_.af[i] * (0.5 * dt);
      s_.xf[i] += s_.vf[i] * dt;
    }
    {
      const auto [lo, hi] = team.block(nv);  // the blocks update_smoothing_length reads
      for (int i = lo; i < hi; ++i) {
        s_.vw[i] += w_.fw[i] * wall_kick[wall_cell[i]];
        s_.xw[i] += s_.vw[i] * dt;
      }
    }
    team.sync();
    if (team.rank == 0) {
      if (record_half_step) wall_half_step_rms_ = largest_cell_rms_speed(m_, s_.vw, s_.plates.active ? &s_.xw : nullptr);
      s_.time += dt;
      ++s_.step;
      update_drying();
      if (!m_.tissue.lamella.empty()) break_stretched_lamella(m_, s_);
      w_.times.integrate += std::chrono::duration<double>(Clock::now() - t0).count();
    }
    update_smoothing_length(team);
    team.sync();
    forces_and_kick(team);
  }
  if (!forces_done) {
    rebuild_expired_lists(m_, s_, w_);
    TeamBarrier barrier2;
#pragma omp parallel
    forces_and_kick(Team::current(barrier2));
    // nothing has moved since the rebuild, so the test cannot fail again
    if (!forces_done) throw std::logic_error("the Verlet lists expired right after their rebuild");
  }
  w_.times.integrate += std::chrono::duration<double>(Clock::now() - kick_start).count();
}

int break_stretched_lamella(const Model& m, State& s) {
  const TissueModel& T = m.tissue;
  int broken = 0;
  for (std::size_t b = 0; b < T.lamella.size(); ++b) {
    if (s.lamella_broken_at[b] >= 0) continue;
    const law::LamellaBond bond{T.lamella_l0[b], T.lamella_k[b], T.lamella_thickness};
    if (bond.strain(norm(s.xw[T.lamella[b][0]] - s.xw[T.lamella[b][1]])) > T.lamella_breaking_strain) {
      s.lamella_broken_at[b] = s.step;
      ++broken;
    }
  }
  return broken;
}

void Integrator::restore(const State& state, const IntegratorState& carried) {
  if (state.n_fluid() != s_.n_fluid() || state.n_wall() != s_.n_wall() || state.n_cells() != s_.n_cells())
    throw std::invalid_argument("restore: the checkpoint has other particle counts than the model");
  s_ = state;
  if (carried.lists_valid) {
    State at_ref = s_;
    at_ref.xf = carried.xf_ref;
    at_ref.xw = carried.xw_ref;
    for (int c = 0; c < at_ref.n_cells() && c < static_cast<int>(carried.h_ref.size()); ++c) at_ref.cells[c].h = carried.h_ref[c];
    rebuild_neighbour_lists(m_, at_ref, w_);
  } else {
    w_.lists.valid = false;
  }
  refresh_forces();
  if (carried.fluid_acceleration.size() == s_.xf.size() && carried.wall_force.size() == s_.xw.size()) {
    w_.af = carried.fluid_acceleration;
    w_.fw = carried.wall_force;
  }
}

IntegratorState Integrator::carried() const {
  return IntegratorState{w_.lists.valid, w_.lists.xf_ref, w_.lists.xw_ref, w_.lists.h_ref, w_.af, w_.fw};
}

}  // namespace celldry
