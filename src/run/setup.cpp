#include "run/setup.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string>

#include <fmt/format.h>

#include "core/error.hpp"
#include "geometry/initial.hpp"
#include "geometry/voronoi.hpp"
#include "physics/stability.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/fluid_packing.hpp"
#include "physics/summation_density.hpp"

namespace celldry {
namespace {

/// The configuration keys that belong to the whole system: every cell of a system must give them
/// the same values (one time step, one steady-state procedure, one way of coupling and measuring).
bool is_system_key(const std::string& key) {
  for (const char* prefix : {"steady.", "relaxation.", "health.", "analysis.", "tissue."})
    if (key.rfind(prefix, 0) == 0) return true;
  for (const char* k : {"numerics.time_step_s", "numerics.neighbour_skin_over_h", "numerics.sph_precision",
                        "numerics.max_steps", "numerics.check_interval", "procedure.ramp_time_s",
                        "coupling.turgor_load", "coupling.virtual_particles", "coupling.pressure_boundary",
                        "fluid.density_method", "fluid.renormalised_pressure_gradient"})
    if (key == k) return true;
  return false;
}

void require_same_system_options(const std::vector<CellSpec>& cells) {
  const nlohmann::json first = params_to_json(cells.front().p);
  for (std::size_t c = 1; c < cells.size(); ++c) {
    const nlohmann::json other = params_to_json(cells[c].p);
    for (const auto& [key, value] : first.items())
      if (is_system_key(key) && other[key] != value)
        throw InputError(fmt::format("cell {} ({}): {} = {} differs from the first cell's {}; allowed: the same value "
                                     "in every cell (it belongs to the whole system)",
                                     c, cells[c].p.cell_name, key, other[key].dump(), value.dump()));
  }
}

/// One cell, built at the origin: its model (ranges relative to its own arrays), its particles and
/// its topology.
struct BuiltCell {
  CellModel model;
  State state;  // its particles, and its drying state
  WallTopology top;
  std::vector<double> bond_coeff;
};

/// Reflects the points along the axes `mirror` names.
void reflect(std::vector<Vec3>& x, const std::array<bool, 3>& mirror) {
  if (!mirror[0] && !mirror[1] && !mirror[2]) return;
  for (Vec3& v : x) {
    if (mirror[0]) v.x = -v.x;
    if (mirror[1]) v.y = -v.y;
    if (mirror[2]) v.z = -v.z;
  }
}

BuiltCell build_cell(const Params& p, Resolution res, const std::array<bool, 3>& mirror, const CellShape* shape) {
  BuiltCell b;
  CellModel& c = b.model;
  State& s = b.state;
  c.p = p;
  const CellCounts counts = cell_counts(p, res);
  c.h0 = counts.h0;
  // wall
  if (shape) {
    // a given mesh: R0 its vertices' mean distance from their centroid (the measure the smoothing
    // length follows, run/integrator.cpp), each particle an equal share of its area
    s.xw = shape->wall;
    b.top = build_topology(s.xw, shape->triangles);
    Vec3 centroid{};
    for (const Vec3& v : s.xw) centroid += v;
    centroid = centroid / static_cast<double>(s.xw.size());
    double distance = 0;
    for (const Vec3& v : s.xw) distance += norm(v - centroid);
    const double area = mesh_volume_area(s.xw, shape->triangles)[1];
    c.R0 = distance / static_cast<double>(s.xw.size());
    c.site_area = area / static_cast<double>(s.xw.size());
  } else {
    c.R0 = p.radius;
    auto unit = sphere_points(counts.n_wall, p.seed);
    reflect(unit, mirror);  // before the hull, which orients the triangles outwards
    s.xw.resize(unit.size());
    for (std::size_t i = 0; i < unit.size(); ++i) s.xw[i] = unit[i] * c.R0;
    b.top = build_topology(s.xw, convex_hull_triangles(s.xw));
    c.site_area = 4.0 * std::numbers::pi * c.R0 * c.R0 / counts.n_wall;
  }
  s.vw.assign(s.xw.size(), Vec3{});
  c.wall_mass = p.wall_density * p.wall_thickness * c.site_area;
  const std::size_t nb = b.top.bonds.size();
  b.bond_coeff.resize(nb);
  for (std::size_t k = 0; k < nb; ++k) {
    // cot(alpha) + cot(beta) of the angles opposite the bond (non-negative on a Delaunay mesh)
    const auto& hg = b.top.hinges[k];
    auto cot = [&](int apex) {
      const Vec3 u = s.xw[hg[0]] - s.xw[apex], v = s.xw[hg[1]] - s.xw[apex];
      return dot(u, v) / norm(cross(u, v));
    };
    const double cot_sum = p.bond_coefficient == BondCoefficient::cotangent ? cot(hg[2]) + cot(hg[3]) : 0.0;
    b.bond_coeff[k] = law::bond_coefficient(p.bond_coefficient, p.shear_modulus, p.wall_thickness, b.top.bond_l0[k],
                                            b.top.bond_area[k], cot_sum);
  }
  // fluid
  FluidLattice lat;
  if (shape) {
    lat.points = shape->fluid;
    lat.spacing = shape->fluid_spacing;
    lat.volume_per_particle = lat.spacing * lat.spacing * lat.spacing;
  } else {
    lat = fluid_lattice(counts.n_fluid, c.R0, p.gap_over_spacing, p.fluid_lattice);
  }
  c.fluid_spacing = lat.spacing;
  c.r0 = p.gap_over_spacing * c.fluid_spacing;  // the wall-fluid gap (section "coupling" below)
  c.fluid_mass0 = p.density * lat.volume_per_particle;
  s.xf = std::move(lat.points);
  if (!shape) reflect(s.xf, mirror);
  s.vf.assign(s.xf.size(), Vec3{});
  s.rho.assign(s.xf.size(), p.density);
  s.mass.assign(s.xf.size(), c.fluid_mass0);
  const std::vector<Vec3> normal =
      p.fluid_packing > 0 || p.density_method == DensityMethod::summation ? law::vertex_normals(s.xw, b.top) : std::vector<Vec3>{};
  const std::vector<double> curvature = normal.empty() ? std::vector<double>{} : law::vertex_curvatures(s.xw, b.top, normal);
  if (p.fluid_packing > 0) {
    // kept at least half the gap from the wall (the images hold them near the gap itself)
    const auto packing =
        law::pack_fluid(s.xf, s.xw, normal, curvature, c.h0, lat.volume_per_particle, 0.5 * c.r0, p.fluid_packing);
    c.packing_rms_before = packing.rms_deviation_start, c.packing_max_before = packing.max_deviation_start;
    c.packing_rms_after = packing.rms_deviation, c.packing_max_after = packing.max_deviation;
  }
  if (p.density_method == DensityMethod::summation) {
    // the masses whose summation density is rho0 at every lattice point, so that the fluid starts
    // at the turgor
    law::FluidAtDensity fluid = law::fluid_at_density(s.xf, std::move(s.mass), s.xw, normal, curvature, c.h0, p.density);
    s.mass = std::move(fluid.mass);
    s.rho = std::move(fluid.rho);
  }
  CellState cs;
  cs.h = c.h0;
  cs.turgor = cs.turgor_from = cs.turgor_to = cs.traction = p.turgor;
  cs.osmotic = cs.osmotic_from = cs.osmotic_to = p.osmotic_potential;
  s.cells = {cs};
  // coupling
  c.rcut = p.cutoff_over_gap * c.r0;
  c.f0_rep = p.repulsion_strength * p.turgor * c.site_area * c.r0;
  c.f0_att = p.attraction_ratio * c.f0_rep;
  return b;
}

/// Appends `cell`'s mesh, its vertices numbered from `vertex_offset`, to the system's triangles,
/// bonds, lengths, areas and hinges.
void append_mesh(WallTopology& system, const WallTopology& cell, int vertex_offset) {
  const auto shift3 = [&](std::array<int, 3> t) { for (int& v : t) v += vertex_offset; return t; };
  for (const auto& t : cell.triangles) system.triangles.push_back(shift3(t));
  for (auto b : cell.bonds) system.bonds.push_back({b[0] + vertex_offset, b[1] + vertex_offset});
  for (auto h : cell.hinges) {
    for (int& v : h) v += vertex_offset;
    system.hinges.push_back(h);
  }
  system.bond_l0.insert(system.bond_l0.end(), cell.bond_l0.begin(), cell.bond_l0.end());
  system.bond_area.insert(system.bond_area.end(), cell.bond_area.begin(), cell.bond_area.end());
  system.n_vertices += cell.n_vertices;
}

}  // namespace

void initialise(const std::vector<CellSpec>& specs, Resolution res, Model& m, State& s) {
  if (specs.empty()) throw InputError("a system needs at least one cell");
  require_same_system_options(specs);
  m = Model{};
  s = State{};
  m.p = specs.front().p;
  m.resolution = res;
  m.virtual_sites = m.p.virtual_particles == VirtualParticles::edge_midpoints;
  for (std::size_t ci = 0; ci < specs.size(); ++ci) {
    BuiltCell b = build_cell(specs[ci].p, res, specs[ci].mirror, specs[ci].shape.get());
    CellModel& c = b.model;
    c.centre = specs[ci].centre;
    c.fluid = {s.n_fluid(), s.n_fluid() + b.state.n_fluid()};
    c.wall = {s.n_wall(), s.n_wall() + b.state.n_wall()};
    c.bonds = {static_cast<int>(m.top.bonds.size()), static_cast<int>(m.top.bonds.size() + b.top.bonds.size())};
    c.triangles = {static_cast<int>(m.top.triangles.size()),
                   static_cast<int>(m.top.triangles.size() + b.top.triangles.size())};
    const int prev_sites = m.cells.empty() ? 0 : m.cells.back().sites.end;
    c.sites = {prev_sites, prev_sites + c.n_wall() + (m.virtual_sites ? c.bonds.size() : 0)};
    append_mesh(m.top, b.top, c.wall.begin);
    m.bond_coeff.insert(m.bond_coeff.end(), b.bond_coeff.begin(), b.bond_coeff.end());
    const auto append = [](auto& to, const auto& from) { to.insert(to.end(), from.begin(), from.end()); };
    append(s.xf, b.state.xf);
    append(s.vf, b.state.vf);
    append(s.rho, b.state.rho);
    append(s.mass, b.state.mass);
    append(s.xw, b.state.xw);
    append(s.vw, b.state.vw);
    s.cells.push_back(b.state.cells.front());
    m.fluid_cell.insert(m.fluid_cell.end(), static_cast<std::size_t>(c.n_fluid()), static_cast<int>(ci));
    m.wall_cell.insert(m.wall_cell.end(), static_cast<std::size_t>(c.n_wall()), static_cast<int>(ci));
    m.cells.push_back(std::move(c));
    const CellModel& cell = m.cells.back();
    // its time-step limits, at the positions it was built with
    const TimeStepLimits L = stability_limits(m, s, static_cast<int>(ci));
    if (ci == 0 || L.min() < m.limits.min()) m.limits = L;
    // validated under either method: it is the dynamic method's step, and a file that names an
    // unstable one is wrong even while steady.method = relaxation picks its own
    if (m.p.time_step > L.min())
      throw InputError(fmt::format(
          "numerics.time_step_s = {:.3g} is not allowed at {} resolution: it exceeds a stability limit{} "
          "(CFL 0.25 h/c0 = {:.3g} s, viscous {:.3g} s, wall spring {:.3g} s, damped contracted wall {:.3g} s, "
          "wall-fluid coupling {:.3g} s); allowed: a time step <= {:.3g} s",
          m.p.time_step, to_string(res), specs.size() > 1 ? fmt::format(" of cell {} ({})", ci, cell.p.cell_name) : "",
          L.cfl, L.viscous, L.wall_spring, L.wall_damped, L.coupling, L.min()));
    // then moved to its centre (a cell at the origin keeps the very bits it was built with)
    if (cell.centre.x != 0.0 || cell.centre.y != 0.0 || cell.centre.z != 0.0) {
      for (int i = cell.wall.begin; i < cell.wall.end; ++i) s.xw[i] += cell.centre;
      for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) s.xf[i] += cell.centre;
    }
  }
  build_incidence(m.top);
  m.dt = m.relaxation() ? m.p.relaxation_dt_safety * m.limits.min() : m.p.time_step;
}

void initialise(const Params& p, Resolution res, Model& m, State& s) { initialise({CellSpec{p, Vec3{}}}, res, m, s); }

void remove_fluid(Model& m, State& s) {
  s.xf.clear(), s.vf.clear(), s.rho.clear(), s.mass.clear();
  m.fluid_cell.clear();
  for (auto& c : m.cells) c.fluid = Range{};
}

}  // namespace celldry
