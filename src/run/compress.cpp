#include "run/compress.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <unordered_map>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "analysis/metrics.hpp"
#include "core/error.hpp"
#include "core/version.hpp"
#include "io/dump.hpp"
#include "io/files.hpp"
#include "physics/drainage.hpp"
#include "physics/plates.hpp"
#include "physics/pressure.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/terms.hpp"
#include "run/paper.hpp"
#include "run/summary.hpp"

namespace celldry {

namespace fs = std::filesystem;

namespace {

/// Every bond's index by its two wall particles.
std::unordered_map<std::uint64_t, int> bond_index(const WallTopology& top) {
  std::unordered_map<std::uint64_t, int> index;
  index.reserve(top.bonds.size() * 2);
  for (std::size_t k = 0; k < top.bonds.size(); ++k) {
    const auto [a, b] = top.bonds[k];
    index[(static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b))] = static_cast<int>(k);
  }
  return index;
}

double mean_bond_length(const Model& m) {
  double sum = 0;
  for (double l : m.top.bond_l0) sum += l;
  return m.top.bond_l0.empty() ? 0.0 : sum / static_cast<double>(m.top.bond_l0.size());
}

/// The mass of the lightest wall particle of any cell [kg]: the plates' damping and stability are
/// set for it.
double lightest_wall_particle(const Model& m) {
  double lightest = m.cells.front().wall_mass;
  for (const CellModel& c : m.cells) lightest = std::min(lightest, c.wall_mass);
  return lightest;
}

/// The pressure a cell's wall carries [Pa]: under coupling.turgor_load = wall_traction the
/// traction (the turgor, the held fluid's or the sealed content's pressure); under the literal
/// reading the fluid's volume-weighted mean pressure.
double wall_pressure(const Model& m, const State& s, int c, const FluidSummary& f) {
  return m.p.turgor_load == TurgorLoad::fluid_particles ? f.mean_pressure : s.cells[c].traction;
}

}  // namespace

