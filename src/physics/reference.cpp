#include "physics/reference.hpp"

#include <cmath>

#include "physics/bending.hpp"
#include "physics/cell_contact.hpp"
#include "physics/pressure.hpp"
#include "physics/sph_fluid.hpp"
#include "physics/stiff_bond.hpp"
#include "physics/summation_density.hpp"
#include "physics/terms.hpp"
#include "physics/plates.hpp"
#include "physics/turgor_traction.hpp"
#include "physics/wall_images.hpp"

namespace celldry {

namespace {

/// Each cell's h now, as the kernels use it (law::SplineDerivative).
law::SplineDerivative<double> kernel_of(const State& s, int c) { return law::SplineDerivative<double>::of(s.cells[c].h); }

/// The wall sites' positions: every cell's vertices, then its bond midpoints.
std::vector<Vec3> site_positions(const Model& m, const State& s) {
  std::vector<Vec3> sites(static_cast<std::size_t>(m.n_sites()));
  for (const auto& c : m.cells) {
    for (int i = c.wall.begin; i < c.wall.end; ++i) sites[c.sites.begin + (i - c.wall.begin)] = s.xw[i];
    if (m.virtual_sites)
      for (int k = c.bonds.begin; k < c.bonds.end; ++k)
        sites[c.sites.begin + c.n_wall() + (k - c.bonds.begin)] = (s.xw[m.top.bonds[k][0]] + s.xw[m.top.bonds[k][1]]) * 0.5;
  }
  return sites;
}

/// Calls f(k, j, law) for every pair k < j of wall sites of different cells of a tissue, with the
/// contact law of their two cells.
template <class F>
void for_each_contact_pair(const Model& m, F&& f) {
  const TissueModel& T = m.tissue;
  for (int k = 0; k < m.n_sites(); ++k)
    for (int j = k + 1; j < m.n_sites(); ++j) {
      const int ck = T.site_cell[k], cj = T.site_cell[j];
      if (ck != cj)
        f(k, j, law::WallContact{0.5 * (T.contact_distance[ck] + T.contact_distance[cj]),
                                 0.5 * (T.contact_stiffness[ck] + T.contact_stiffness[cj])});
    }
}

/// Every fluid particle's wall mirror, from every wall particle of its cell.
std::vector<law::WallPlane> wall_mirrors(const Model& m, const State& s) {
  const std::vector<Vec3> normal = law::vertex_normals(s.xw, m.top);
  const std::vector<double> curvature = law::vertex_curvatures(s.xw, m.top, normal);
  std::vector<law::WallPlane> plane(s.xf.size());
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cell = m.cells[c];
    std::vector<int> wall;
    for (int v = cell.wall.begin; v < cell.wall.end; ++v) wall.push_back(v);
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i)
      plane[i] = law::nearest_wall_plane(s.xf[i], wall, s.xw.data(), normal.data(), curvature.data(), s.cells[c].h);
  }
  return plane;
}

/// The summation density of every fluid particle: its own share, then every pair of its cell,
/// with the images across each particle's wall mirror.
std::vector<double> summation_densities(const Model& m, const State& s, const std::vector<law::WallPlane>& plane) {
  std::vector<double> rho(s.xf.size());
  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cell = m.cells[c];
    const double h = s.cells[c].h;
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) rho[i] = law::SummationDensity::self(s.mass[i], s.xf[i], plane[i], h);
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i)
      for (int j = i + 1; j < cell.fluid.end; ++j) {
        const double W = law::CubicSpline::W(norm(s.xf[i] - s.xf[j]), h);
        rho[i] += s.mass[j] * law::SummationDensity::weight(W, s.xf[i], s.xf[j], plane[i], h);
        rho[j] += s.mass[i] * law::SummationDensity::weight(W, s.xf[j], s.xf[i], plane[j], h);
      }
  }
  return rho;
}

}  // namespace

