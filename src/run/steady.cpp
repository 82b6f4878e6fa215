#include "run/steady.hpp"

#include <algorithm>
#include <cmath>

namespace celldry {
namespace {
/// The larger of two drifts; a NaN (a broken measurement) wins, so that it is never steady.
double worse(double a, double b) { return std::isnan(b) || b > a ? b : a; }
}  // namespace

SteadyStateDetector::SteadyStateDetector(const Params& p, double dt)
    : p_(p), dt_(dt), window_(p.relaxation() ? p.relaxation_window : p.steady_window), min_time_(p.relaxation() ? 0.0 : p.min_time) {}

Drifts SteadyStateDetector::drifts(const std::vector<MonitorSample>& history, const MonitorSample& now,
                                   const State& s) const {
  Drifts d;
  const MonitorSample* old = nullptr;
  for (auto it = history.rbegin(); it != history.rend(); ++it)
    if (it->time <= now.time - window_ + 0.5 * dt_) {
      if (it->time >= std::max(s.verify_from, s.repacked_at) - 0.5 * dt_) old = &*it;
      break;
    }
  if (!old) return d;
  d.have_window = true;
  d.volume = d.radius = d.pressure = 0;
  for (std::size_t c = 0; c < now.cells.size(); ++c) {
    const CellSample &a = now.cells[c], &b = old->cells[c];
    d.volume = worse(d.volume, std::abs(a.volume - b.volume) / a.volume);
    d.radius = worse(d.radius, std::abs(a.radius - b.radius) / a.radius);
    d.pressure = worse(d.pressure, std::abs(a.pressure - b.pressure) / s.cells[c].turgor);
  }
  return d;
}

bool SteadyStateDetector::criteria_hold(const Drifts& d, const MonitorSample& now, const State& s,
                                        double wall_half_step_speed) const {
  if (!d.have_window || s.time < std::max(min_time_, s.ramp_time + window_)) return false;
  if (!(d.volume < p_.steady_volume_tol && d.radius < p_.steady_radius_tol && d.pressure < p_.steady_pressure_tol))
    return false;
  // a tissue's net forces: in the relaxation method while the damping is on, so that it goes off
  // only once no cell is pushed or pulled any more (the undamped equations would turn what is left
  // into a drift that never stops, or an oscillation of the cells on their lamella bonds that the
  // fluid damps only slowly); in the dynamic method at every check
  const bool forces = s.damped || !p_.relaxation();
  for (const auto& c : now.cells)
    if (!(c.rms_speed < p_.steady_speed_tol)) return false;
  if (forces && !net_forces_hold(now)) return false;
  return wall_half_step_speed < p_.steady_speed_tol;
}

bool SteadyStateDetector::net_forces_hold(const MonitorSample& now) const {
  for (const auto& c : now.cells)
    if (!(c.net_force < p_.steady_net_force_tol)) return false;
  return true;
}

}  // namespace celldry