CompressionMeasurements measure_compression(const Model& m, const State& s) {
  CompressionMeasurements r;
  const Plates& pl = s.plates;
  r.lower = pl.lower;
  r.upper = pl.upper;
  const auto& top = m.top;
  const int nv = s.n_wall();
  // the cells: their pressure, volume and fluid
  const std::vector<double> pressure = fluid_pressures(m, s);
  std::vector<double> cell_pressure(m.n_cells());
  double fluid_volume = 0, pv = 0, fluid_pv = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const WallGeometry g = wall_geometry(m, s, c);
    const FluidSummary f = fluid_summary(m, s, c, pressure);
    cell_pressure[c] = wall_pressure(m, s, c, f);
    r.volume += g.volume;
    r.wall_area += g.area;
    pv += cell_pressure[c] * g.volume;
    fluid_volume += f.volume;
    fluid_pv += f.mean_pressure * f.volume;
    r.fluid_mass += f.total_mass;
  }
  r.pressure = r.volume > 0 ? pv / r.volume : 0.0;
  r.fluid_pressure = fluid_volume > 0 ? fluid_pv / fluid_volume : 0.0;
  // which wall particles each plate pushes, their forces and areas
  std::vector<Vec3> area_vector(top.triangles.size());
  for (std::size_t t = 0; t < top.triangles.size(); ++t) {
    const auto& k = top.triangles[t];
    area_vector[t] = cross(s.xw[k[1]] - s.xw[k[0]], s.xw[k[2]] - s.xw[k[0]]) * 0.5;
  }
  std::vector<signed char> touches(static_cast<std::size_t>(nv), 0);  // -1 lower plate, +1 upper
  if (pl.active) {
    const law::PlateRepulsion lower = lower_plate(pl), upper = upper_plate(pl);
    for (int i = 0; i < nv; ++i) {
      const double z = s.xw[i].z;
      const double dl = lower.overlap(z), du = upper.overlap(z);
      if (dl <= 0 && du <= 0) continue;
      double az = 0;
      for (int e = top.vertex_tri_offset[i]; e < top.vertex_tri_offset[i + 1]; ++e) az += area_vector[top.vertex_tri[e]].z;
      const double area = std::abs(az) / 3.0, p = cell_pressure[m.wall_cell[i]];
      if (dl > 0) {
        touches[i] = -1;
        r.force_lower += lower.force(z);
        r.area_lower += area;
        r.pressure_force_lower += p * area;
        ++r.contacts_lower;
        r.deepest_overlap = std::max(r.deepest_overlap, dl);
      }
      if (du > 0) {
        touches[i] = +1;
        r.force_upper -= upper.force(z);
        r.area_upper += area;
        r.pressure_force_upper += p * area;
        ++r.contacts_upper;
        r.deepest_overlap = std::max(r.deepest_overlap, du);
      }
    }
  }
  // the wall's stored energy, and bending's part of each plate force: at rest the plate's push
  // on its contact particles balances every other force on them, so bending's part of the force
  // on the lower plate is minus the bending forces' z sum over them, and on the upper plus it
  const auto index = bond_index(top);
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cm = m.cells[c];
    const CellState& cs = s.cells[c];
    const CellTerms terms = CellTerms::of(cm);
    const bool contracting = !s.bond_ref.empty() && cs.contraction_factor != 1.0;
    for (int k = cm.bonds.begin; k < cm.bonds.end; ++k) {
      const auto [a, b] = top.bonds[k];
      const double l = norm(s.xw[b] - s.xw[a]);
      const law::StiffBond bond = law::StiffBond{m.bond_coeff[k], top.bond_l0[k]}.shrunk(cs.rest_factor);
      r.wall_energy += bond.energy(l) - bond.energy(bond.l0);
      double tension = bond.tension(l);
      if (contracting) {
        const law::Contraction pull = terms.drying.bond(s.bond_ref[k], cs.contraction_factor);
        r.wall_energy += pull.energy(l);
        tension += pull.tension(l);
      }
      // the bond's pull on its ends (towards each other under tension), as bending's below
      const double fz = tension * (s.xw[b].z - s.xw[a].z) / l;  // the z force on a; -fz on b
      const auto onto_plates = [&](double& lower, double& upper) {
        if (touches[a] < 0) lower -= fz;
        if (touches[a] > 0) upper += fz;
        if (touches[b] < 0) lower += fz;
        if (touches[b] > 0) upper -= fz;
      };
      onto_plates(r.membrane_force_lower, r.membrane_force_upper);
      if (tension < 0) onto_plates(r.membrane_compression_force_lower, r.membrane_compression_force_upper);
      if (terms.bending.kb > 0) {
        const auto& hg = top.hinges[k];
        const law::Hinge hinge = terms.bending.hinge(top.bond_l0[k]);
        r.wall_energy += hinge.energy(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]], s.xw[hg[3]]);
        Vec3 f[4];
        hinge.forces(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]], s.xw[hg[3]], f);
        for (int q = 0; q < 4; ++q) {
          if (touches[hg[q]] < 0) r.bending_force_lower -= f[q].z;
          if (touches[hg[q]] > 0) r.bending_force_upper += f[q].z;
        }
      }
    }
    // the largest and smallest principal stretches against the unstressed mesh
    for (int t = cm.triangles.begin; t < cm.triangles.end; ++t) {
      const auto& k = top.triangles[t];
      const auto rest = [&](int a, int b) {
        const auto it = index.find((static_cast<std::uint64_t>(std::min(a, b)) << 32) | static_cast<std::uint32_t>(std::max(a, b)));
        return top.bond_l0[it->second] * cs.rest_factor;
      };
      const PrincipalStretches stretch =
          principal_stretches(rest(k[0], k[1]), rest(k[0], k[2]), rest(k[1], k[2]), s.xw[k[0]], s.xw[k[1]], s.xw[k[2]]);
      if (stretch.largest > r.max_stretch) {
        r.max_stretch = stretch.largest;
        r.max_stretch_triangle = t;
        r.max_stretch_at = (s.xw[k[0]] + s.xw[k[1]] + s.xw[k[2]]) / 3.0;
      }
      if (r.min_stretch_triangle < 0 || stretch.smallest < r.min_stretch) {
        r.min_stretch = stretch.smallest;
        r.min_stretch_triangle = t;
        r.min_stretch_at = (s.xw[k[0]] + s.xw[k[1]] + s.xw[k[2]]) / 3.0;
      }
    }
  }
  return r;
}

namespace {

/// The plates' law for model m: p's compression.* keys made lengths and stiffnesses.
Plates plate_law(const Model& m, const Params& p) {
  Plates pl;
  pl.active = true;
  pl.range = p.plate_range_over_spacing * mean_bond_length(m);
  pl.stiffness = p.plate_stiffness_ratio * p.shear_modulus * p.wall_thickness;
  pl.damping = p.plate_damping_ratio * 2.0 * std::sqrt(pl.stiffness * lightest_wall_particle(m));
  return pl;
}

}  // namespace

Plates touching_plates(const Model& m, const State& s, const Params& p) {
  Plates pl = plate_law(m, p);
  double lo = s.xw.front().z, hi = lo;
  for (const Vec3& x : s.xw) lo = std::min(lo, x.z), hi = std::max(hi, x.z);
  pl.lower = pl.lower_from = pl.lower_to = lo - pl.range;
  pl.upper = pl.upper_from = pl.upper_to = hi + pl.range;
  return pl;
}

bool CompressionResult::all_ok() const {
  if (!fresh.ok() || (dried && !dried->ok()) || steps.empty()) return false;
  for (const auto& st : steps)
    if (!st.ok()) return false;
  return true;
}