ReferenceForces reference_forces(const Model& m, const State& state, const ImposedPressure& imposed) {
  // under summation the terms see the state with its summed densities
  State summed;
  std::vector<law::WallPlane> mirror;
  if (m.p.density_method == DensityMethod::summation) {
    summed = state;
    mirror = wall_mirrors(m, state);
    summed.rho = summation_densities(m, state, mirror);
  }
  const State& s = m.p.density_method == DensityMethod::summation ? summed : state;
  const int nf = s.n_fluid(), nv = s.n_wall();
  const bool traction_load = m.p.turgor_load == TurgorLoad::wall_traction;
  ReferenceForces r;
  r.density = s.rho;
  r.sph_acceleration.assign(nf, Vec3{});
  r.sph_drho.assign(nf, 0.0);
  r.sph_acceleration_scale.assign(nf, 0.0);
  r.sph_drho_scale.assign(nf, 0.0);
  r.coupling_on_fluid.assign(nf, Vec3{});
  r.images_on_fluid.assign(nf, Vec3{});
  r.gradient_moment.assign(nf, 1.0);
  r.transfer_dmass.assign(nf, 0.0);
  r.transfer_drho.assign(nf, 0.0);
  r.coupling_on_sites.assign(static_cast<std::size_t>(m.n_sites()), Vec3{});
  for (auto* v : {&r.images_on_wall, &r.coupling_on_wall, &r.stiff, &r.contraction, &r.dashpot, &r.bending, &r.traction, &r.plates}) v->assign(nv, Vec3{});
  const std::vector<double> absolute = fluid_pressures(m, s);
  const std::vector<Vec3> sites = site_positions(m, s);

  for (int c = 0; c < m.n_cells(); ++c) {
    const CellModel& cell = m.cells[c];
    CellTerms terms = CellTerms::of(cell);
    terms.wall_fluid = wall_fluid_now(cell, s.cells[c].h);
    const CellState& cs = s.cells[c];
    // the wall's load: the turgor, or the pressure of a cell that holds its water, computed here
    // from the geometry rather than read from CellState::traction
    const double load = cs.holds_water ? held_water_pressure(m, s, c) : cs.sealed ? sealed_pressure(m, s, c) : cs.turgor;
    const double gauge = traction_load ? gauge_reference(m, cs, load) : 0.0;
    // fluid.renormalised_pressure_gradient: every particle's gradient moment over every other
    // particle of the cell within 2h, and over the images across its mirror under the mirror boundary
    std::vector<double>& moment = r.gradient_moment;
    const bool with_images = !mirror.empty() && m.p.pressure_boundary == PressureBoundary::mirror;
    if (m.p.renormalised_gradient) {
      const double h = cs.h;
      for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) {
        double sum = 0;
        for (int j = cell.fluid.begin; j < cell.fluid.end; ++j) {
          const double rij = norm(s.xf[i] - s.xf[j]), vj = s.mass[j] / s.rho[j];
          if (j != i && rij >= 2.0 * h) continue;
          if (j != i) sum += law::gradient_moment(vj, rij, h);
          if (with_images && mirror[i].found) {
            const law::Image im = mirror[i].mirror(s.xf[j]);
            const double ri = norm(s.xf[i] - im.x);
            if (ri > 0) sum += law::gradient_moment(vj * im.weight, ri, h);
          }
        }
        moment[i] = sum;
      }
    }
    // SPH: every pair of the cell's fluid particles, i < j, by law::sph_pair
    const auto dW = kernel_of(s, c);
    const double two_mu = 2.0 * terms.viscosity;
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i)
      for (int j = i + 1; j < cell.fluid.end; ++j) {
        const Vec3 d = s.xf[i] - s.xf[j];
        const double r2 = norm2(d);
        if (!(r2 < dW.support2)) continue;
        const Vec3 v = s.vf[i] - s.vf[j];
        const double pi = (absolute[i] - gauge) / (s.rho[i] * s.rho[i]) / moment[i],
                     pj = (absolute[j] - gauge) / (s.rho[j] * s.rho[j]) / moment[j];
        const auto rates = law::sph_pair(d.x, d.y, d.z, v.x, v.y, v.z, dW.over_r(r2), two_mu / s.rho[i], 1.0 / s.rho[j], pi, pj);
        const Vec3 C{rates.cx, rates.cy, rates.cz};
        r.sph_acceleration[i] += C * s.mass[j];
        r.sph_acceleration[j] -= C * s.mass[i];
        r.sph_drho[i] += rates.s * s.mass[j];
        r.sph_drho[j] += rates.s * s.mass[i];
        r.sph_acceleration_scale[i] += norm(C) * s.mass[j], r.sph_acceleration_scale[j] += norm(C) * s.mass[i];
        r.sph_drho_scale[i] += std::abs(rates.s) * s.mass[j], r.sph_drho_scale[j] += std::abs(rates.s) * s.mass[i];
      }
    // the wall's mirror images (coupling.pressure_boundary = mirror): every particle of the cell
    // against its own image and every other particle's image across its mirror, the reaction
    // shared among the wall particles within 2h of the imaged particle (of the particle itself
    // when the imaged one has no mirror) by their kernel weights
    if (with_images) {
      const double h = cs.h;
      const auto a = [&](int i) { return (absolute[i] - gauge) / (s.rho[i] * s.rho[i]) / moment[i]; };
      const auto react = [&](int k, const Vec3& f) {
        double total = 0;
        for (int v = cell.wall.begin; v < cell.wall.end; ++v) total += law::CubicSpline::W(norm(s.xw[v] - s.xf[k]), h);
        for (int v = cell.wall.begin; v < cell.wall.end; ++v)
          r.images_on_wall[v] -= f * (law::CubicSpline::W(norm(s.xw[v] - s.xf[k]), h) / total);
      };
      for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) {
        if (!mirror[i].found) continue;
        for (int j = cell.fluid.begin; j < cell.fluid.end; ++j) {
          if (j != i && !(norm2(s.xf[i] - s.xf[j]) < 4.0 * h * h)) continue;  // the neighbours within 2h
          const law::Image im = mirror[i].mirror(s.xf[j]);
          const Vec3 f = law::MirrorPressure::force(s.mass[i], s.mass[j] * im.weight, a(i), a(j), s.xf[i], im.x, h);
          if (norm2(f) == 0.0) continue;
          r.images_on_fluid[i] += f;
          react(mirror[j].found ? j : i, f);
        }
      }
    }
    // wall-fluid: every fluid particle of the cell against every site of the cell
    for (int i = cell.fluid.begin; i < cell.fluid.end; ++i)
      for (int k = cell.sites.begin; k < cell.sites.end; ++k) {
        const Vec3 d = s.xf[i] - sites[k];
        const Vec3 f = d * terms.wall_fluid.f_over_r(norm2(d));
        r.coupling_on_fluid[i] += f;
        r.coupling_on_sites[k] -= f;
      }
    for (int i = cell.wall.begin; i < cell.wall.end; ++i) r.coupling_on_wall[i] += r.coupling_on_sites[cell.sites.begin + (i - cell.wall.begin)];
    if (m.virtual_sites)
      for (int k = cell.bonds.begin; k < cell.bonds.end; ++k) {
        const Vec3 half = r.coupling_on_sites[cell.sites.begin + cell.n_wall() + (k - cell.bonds.begin)] * 0.5;
        r.coupling_on_wall[m.top.bonds[k][0]] += half;
        r.coupling_on_wall[m.top.bonds[k][1]] += half;
      }
    // the bonds: stiff tension, contraction and dashpot on each end, equal and opposite
    const bool contracting = !s.bond_ref.empty() && cs.contraction_factor != 1.0;
    for (int k = cell.bonds.begin; k < cell.bonds.end; ++k) {
      const int a = m.top.bonds[k][0], b = m.top.bonds[k][1];
      const Vec3 d = s.xw[b] - s.xw[a];
      const double l = norm(d);
      const Vec3 n = d / l;  // from a to b
      const Vec3 stiff = n * law::StiffBond{m.bond_coeff[k], m.top.bond_l0[k]}.shrunk(cs.rest_factor).tension(l);
      const Vec3 contraction = contracting ? n * terms.drying.bond(s.bond_ref[k], cs.contraction_factor).tension(l) : Vec3{};
      const Vec3 dashpot = terms.dashpot.force(n, s.vw[a] - s.vw[b]);
      r.stiff[a] += stiff, r.stiff[b] -= stiff;
      r.contraction[a] += contraction, r.contraction[b] -= contraction;
      r.dashpot[a] += dashpot, r.dashpot[b] -= dashpot;
      // the bending element on the same edge
      if (terms.bending.kb > 0) {
        const auto& hg = m.top.hinges[k];
        Vec3 f[4];
        terms.bending.hinge(m.top.bond_l0[k]).forces(s.xw[hg[0]], s.xw[hg[1]], s.xw[hg[2]], s.xw[hg[3]], f);
        for (int q = 0; q < 4; ++q) r.bending[hg[q]] += f[q];
      }
    }
    // the pressure load on the triangles
    double pressure = imposed.active ? imposed.pressure : 0.0;
    if (traction_load && nf > 0) pressure += load;
    const law::TurgorTraction traction{pressure};
    for (int k = cell.triangles.begin; k < cell.triangles.end && pressure != 0.0; ++k) {
      const auto& t = m.top.triangles[k];
      const Vec3 corner = traction.corner_force(cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]) * 0.5);
      for (int v : t) r.traction[v] += corner;
    }
    // mass transfer
    if (terms.mass_transfer && !cs.holds_water) {
      double area = 0;
      for (int k = cell.triangles.begin; k < cell.triangles.end; ++k) {
        const auto& t = m.top.triangles[k];
        area += 0.5 * norm(cross(s.xw[t[1]] - s.xw[t[0]], s.xw[t[2]] - s.xw[t[0]]));
      }
      const double coef = law::MassTransfer::coefficient(area, terms.transfer.permeability, cell.n_fluid());
      for (int i = cell.fluid.begin; i < cell.fluid.end; ++i) {
        r.transfer_dmass[i] = law::MassTransfer::mass_rate(coef, s.rho[i], absolute[i], cs.osmotic);
        r.transfer_drho[i] = law::MassTransfer::density_rate(s.rho[i], s.mass[i], r.transfer_dmass[i]);
      }
    }
  }
  // the forces between the cells of a tissue, every pair of sites of different cells
  r.contact.assign(nv, Vec3{});
  r.lamella.assign(nv, Vec3{});
  const TissueModel& T = m.tissue;
  if (T.contact) {
    // the wall particles a site's force acts on, with their shares
    const auto share = [&](int site, const Vec3& f) {
      const CellModel& c = m.cells[T.site_cell[site]];
      const int q = site - c.sites.begin;
      if (q < c.n_wall()) {
        r.contact[c.wall.begin + q] += f;
      } else {
        const auto& b = m.top.bonds[c.bonds.begin + (q - c.n_wall())];
        r.contact[b[0]] += f * 0.5;
        r.contact[b[1]] += f * 0.5;
      }
    };
    for_each_contact_pair(m, [&](int k, int j, const law::WallContact& pair) {
      const Vec3 f = pair.force(sites[k] - sites[j]);
      share(k, f);
      share(j, -f);
    });
  }
  for (std::size_t b = 0; b < T.lamella.size(); ++b) {
    if (!s.lamella_intact(static_cast<int>(b))) continue;
    const auto [i, j] = T.lamella[b];
    const Vec3 f = law::LamellaBond{T.lamella_l0[b], T.lamella_k[b], T.lamella_thickness}.force(s.xw[i] - s.xw[j]);
    r.lamella[i] += f;
    r.lamella[j] -= f;
  }
  // the compression test's plates, on every wall particle
  if (s.plates.active)
    for (int i = 0; i < nv; ++i) r.plates[i] = Vec3{0.0, 0.0, plate_force(s.plates, s.xw[i].z, s.vw[i].z)};
  return r;
}

double reference_tissue_energy(const Model& m, const State& s) {
  const TissueModel& T = m.tissue;
  double energy = 0;
  if (T.contact) {
    const std::vector<Vec3> sites = site_positions(m, s);
    for_each_contact_pair(m, [&](int k, int j, const law::WallContact& pair) { energy += pair.energy(norm(sites[k] - sites[j])); });
  }
  for (std::size_t b = 0; b < T.lamella.size(); ++b)
    if (s.lamella_intact(static_cast<int>(b)))
      energy += law::LamellaBond{T.lamella_l0[b], T.lamella_k[b], T.lamella_thickness}.energy(
          norm(s.xw[T.lamella[b][0]] - s.xw[T.lamella[b][1]]));
  return energy;
}

double reference_plate_energy(const State& s) {
  double energy = 0;
  if (s.plates.active)
    for (const Vec3& x : s.xw) energy += plate_energy(s.plates, x.z);
  return energy;
}

}  // namespace celldry
