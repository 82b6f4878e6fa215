#include "state/size.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/memory.hpp"

namespace celldry {

Resolution parse_resolution(const std::string& s) {
  if (s == "paper") return Resolution::Paper;
  if (s == "coarse") return Resolution::Coarse;
  throw InputError(fmt::format("--resolution = '{}' is not allowed; allowed: 'paper', 'coarse'", s));
}

std::string to_string(Resolution r) { return r == Resolution::Paper ? "paper" : "coarse"; }

CellCounts scaled_counts(const Params& p, int n_wall) {
  // the wall spacing goes as 1/sqrt(n_wall); the fluid spacing and h are scaled by the same factor f
  CellCounts c;
  c.n_wall = n_wall;
  const double f = std::sqrt(static_cast<double>(p.n_wall) / n_wall);
  c.n_fluid = std::max(8, static_cast<int>(std::lround(p.n_fluid / (f * f * f))));
  c.h0 = p.smoothing_length * f;
  return c;
}

CellCounts cell_counts(const Params& p, Resolution res) {
  if (res == Resolution::Paper) return {p.n_fluid, p.n_wall, p.smoothing_length};
  return scaled_counts(p, p.coarse_n_wall);
}

Params at_wall_count(const Params& p, int n_wall) {
  if (n_wall < 12)
    throw InputError(fmt::format("a resolution of {} wall particles is not allowed; allowed: at least 12", n_wall));
  Params q = p;
  const CellCounts c = scaled_counts(p, n_wall);
  q.n_wall = c.n_wall;
  q.n_fluid = c.n_fluid;
  q.smoothing_length = c.h0;
  q.coarse_n_wall = std::min(p.coarse_n_wall, n_wall);  // numerics.coarse_n_wall may not exceed cell.n_wall
  // finer than the paper: the fixed time step of the dynamic method shrinks as f^2, as the damped
  // contracted wall's limit (m_wall / damping, m_wall ~ spacing^2) does; the CFL (h) and wall-spring
  // (sqrt(m_wall)) limits shrink only as f. Coarser levels keep it, as the coarse resolution does.
  if (n_wall > p.n_wall) q.time_step = p.time_step * static_cast<double>(p.n_wall) / n_wall;
  return q;
}

SizeEstimate estimate_size(const Params& p, Resolution res) {
  SizeEstimate e;
  e.counts = cell_counts(p, res);
  const double nf = e.counts.n_fluid, nw = e.counts.n_wall;
  e.n_bonds = 3L * e.counts.n_wall - 6;
  e.n_triangles = 2L * e.counts.n_wall - 4;
  e.n_virtual_sites = p.virtual_particles == VirtualParticles::edge_midpoints ? e.n_bonds : 0;
  // the lattice fills the sphere of radius R - gap s: s^3 nf = (4/3) pi (R - gap s)^3
  double s = std::cbrt(4.0 / 3.0 * std::numbers::pi / nf) * p.radius;
  for (int it = 0; it < 20; ++it) s = std::cbrt(4.0 / 3.0 * std::numbers::pi / nf) * std::max(0.0, p.radius - p.gap_over_spacing * s);
  e.fluid_spacing = s;
  const double reach = (2.0 + p.neighbour_skin) * e.counts.h0;
  // neighbours within the reach, the fraction of a particle's ball inside the fluid's sphere
  // averaged over the sphere (1 - 3x/4 + x^3/16 for x = reach / radius <= 2) taken off
  const double x = std::min(2.0, reach / std::max(p.radius - p.gap_over_spacing * s, s));
  const double inside = 1.0 - 0.75 * x + x * x * x / 16.0;
  const double neighbours = std::min(nf - 1, inside * 4.0 / 3.0 * std::numbers::pi * std::pow(reach / s, 3));
  e.fluid_pairs = 0.5 * nf * neighbours;
  // Bytes, from the arrays a running state holds (state/state.hpp, physics/forces.hpp): per fluid
  // particle the State twice (the running state and the last good one, 64 bytes each), the
  // workspace's rates and records (about 140) and the list build's rows (about 40); per fluid pair
  // the list entries, slots and per-slot rates (about 70 with the slots' padding); per wall
  // particle its State (twice 72), topology (about 220), per-bond forces, sites and triangle areas
  // (about 600) and its share of the fluid-site pairs (about 400). While a state writes its
  // checkpoint and particle files it holds their bytes too (about 400 per particle), and the
  // outline's raster images take about 3 MB. Against the peak resident memory of runs of 5,149,
  // 51,490 and 514,900 particles (apple, h scaled to keep h/spacing): 10.9, 96 and 872 MB above
  // the program's own 6 MB, estimated 11.8, 92 and 885 MB.
  e.bytes_per_state = nf * (2 * 64.0 + 140.0 + 40.0) + e.fluid_pairs * 70.0 + nw * (2 * 72.0 + 220.0 + 600.0 + 400.0) +
                      (nf + nw) * 400.0 + 3e6;
  return e;
}

void require_memory(const SizeEstimate& size, int states, const std::string& what) {
  const auto available = available_memory_bytes();
  const double need = size.bytes_per_state * std::max(1, states);
  if (!available || need <= *available) return;
  throw InputError(fmt::format(
      "{} needs about {:.3g} GB of memory ({} running state{} of {} fluid + {} wall particles, {:.3g} GB each) and "
      "this machine has {:.3g} GB available; allowed: a smaller system (cell.n_fluid, cell.n_wall, or "
      "--resolution coarse), fewer states at once (--jobs), or --no-memory-check to run anyway",
      what, need / 1e9, std::max(1, states), states > 1 ? "s" : "", size.counts.n_fluid, size.counts.n_wall,
      size.bytes_per_state / 1e9, *available / 1e9));
}

}  // namespace celldry