namespace {

/// A wall particle on a plate is a damped oscillator (k, c, m_wall), stable under velocity
/// Verlet while omega^2 dt^2 + 2 (c/m) dt < 4 (docs/model.md 7). Refused unless the time step is
/// within half that limit, so that the plates never set the step.
void check_plates_stability(const Model& m, const Plates& pl, const Params& p) {
  const double lightest = lightest_wall_particle(m);
  const double omega = std::sqrt(pl.stiffness / lightest), rate = pl.damping / lightest;
  // the largest dt with omega^2 dt^2 + 2 rate dt = 4
  const double limit = (-rate + std::sqrt(rate * rate + 4.0 * omega * omega)) / (omega * omega);
  if (m.dt > 0.5 * limit)
    throw InputError(fmt::format(
        "compression.plate_stiffness_ratio = {:g} with compression.plate_damping_ratio = {:g} is not allowed here: a wall "
        "particle on a plate (omega = {:.3g} rad/s, damping rate {:.3g} 1/s) is stable up to a time step of {:.3g} s, "
        "and the run's {:.3g} s is more than half of that; allowed: a smaller plate_stiffness_ratio or "
        "plate_damping_ratio",
        p.plate_stiffness_ratio, p.plate_damping_ratio, omega, rate, limit, m.dt));
}

/// A sealed content stiffens the wall's breathing mode (a uniform normal displacement): with the
/// content's pressure P(V), dP/dV = B / V' at the sealing, the mode's stiffness is (B / V') A^2 for
/// the wall's area A and its mass the wall's M_wall, omega = sqrt(B A^2 / (V' M_wall)). The largest
/// omega dt over the cells; refused above 1 (velocity Verlet is stable to 2).
double sealed_breathing(const Model& m, const State& s, const Params& p) {
  double worst = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellState& cs = s.cells[c];
    if (!cs.sealed) continue;
    const double area = wall_geometry(m, s, c).area, content = cs.sealed_mass / m.cells[c].p.density;
    const double wall_mass = m.cells[c].wall_mass * m.cells[c].n_wall();
    worst = std::max(worst, std::sqrt(cs.sealed_modulus * area * area / (content * wall_mass)) * m.dt);
  }
  if (worst > 1.0)
    throw InputError(fmt::format(
        "compression.content_bulk_modulus_mpa = {:g} is not allowed here: the sealed content makes the wall's breathing "
        "mode too fast for the time step (omega dt = {:.3g}, allowed at most 1); allowed: at most {:.4g}",
        p.content_bulk_modulus / 1e6, worst, p.content_bulk_modulus / 1e6 / (worst * worst)));
  return worst;
}

/// Each cell's pressure on its wall now [Pa]: a sealed cell's content pressure, otherwise its
/// traction.
std::vector<double> cell_pressures(const Model& m, const State& s) {
  std::vector<double> p(static_cast<std::size_t>(m.n_cells()));
  for (int c = 0; c < m.n_cells(); ++c) p[c] = s.cells[c].sealed ? sealed_pressure(m, s, c) : s.cells[c].traction;
  return p;
}

/// The water the cells hold [kg]: a sealed cell's content, otherwise its fluid.
double content_mass(const Model& m, const State& s) {
  double sum = 0;
  for (int c = 0; c < m.n_cells(); ++c) {
    if (s.cells[c].sealed) {
      sum += s.cells[c].sealed_mass;
      continue;
    }
    for (int i = m.cells[c].fluid.begin; i < m.cells[c].fluid.end; ++i) sum += s.mass[i];
  }
  return sum;
}

nlohmann::json measured_json(const CompressionMeasurements& c) {
  return {{"lower_plate_m", c.lower},
          {"upper_plate_m", c.upper},
          {"force_lower_n", c.force_lower},
          {"force_upper_n", c.force_upper},
          {"area_lower_m2", c.area_lower},
          {"area_upper_m2", c.area_upper},
          {"contact_particles_lower", c.contacts_lower},
          {"contact_particles_upper", c.contacts_upper},
          {"pressure_area_force_lower_n", c.pressure_force_lower},
          {"pressure_area_force_upper_n", c.pressure_force_upper},
          {"pressure_area_error", c.pressure_area_error()},
          {"bending_force_lower_n", c.bending_force_lower},
          {"bending_force_upper_n", c.bending_force_upper},
          {"bending_share", c.bending_share()},
          {"membrane_force_lower_n", c.membrane_force_lower},
          {"membrane_force_upper_n", c.membrane_force_upper},
          {"membrane_share", c.membrane_share()},
          {"membrane_compression_force_lower_n", c.membrane_compression_force_lower},
          {"membrane_compression_force_upper_n", c.membrane_compression_force_upper},
          {"membrane_compression_share", c.membrane_compression_share()},
          {"pressure_pa", c.pressure},
          {"fluid_pressure_pa", c.fluid_pressure},
          {"volume_m3", c.volume},
          {"wall_area_m2", c.wall_area},
          {"fluid_mass_kg", c.fluid_mass},
          {"max_stretch", c.max_stretch},
          {"max_stretch_triangle", c.max_stretch_triangle},
          {"max_stretch_at_m", {c.max_stretch_at.x, c.max_stretch_at.y, c.max_stretch_at.z}},
          {"min_stretch", c.min_stretch},
          {"min_stretch_triangle", c.min_stretch_triangle},
          {"min_stretch_at_m", {c.min_stretch_at.x, c.min_stretch_at.y, c.min_stretch_at.z}},
          {"wall_energy_j", c.wall_energy},
          {"deepest_overlap_m", c.deepest_overlap}};
}

nlohmann::json compression_json(const Model& m, const Params& p, const CompressionResult& r) {
  nlohmann::json j;
  j["cell"] = p.cell_name;
  j["celldry_version"] = version_string();
  j["seed"] = p.seed;
  j["resolution"] = to_string(m.resolution);
  j["parameters"] = params_to_json(p);
  j["cells"] = r.n_cells;
  j["fluid_particles"] = r.n_fluid;
  j["wall_particles"] = r.n_wall;
  j["x_over_x0"] = r.x_over_x0;
  j["drainage"] = std::string(option_name(r.drainage));
  if (r.drainage == Drainage::timed) {
    j["permeability_m_per_pa_s"] = r.permeability;
    j["speed_m_per_s"] = r.speed;
    j["hold_s"] = r.hold;
  }
  j["height_m"] = r.height;
  j["plate_range_m"] = r.plate_range;
  j["plate_stiffness_n_per_m"] = r.plate_stiffness;
  j["plate_damping_n_s_per_m"] = r.plate_damping;
  j["wall_time_s"] = r.wall_time;
  j["all_steady"] = r.all_ok();
  j["failure_stretch"] = p.failure_stretch;
  if (r.failure_step >= 0)
    j["wall_failure"] = {{"step", r.failure_step},
                         {"strain", r.steps[r.failure_step].strain},
                         {"strain_before", r.failure_strain_before},
                         {"stretch", r.steps[r.failure_step].measured.max_stretch},
                         {"triangle", r.steps[r.failure_step].measured.max_stretch_triangle},
                         {"at_m",
                          {r.steps[r.failure_step].measured.max_stretch_at.x, r.steps[r.failure_step].measured.max_stretch_at.y,
                           r.steps[r.failure_step].measured.max_stretch_at.z}}};
  else
    j["wall_failure"] = nullptr;
  const auto state_json = [](const StateResult& st) {
    nlohmann::json e = outcome_json(st.outcome);
    e["x_over_x0"] = st.x_over_x0;
    e["turgor_pa"] = st.turgor;
    return e;
  };
  j["fresh_state"] = state_json(r.fresh);
  if (r.dried) j["dried_state"] = state_json(*r.dried);
  nlohmann::json steps = nlohmann::json::array();
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const CompressionStep& st = r.steps[k];
    nlohmann::json e = outcome_json(st.outcome);
    e["step"] = k;
    e["phase"] = st.phase;
    e["strain"] = st.strain;
    e["displacement_m"] = st.displacement;
    e["content_mass_kg"] = st.content_mass;
    if (r.drainage == Drainage::timed) {
      e["time_s"] = st.time;
      e["compliance_m3_per_pa"] = std::isfinite(st.compliance) ? nlohmann::json(st.compliance) : nlohmann::json(nullptr);
      e["relaxation_time_s"] = std::isfinite(st.relaxation_time) ? nlohmann::json(st.relaxation_time) : nlohmann::json(nullptr);
      e["water_converged"] = st.water_converged;
    }
    e["solves"] = st.solves;
    e["measured"] = measured_json(st.measured);
    nlohmann::json cells = nlohmann::json::array();
    for (const CellMeasurements& c : st.metrics.cells) cells.push_back(measurements_json(c));
    e["cells_measured"] = cells;
    if (m.tissue.active()) {  // a tissue block: what holds its cells together
      const TissueMeasurements& t = st.metrics.tissue;
      e["tissue"] = {{"lamella_broken", t.lamella_broken},
                     {"contact_pairs", t.contact_pairs},
                     {"interpenetrating_wall_particles", t.interpenetrating},
                     {"largest_net_force_n", t.largest_net_force}};
    }
    if (!st.outcome.health.ok) e["failure"] = failure_json(st.outcome.health);
    steps.push_back(e);
  }
  j["steps"] = steps;
  return j;
}

}  // namespace

namespace {

/// How the test is timed, for the tables' header and the log.
std::string timing_text(const CompressionResult& r) {
  if (r.drainage != Drainage::timed) return std::string(option_name(r.drainage));
  return fmt::format("timed (closing at {:g} m/s{}, hold {:g} s, wall's L_p {:g} m/(Pa s))", r.speed,
                     r.speed > 0 ? "" : ", i.e. steps without time", r.hold, r.permeability);
}

}  // namespace

std::string compression_csv(const CompressionResult& r, const Params& p) {
  std::string out = fmt::format(
      "# celldry {} compression test between two frictionless plates normal to z, cell {}, {} cell(s), X/X0 = {:g}, {}, "
      "quasi-static ({} steps to strain {:g}{}); time_s = the test's time (timed drainage; nan in the undrained and "
      "drained limits, which have none); strain = the plates' total displacement / the uncompressed height "
      "{:.4f} um; force_* is the force the cell puts on each plate; area_* the contact area (the projected vertex "
      "areas of the wall particles the plate pushes); pressure_area_force = sum of pressure x contact area over both "
      "plates' mean, pressure_area_error = force / pressure_area_force - 1; bending_share and membrane_share = the "
      "bending's and the bonds' tension's parts of the plate force over pressure_area_force, "
      "membrane_compression_share the part of membrane_share from bonds under compression (positive: onto the "
      "plates); content_mass_ratio = the "
      "water the cells hold (sealed content, or fluid when drained) over the start's; relaxation_time_s = the "
      "cells' pressure relaxation time C / (L_p A) measured over the step's interval (timed drainage); max_stretch = the largest principal stretch of a wall triangle against the "
      "unstressed mesh (wall-failure indicator at {:g}), min_stretch the smallest (below 1: the wall compressed in "
      "that direction); docs/model.md 15\n",
      version_string(), p.cell_name, r.n_cells, r.x_over_x0, timing_text(r), p.compression_steps, p.compression_strain,
      p.compression_unload ? ", then unloading" : "", r.height * 1e6, p.failure_stretch);
  out += provenance_comment(p);
  out += "step,phase,time_s,strain,displacement_um,gap_um,force_lower_n,force_upper_n,force_n,area_lower_um2,area_upper_um2,"
         "contact_particles_lower,contact_particles_upper,pressure_kpa,fluid_pressure_kpa,pressure_area_force_n,"
         "pressure_area_error,bending_share,membrane_share,membrane_compression_share,volume_um3,volume_ratio,fluid_mass_ratio,content_mass_ratio,"
         "relaxation_time_s,max_stretch,max_stretch_x_um,"
         "max_stretch_y_um,max_stretch_z_um,min_stretch,min_stretch_x_um,min_stretch_y_um,min_stretch_z_um,wall_energy_j,deepest_overlap_over_range,steady,stop_reason,steps,"
         "wall_time_s\n";
  const CompressionMeasurements* start = r.steps.empty() ? nullptr : &r.steps.front().measured;
  for (std::size_t k = 0; k < r.steps.size(); ++k) {
    const CompressionStep& st = r.steps[k];
    const CompressionMeasurements& c = st.measured;
    const bool have = st.ok();
    auto num = [&](double v, int digits = 6) { return have ? fmt::format("{:.{}f}", v, digits) : std::string("nan"); };
    auto sci = [&](double v) { return have ? fmt::format("{:.6e}", v) : std::string("nan"); };
    const double pa = 0.5 * (c.pressure_force_lower + c.pressure_force_upper);
    const auto finite = [](double v, std::string text) { return std::isfinite(v) ? text : std::string("nan"); };
    out += fmt::format("{},{},{},{:.6f},{:.4f},", k, st.phase, finite(st.time, fmt::format("{:.6e}", st.time)), st.strain,
                       st.displacement * 1e6);
    out += fmt::format("{},{},{},{},{},{},{},{},", num((c.upper - c.lower) * 1e6, 4), sci(c.force_lower), sci(c.force_upper),
                       sci(c.force()), num(c.area_lower * 1e12, 3), num(c.area_upper * 1e12, 3), c.contacts_lower,
                       c.contacts_upper);
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},", num(c.pressure / 1e3, 4), num(c.fluid_pressure / 1e3, 4),
                       sci(pa), num(c.pressure_area_error()), num(c.bending_share()), num(c.membrane_share()),
                       num(c.membrane_compression_share()),
                       num(c.volume * 1e18, 1), num(start ? c.volume / start->volume : 0.0),
                       num(start ? c.fluid_mass / start->fluid_mass : 0.0),
                       num(r.steps.front().content_mass > 0 ? st.content_mass / r.steps.front().content_mass : 0.0),
                       have ? finite(st.relaxation_time, fmt::format("{:.6e}", st.relaxation_time)) : std::string("nan"));
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},", num(c.max_stretch), num(c.max_stretch_at.x * 1e6, 3),
                       num(c.max_stretch_at.y * 1e6, 3), num(c.max_stretch_at.z * 1e6, 3), num(c.min_stretch),
                       num(c.min_stretch_at.x * 1e6, 3), num(c.min_stretch_at.y * 1e6, 3), num(c.min_stretch_at.z * 1e6, 3),
                       sci(c.wall_energy),
                       num(r.steps.empty() || c.deepest_overlap == 0 ? 0.0 : c.deepest_overlap / r.plate_range, 4));
    out += fmt::format("{},{},{},{:.2f}\n", st.ok() ? "true" : "false", st.outcome.stop_reason, st.outcome.steps,
                       st.outcome.wall_time);
  }
  return out;
}

std::string wall_failure_text(const CompressionResult& r, const Params& p) {
  if (r.failure_step < 0) return fmt::format("no triangle's stretch passed {:g}", p.failure_stretch);
  const CompressionStep& st = r.steps[static_cast<std::size_t>(r.failure_step)];
  if (r.failure_step == 0)
    return fmt::format("a triangle's stretch is past {:g} at the start, before the plates push ({:.4f})", p.failure_stretch,
                       st.measured.max_stretch);
  return fmt::format("a triangle's stretch passed {:g} between strains {:.4f} and {:.4f} ({:.4f})", p.failure_stretch,
                     r.failure_strain_before, st.strain, st.measured.max_stretch);
}

void check_compression(const Model& model, const Params& p, double x) {
  check_moisture(x, "--moisture");
  const Drainage d = p.compression_drainage;
  if (d != Drainage::undrained && p.drying == Drying::water_loss && x < 1.0)
    throw InputError(fmt::format(
        "compression.drainage = {} is not allowed with procedure.drying = water_loss at X/X0 = {:g}: a cell dried by "
        "water loss holds its water, and no osmotic balance sets the turgor it would drain to; allowed: undrained, or "
        "procedure.drying = paper",
        option_name(d), x));
  if (d != Drainage::timed && p.compression_speed > 0)
    throw InputError(fmt::format("compression.speed_m_per_s = {:g} is not allowed with compression.drainage = {}: a speed "
                                 "gives the test a time, in which water leaves the cell; allowed: 0, or "
                                 "compression.drainage = timed",
                                 p.compression_speed, option_name(d)));
  if (d != Drainage::timed && p.compression_hold > 0)
    throw InputError(fmt::format("compression.hold_s = {:g} is not allowed with compression.drainage = {}: in the {} limit "
                                 "a hold changes nothing; allowed: 0, or compression.drainage = timed",
                                 p.compression_hold, option_name(d), option_name(d)));
  if (d == Drainage::timed && p.compression_speed == 0 && p.compression_hold == 0)
    throw InputError("compression.drainage = timed is not allowed with compression.speed_m_per_s = 0 and compression.hold_s "
                     "= 0: the test would have no time, and be the undrained test; allowed: a speed above 0 "
                     "(--speed-m-per-s), a hold above 0 (--hold-s), or compression.drainage = undrained");
  if (d != Drainage::drained && p.turgor_load == TurgorLoad::fluid_particles)
    throw InputError(fmt::format("compression.drainage = {} is not allowed with coupling.turgor_load = fluid_particles: the "
                                 "sealed content's pressure is a wall traction; allowed: coupling.turgor_load = "
                                 "wall_traction, or compression.drainage = drained",
                                 option_name(d)));
  check_plates_stability(model, plate_law(model, p), p);
}

namespace {

/// One point of the plates' path: the phase, the strain, and the test's time (timed drainage).
struct PathPoint {
  std::string phase;
  double strain = 0;
  double time = std::numeric_limits<double>::quiet_NaN();
};

/// The plates' path: touching, the loading steps, the hold (timed), the unloading steps. Under
/// timed drainage a closing speed spaces the steps in time by strain H0 / (speed steps), and
/// without one the steps take no time.
std::vector<PathPoint> plates_path(const Params& p, double height) {
  const bool timed = p.compression_drainage == Drainage::timed;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double step_strain = p.compression_strain / p.compression_steps;
  const double step_time = timed && p.compression_speed > 0 ? step_strain * height / p.compression_speed : 0.0;
  double t = timed ? 0.0 : nan;
  std::vector<PathPoint> path{{"start", 0.0, t}};
  for (int i = 1; i <= p.compression_steps; ++i) path.push_back({"load", step_strain * i, t += step_time});
  if (timed && p.compression_hold > 0) {
    const double t_load = t;
    for (int i = 1; i <= p.compression_hold_steps; ++i)
      path.push_back({"hold", p.compression_strain, t = t_load + p.compression_hold * i / p.compression_hold_steps});
  }
  if (p.compression_unload)
    for (int i = p.compression_steps - 1; i >= 0; --i) path.push_back({"unload", step_strain * i, t += step_time});
  return path;
}

/// The most steady runs the water of one timed interval may take (the secant's iterations).
constexpr int kWaterIterations = 6;

/// Adds one steady run's cost to a row's outcome, and makes its result the row's.
void add_run(RunOutcome& row, const RunOutcome& run, bool first) {
  const std::int64_t steps = first ? 0 : row.steps;
  const double wall = first ? 0.0 : row.wall_time;
  row = run;
  row.steps += steps;
  row.wall_time += wall;
}

/// One interval dt of a timed test (docs/model.md 15): the plates move to `target` with the water
/// held (if `moves`), then the water that crossed the wall over the interval leaves or enters
/// (law::WallDrainage). Its amount depends on each cell's compliance, which the result measures,
/// so the two are iterated (a secant) until the amount changes by less than 2%. `compliance` is
/// each cell's, carried from interval to interval; `run` runs the simulation to its steady state
/// and adds the run to st.outcome. Fills st's compliance, relaxation time and water_converged.
void timed_interval(Simulation& sim, const Params& p, const Plates& target, bool moves, double dt,
                    std::vector<double>& compliance, CompressionStep& st, const std::function<bool(const std::string&)>& run) {
  const Model& m = sim.model();
  const int nc = m.n_cells();
  const std::size_t n = static_cast<std::size_t>(nc);
  const std::vector<double> p0 = cell_pressures(m, sim.state());
  std::vector<double> m0(n);
  for (int c = 0; c < nc; ++c) m0[c] = sim.state().cells[c].sealed_mass;
  bool ok = true;
  if (moves) {
    sim.set_plates(target);
    ok = run(", plates");
  }
  const std::vector<double> pa = cell_pressures(m, sim.state());
  std::vector<double> rho_lp_area(n), volume(n);
  for (int c = 0; c < nc; ++c) {
    const WallGeometry g = wall_geometry(m, sim.state(), c);
    rho_lp_area[c] = m.cells[c].p.density * p.compression_permeability * g.area;
    volume[c] = g.volume;
  }
  const auto drainage = [&](int c) { return law::WallDrainage{rho_lp_area[c], compliance[c], m.cells[c].p.density}; };
  const auto amounts = [&] {  // the water each cell's wall passes over the interval [kg]
    std::vector<double> dm(n);
    for (int c = 0; c < nc; ++c) dm[c] = drainage(c).mass_moved(p0[c] - sim.state().cells[c].turgor, (pa[c] - p0[c]) / dt, dt);
    return dm;
  };
  // a steady state's pressure scatters by about 1e-5 of itself (measured: 2 Pa at 200 kPa on the
  // coarse apple); an answer below ten times that is not resolved
  const auto scatter = [&](int c) {
    return 1e-4 * std::max({std::abs(sim.state().cells[c].turgor), std::abs(p0[c]), std::abs(pa[c])});
  };
  std::vector<double> dm = amounts();
  st.water_converged = false;
  for (int iteration = 0; ok && iteration < kWaterIterations && !st.water_converged; ++iteration) {
    std::vector<double> mass(n);
    for (int c = 0; c < nc; ++c) mass[c] = m0[c] + dm[c];
    sim.set_sealed_mass(mass);
    ok = run(", water");
    if (!ok) break;
    const std::vector<double> pb = cell_pressures(m, sim.state());
    // the secant, where the pressure answered the mass as it must and by more than the scatter;
    // an answer within the scatter bounds the compliance from below
    for (int c = 0; c < nc; ++c) {
      const double answer = pb[c] - pa[c], rho = m.cells[c].p.density;
      if (answer * dm[c] > 0 && std::abs(answer) > scatter(c)) compliance[c] = dm[c] / (rho * answer);
      else if (std::abs(answer) <= scatter(c)) compliance[c] = std::max(compliance[c], std::abs(dm[c]) / (rho * scatter(c)));
    }
    const std::vector<double> next = amounts();
    st.water_converged = true;
    for (int c = 0; c < nc; ++c)  // within 2%, or within the mass of the pressure's scatter
      if (std::abs(next[c] - dm[c]) > 0.02 * std::abs(next[c]) + m.cells[c].p.density * compliance[c] * scatter(c))
        st.water_converged = false;
    dm = next;
  }
  double csum = 0, vtau = 0, vsum = 0;
  for (int c = 0; c < nc; ++c) {
    csum += compliance[c];
    vtau += volume[c] * drainage(c).tau();
    vsum += volume[c];
  }
  st.compliance = csum;
  st.relaxation_time = vtau / vsum;
}

}  // namespace

CompressionResult run_compression(const Model& model, const State& initial, const Params& p, double x,
                                  const CompressionOutput& out) {
  check_compression(model, p, x);  // before anything runs
  const auto t0 = std::chrono::steady_clock::now();
  CompressionResult r;
  r.x_over_x0 = x;
  r.drainage = p.compression_drainage;
  if (r.drainage == Drainage::timed) {
    r.permeability = p.compression_permeability;
    r.speed = p.compression_speed;
    r.hold = p.compression_hold;
  }
  r.n_cells = model.n_cells();
  r.n_fluid = initial.n_fluid();
  r.n_wall = initial.n_wall();
  const auto step_dir = [&](std::size_t k) { return (fs::path(out.dir) / fmt::format("step_{:03d}", k)).string(); };
  // the tables are rewritten after every step, so that an interrupted test keeps the steps it ran
  const auto write = [&] {
    r.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    write_file_atomic((fs::path(out.dir) / "compression.csv").string(), compression_csv(r, p));
    write_file_atomic((fs::path(out.dir) / "compression.json").string(), compression_json(model, p, r).dump(2) + "\n");
  };
  const auto finish = [&] {
    write();
    return r;
  };
  // the state the test starts from
  Simulation sim(model, initial);
  sim.set_moisture(1.0);
  r.fresh = run_state(sim, "fresh state", out.log, out.progress);
  if (!r.fresh.ok()) return finish();
  const int formed = sim.form_fresh_lamella();
  if (formed >= 0 && out.log) out.log(fmt::format("fresh state: {} middle-lamella bonds formed at the steady state", formed));
  if (x < 1.0) {
    sim.record_fresh_reference();
    sim.set_moisture(x);
    r.dried = run_state(sim, fmt::format("state X/X0={:g}", x), out.log, out.progress);
    if (!r.dried->ok()) return finish();
  }
  // the plates' steps keep the fluid the start state packed: the water the cells hold is the sealed
  // content's or the drained fluid's, moved only by the mass transfer, which a re-packing's new
  // masses would change between steps
  sim.set_fluid_repacking(false);
  double breathing = 0;
  if (r.drainage != Drainage::drained) {
    sim.seal(p.content_bulk_modulus);
    breathing = sealed_breathing(sim.model(), sim.state(), p);
  }
  const Plates touching = touching_plates(sim.model(), sim.state(), p);
  r.height = (touching.upper - touching.lower) - 2.0 * touching.range;
  r.plate_range = touching.range;
  r.plate_stiffness = touching.stiffness;
  r.plate_damping = touching.damping;
  if (out.log)
    out.log(fmt::format("compression: {} test, height {:.4f} um, plates' range {:.3g} um and stiffness {:.4g} N/m, {} steps to "
                        "strain {:g}{}{}",
                        timing_text(r), r.height * 1e6, touching.range * 1e6, touching.stiffness, p.compression_steps,
                        p.compression_strain, p.compression_unload ? ", then back" : "",
                        breathing > 0 ? fmt::format("; the sealed content's breathing mode at omega dt = {:.3g}", breathing) : ""));
  const Model& m = sim.model();
  const int nc = m.n_cells();
  // timed drainage: each cell's compliance dV/dP at fixed plates, measured along the test by the
  // secant of its content's pressure against its mass. It starts at its lower bound, the content's
  // own V / B (a rigid wall), so that the first interval moves too little water rather than too much;
  // an answer too small to resolve raises that bound
  std::vector<double> compliance(static_cast<std::size_t>(nc));
  for (int c = 0; c < nc; ++c)
    compliance[c] = sim.state().cells[c].sealed_mass / m.cells[c].p.density / p.content_bulk_modulus;
  const std::vector<PathPoint> path = plates_path(p, r.height);
  for (std::size_t k = 0; k < path.size(); ++k) {
    CompressionStep st;
    st.phase = path[k].phase;
    st.strain = path[k].strain;
    st.time = path[k].time;
    st.displacement = st.strain * r.height;
    Plates target = touching;
    target.lower = touching.lower + 0.5 * st.displacement;
    target.upper = touching.upper - 0.5 * st.displacement;
    const std::string label = fmt::format("compression step {}/{} ({} to strain {:.4g}{})", k, path.size() - 1, st.phase,
                                          st.strain, std::isfinite(st.time) ? fmt::format(", t = {:.4g} s", st.time) : "");
    const auto run = [&](const std::string& what) {
      const RunOutcome o = sim.run_to_steady([&](const Progress& pr) { if (out.progress) out.progress(label + what, pr); });
      add_run(st.outcome, o, st.solves++ == 0);
      return o.steady;
    };
    const double dt = k > 0 && std::isfinite(st.time) ? st.time - path[k - 1].time : 0.0;
    if (dt <= 0) {  // no time passes: the plates move with the water held (or drained, in that limit)
      sim.set_plates(target);
      run("");
    } else {
      const bool moves = st.strain != path[k - 1].strain;
      timed_interval(sim, p, target, moves, dt, compliance, st, run);
      if (st.ok() && !st.water_converged && out.log)
        out.log(fmt::format("{}: the water that left did not settle within 2% in {} runs; the row is kept, and marked "
                            "water_converged = false in compression.json",
                            label, kWaterIterations));
    }
    st.measured = measure_compression(m, sim.state());
    st.metrics = measure(sim);
    st.content_mass = content_mass(m, sim.state());
    const std::vector<double> pressure = fluid_pressures(m, sim.state());
    if (st.ok()) {
      write_snapshot(m, sim.state(), pressure, step_dir(k));
    } else if (!st.outcome.health.ok) {
      const State& good = sim.last_good_state();
      write_crash_snapshot(m, good, fluid_pressures(m, good), sim.state(), pressure, st.outcome.health.id_kind,
                           st.outcome.health.particle_ids, step_dir(k));
    }
    if (out.log)
      out.log(fmt::format("{}: {} after {} steps ({:.1f} s{}): force {:.4g} N (plates {:.4g} and {:.4g}), contact area {:.4g} "
                          "um^2, pressure {:.4g} kPa, F/(P A) - 1 = {:+.4f}, largest stretch {:.4f}{}",
                          label, st.outcome.stop_reason, st.outcome.steps, st.outcome.wall_time,
                          st.solves > 1 ? fmt::format(", {} runs", st.solves) : "", st.measured.force(), st.measured.force_lower,
                          st.measured.force_upper, st.measured.area() * 1e12, st.measured.pressure / 1e3,
                          st.measured.pressure_area_error(), st.measured.max_stretch,
                          std::isfinite(st.relaxation_time)
                              ? fmt::format(", water {:.5f} of the start's, relaxation time {:.4g} s",
                                            st.content_mass / r.steps.front().content_mass, st.relaxation_time)
                              : ""));
    const bool ok = st.ok();
    if (r.failure_step < 0 && ok && st.measured.max_stretch > p.failure_stretch) {
      r.failure_step = static_cast<int>(r.steps.size());
      r.failure_strain_before = r.steps.empty() ? 0.0 : r.steps.back().strain;
    }
    r.steps.push_back(std::move(st));
    write();
    if (!ok) break;  // a step that failed leaves no state to go on from
  }
  return finish();
}

}  // namespace celldry
