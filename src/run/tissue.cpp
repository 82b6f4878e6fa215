#include "run/tissue.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <numbers>
#include <stdexcept>
#include <tuple>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/error.hpp"
#include "core/random.hpp"
#include "core/version.hpp"
#include "geometry/initial.hpp"
#include "geometry/packing.hpp"
#include "io/files.hpp"
#include "neighbours/cell_list.hpp"
#include "physics/forces.hpp"
#include "run/summary.hpp"

namespace celldry {

namespace fs = std::filesystem;

double contact_distance(const Params& p, double bond_length_sum, double bonds) {
  return p.contact_distance_length > 0 ? p.contact_distance_length : p.contact_distance_over_spacing * bond_length_sum / bonds;
}

double contact_distance(const Params& p, Resolution res) {
  if (p.contact_distance_length > 0) return p.contact_distance_length;  // no mesh to build
  // the wall mesh the cell is built with (run/setup.cpp), at the origin
  std::vector<Vec3> x = sphere_points(cell_counts(p, res).n_wall, p.seed);
  for (Vec3& v : x) v = v * p.radius;
  const WallTopology top = build_topology(x, convex_hull_triangles(x));
  double sum = 0;
  for (double l : top.bond_l0) sum += l;
  return contact_distance(p, sum, static_cast<double>(top.bond_l0.size()));
}

Params varied_cell(const Params& p, int index) {
  Params c = p;
  // one stream per cell, from the seed and the index; every key takes its deviate in this order
  // whether or not it varies, so that turning one key's variation on leaves the others' draws
  std::uint64_t state = p.seed * 0x100000001b3ULL + static_cast<std::uint64_t>(index) + 1;
  const double zG = standard_normal(state), zt = standard_normal(state), za = standard_normal(state),
               zb = standard_normal(state), zL = standard_normal(state);
  c.shear_modulus = varied(p.shear_modulus, p.cv_shear_modulus, zG);
  c.wall_thickness = varied(p.wall_thickness, p.cv_wall_thickness, zt);
  c.contraction_a = varied(p.contraction_a, p.cv_contraction_a, za);
  c.contraction_b = varied(p.contraction_b, p.cv_contraction_b, zb);
  c.permeability = varied(p.permeability, p.cv_permeability, zL);
  const std::string source = fmt::format("cell {} of the tissue (varied by tissue.*_cv)", index);
  const auto bound = [&](const char* key, double value, double lo, double hi) {
    if (!(value >= lo && value <= hi))
      throw InputError(fmt::format("{}: {} = {:.6g} is not allowed; allowed: {} to {} (a smaller coefficient of "
                                   "variation, or another seed)",
                                   source, key, value, lo, hi));
  };
  bound("cell.contraction_a", c.contraction_a, 0.0, 1.0);
  bound("cell.contraction_b", c.contraction_b, 0.0, 1.0);
  validate(c, source);
  return c;
}

VoronoiTissue voronoi_tissue(const Params& p, Resolution res) {
  VoronoiTissue t;
  const int nx = p.tissue_cells_x, ny = p.tissue_cells_y, nz = p.tissue_cells_z;
  const double a = std::cbrt(4.0 / 3.0 * std::numbers::pi / (1.0 - p.tissue_porosity)) * p.radius;
  t.lattice_spacing = a;
  t.lo = Vec3{-0.5 * a, -0.5 * a, -0.5 * a};
  t.hi = Vec3{(nx - 0.5) * a, (ny - 0.5) * a, (nz - 0.5) * a};
  const double box = (t.hi.x - t.lo.x) * (t.hi.y - t.lo.y) * (t.hi.z - t.lo.z);
  std::vector<Vec3> seeds;
  if (p.tissue_seeds == TissueSeeds::jittered_lattice) {
    // one stream from the seed, three uniform deviates per cell in cell order
    std::uint64_t state = p.seed * 0x9e3779b97f4a7c15ULL + 0x7f4a7c15ULL;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i) {
          double u[3];
          for (double& v : u) v = 2.0 * uniform01(state) - 1.0;
          seeds.push_back(Vec3{(i + p.tissue_jitter * u[0]) * a, (j + p.tissue_jitter * u[1]) * a,
                               (k + p.tissue_jitter * u[2]) * a});
        }
  } else {
    // the spheres' centres, in the slab order of the lattice's cells (z, then y, then x) so that the
    // cells' indices run through the block as they do on the lattice
    try {
      t.packing = random_sphere_packing(nx * ny * nz, t.lo, t.hi, p.tissue_radius_cv, p.seed);
    } catch (const std::runtime_error& e) {
      throw InputError(fmt::format("tissue.radius_cv = {:g} is not allowed for a {}x{}x{} block ({}); allowed: a smaller "
                                   "tissue.radius_cv, or a block thicker along its thinnest side",
                                   p.tissue_radius_cv, nx, ny, nz, e.what()));
    }
    std::vector<int> order(t.packing.centre.size());
    for (std::size_t c = 0; c < order.size(); ++c) order[c] = static_cast<int>(c);
    const auto key = [&](int c) {
      const Vec3& x = t.packing.centre[static_cast<std::size_t>(c)];
      return std::tuple{std::floor((x.z - t.lo.z) / a), std::floor((x.y - t.lo.y) / a), x.x};
    };
    std::stable_sort(order.begin(), order.end(), [&](int l, int r) { return key(l) < key(r); });
    SpherePacking sorted;
    sorted.fraction = t.packing.fraction;
    for (int c : order) {
      sorted.centre.push_back(t.packing.centre[static_cast<std::size_t>(c)]);
      sorted.radius.push_back(t.packing.radius[static_cast<std::size_t>(c)]);
    }
    t.packing = std::move(sorted);
    seeds = t.packing.centre;
  }
  const double dc = contact_distance(p, res);
  const auto planes = voronoi_cells(seeds, t.lo, t.hi, dc, t.packing.radius);
  const CellCounts counts = cell_counts(p, res);
  // the cells' volumes at softness l, cast along the single cell's mesh directions from a point
  // deep inside each cell
  const std::vector<Vec3> unit = sphere_points(counts.n_wall, p.seed);
  const auto unit_triangles = convex_hull_triangles(unit);
  std::vector<Vec3> inner;
  for (const auto& pl : planes) inner.push_back(central_point(pl));
  const auto measure = [&](double l, std::vector<double>* areas) {
    double volume = 0;
    std::vector<Vec3> x(unit.size());
    for (std::size_t c = 0; c < planes.size(); ++c) {
      const RoundedPolytope shape{planes[c], l};
      if (!(shape.level(inner[c]) < 0)) return -1.0;  // rounded away
      for (std::size_t i = 0; i < unit.size(); ++i) x[i] = inner[c] + unit[i] * shape.distance_along(inner[c], unit[i]);
      for (Vec3& v : x) v -= inner[c];
      const auto [v, ar] = mesh_volume_area(x, unit_triangles);
      volume += v;
      if (areas) areas->push_back(ar);
    }
    return 1.0 - volume / box;
  };
  t.gap_porosity = measure(0.0, nullptr);
  const std::string where = fmt::format("{} resolution, {}x{}x{} cells, contact distance {:.3g} um", to_string(res),
                                        nx, ny, nz, dc * 1e6);
  if (p.tissue_porosity < t.gap_porosity)
    throw InputError(fmt::format("tissue.porosity = {:.4g} is not allowed here ({}): the gaps between the cells' "
                                 "faces alone leave {:.4g}; allowed: {:.4g} to 0.6 (or a smaller contact distance: a finer "
                                 "resolution or a smaller tissue.contact_distance_over_spacing, or a smaller "
                                 "tissue.contact_distance_um)",
                                 p.tissue_porosity, where, t.gap_porosity, t.gap_porosity));
  // the porosity grows with the softness: bracket, then bisect
  const auto softness_for = [&](double target) {
    double lo = 0, hi = 0.01 * a;
    if (t.gap_porosity >= target) return 0.0;
    for (;;) {
      const double phi = measure(hi, nullptr);
      if (phi < 0 || hi > a)
        throw InputError(fmt::format("tissue.porosity = {:.4g} is not allowed here ({}): the cells are rounded away "
                                     "before the block reaches it; allowed: {:.4g} to a porosity the rounding reaches",
                                     p.tissue_porosity, where, t.gap_porosity));
      if (phi >= target) break;
      lo = hi, hi *= 1.5;
    }
    for (int it = 0; it < 40; ++it) {
      const double mid = 0.5 * (lo + hi);
      (measure(mid, nullptr) < target ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  };
  // the cells at softness l: meshed at the single cell's wall density, the fluid lattice inside
  const double sphere_area = 4.0 * std::numbers::pi * p.radius * p.radius;
  const double fluid_spacing = fluid_lattice(counts.n_fluid, p.radius, p.gap_over_spacing, p.fluid_lattice).spacing;
  const double gap = p.gap_over_spacing * fluid_spacing;
  // returns the probe's porosity at l, for the correction below
  const auto build = [&](double l) {
    t.softness = l;
    t.cells.clear(), t.volume.clear();
    t.worst = MeshQuality{1e300, 0, 180, 0};
    std::vector<double> areas;
    const double probe = measure(l, &areas);
    double volume = 0;
    for (std::size_t c = 0; c < planes.size(); ++c) {
      const RoundedPolytope shape{planes[c], l};
      const int n = std::max(12, static_cast<int>(std::lround(counts.n_wall * areas[c] / sphere_area)));
      const CellMesh mesh = mesh_rounded_polytope(shape, n, p.seed + 7919 * (c + 1), 40);
      auto cs = std::make_shared<CellShape>();
      cs->wall = mesh.x;
      cs->triangles = mesh.triangles;
      cs->fluid_spacing = fluid_spacing;
      double reach = 0;
      for (const Vec3& v : mesh.x) reach = std::max(reach, norm(v));
      for (const Vec3& q : lattice_points(fluid_spacing, reach, p.fluid_lattice))
        if (shape.level(mesh.centre + q) <= -gap) cs->fluid.push_back(q);
      sort_slab_order(cs->fluid);
      const MeshQuality q = mesh_quality(mesh.x, mesh.triangles);
      t.worst.shortest = std::min(t.worst.shortest, q.shortest);
      t.worst.longest = std::max(t.worst.longest, q.longest);
      t.worst.smallest_angle_deg = std::min(t.worst.smallest_angle_deg, q.smallest_angle_deg);
      t.worst.negative_cotangent += q.negative_cotangent;
      t.volume.push_back(mesh.volume);
      volume += mesh.volume;
      t.cells.push_back(CellSpec{varied_cell(p, static_cast<int>(c)), seeds[c] + mesh.centre, {}, std::move(cs)});
    }
    t.porosity = 1.0 - volume / box;
    return probe;
  };
  // the probe's coarse cast and the final meshes differ in volume by their discretisation: one
  // correction by the difference found at the first softness
  const double probe = build(softness_for(p.tissue_porosity));
  if (std::abs(t.porosity - p.tissue_porosity) > 1e-3) build(softness_for(p.tissue_porosity - (t.porosity - probe)));
  return t;
}

std::vector<CellSpec> tissue_cells(const Params& p, Resolution res) {
  if (p.tissue_geometry == TissueGeometry::voronoi) return voronoi_tissue(p, res).cells;
  const double spacing = 2.0 * p.radius + contact_distance(p, res);  // centre to centre
  std::vector<CellSpec> cells;
  for (int k = 0; k < p.tissue_cells_z; ++k)
    for (int j = 0; j < p.tissue_cells_y; ++j)
      for (int i = 0; i < p.tissue_cells_x; ++i) {
        CellSpec c{varied_cell(p, static_cast<int>(cells.size())), Vec3{}, {}};
        if (p.tissue_lattice == TissueLattice::cubic) {
          c.centre = Vec3{i * spacing, j * spacing, k * spacing};
          c.mirror = {i % 2 == 1, j % 2 == 1, k % 2 == 1};
        } else {
          // hexagonal close packing (ABAB layers) of spheres of diameter `spacing`
          const double r = 0.5 * spacing;
          c.centre = Vec3{r * (2 * i + (j + k) % 2), r * std::sqrt(3.0) * (j + (k % 2) / 3.0),
                          r * 2.0 * std::sqrt(6.0) / 3.0 * k};
        }
        cells.push_back(c);
      }
  return cells;
}

void add_tissue_forces(Model& m, State& s) {
  TissueModel& T = m.tissue;
  T = TissueModel{};
  s.lamella_broken_at.clear();
  const int nc = m.n_cells();
  if (nc < 2) return;
  T.contact = true;
  for (const CellModel& c : m.cells) {
    double sum = 0;
    for (int k = c.bonds.begin; k < c.bonds.end; ++k) sum += m.top.bond_l0[k];
    T.contact_distance.push_back(contact_distance(c.p, sum, static_cast<double>(c.bonds.size())));
    T.contact_stiffness.push_back(c.p.contact_stiffness_ratio * c.p.shear_modulus * c.p.wall_thickness);
    T.contact_range = std::max(T.contact_range, T.contact_distance.back());
  }
  T.site_cell.assign(static_cast<std::size_t>(m.n_sites()), 0);
  for (int c = 0; c < nc; ++c)
    for (int k = m.cells[c].sites.begin; k < m.cells[c].sites.end; ++k) T.site_cell[k] = c;
  T.lamella_thickness = m.p.lamella_thickness;
  T.lamella_breaking_strain = m.p.lamella_breaking_strain;
  form_lamella(m, s, m.p.adhesion && m.p.lamella_formed == LamellaFormed::set_up);
  // wall particle -> the midpoint sites of its bonds
  T.vertex_midpoint_offset.assign(static_cast<std::size_t>(s.n_wall()) + 1, 0);
  if (m.virtual_sites) {
    for (const auto& b : m.top.bonds) ++T.vertex_midpoint_offset[b[0] + 1], ++T.vertex_midpoint_offset[b[1] + 1];
    for (int i = 0; i < s.n_wall(); ++i) T.vertex_midpoint_offset[i + 1] += T.vertex_midpoint_offset[i];
    T.vertex_midpoint.resize(static_cast<std::size_t>(T.vertex_midpoint_offset.back()));
    std::vector<int> next(T.vertex_midpoint_offset.begin(), T.vertex_midpoint_offset.end() - 1);
    for (int k = 0; k < static_cast<int>(m.top.bonds.size()); ++k)
      for (int end : m.top.bonds[k]) T.vertex_midpoint[next[end]++] = midpoint_site(m, k);
  }
}

void form_lamella(Model& m, State& s, bool bonds) {
  TissueModel& T = m.tissue;
  T.lamella.clear(), T.lamella_l0.clear(), T.lamella_k.clear();
  if (bonds && T.contact) {
    // every pair of wall particles of different cells within the capture distance, nearest first
    // (ties by index), then each taken if neither particle is bonded yet
    const double capture = m.p.lamella_capture;
    CellList grid;
    grid.build(s.xw, capture * T.contact_range);
    std::vector<std::tuple<double, int, int>> candidates;
    for (int i = 0; i < s.n_wall(); ++i) {
      const int ci = m.wall_cell[i];
      grid.for_each_within(s.xw[i], capture * T.contact_range, s.xw, [&](int j, const Vec3&, double r2) {
        const int cj = m.wall_cell[j];
        const double reach = capture * 0.5 * (T.contact_distance[ci] + T.contact_distance[cj]);
        if (j > i && cj != ci && r2 < reach * reach) candidates.emplace_back(std::sqrt(r2), i, j);
      });
    }
    std::sort(candidates.begin(), candidates.end());
    std::vector<char> bonded(static_cast<std::size_t>(s.n_wall()), 0);
    for (const auto& [r, i, j] : candidates) {
      if (bonded[i] || bonded[j]) continue;
      bonded[i] = bonded[j] = 1;
      const double area = 0.5 * (m.cells[m.wall_cell[i]].site_area + m.cells[m.wall_cell[j]].site_area);
      T.lamella.push_back({i, j});
      T.lamella_l0.push_back(r);
      T.lamella_k.push_back(m.p.lamella_modulus * area / m.p.lamella_thickness);
    }
  }
  // wall particle -> its bonds (at most one each, kept general)
  T.vertex_lamella_offset.assign(static_cast<std::size_t>(s.n_wall()) + 1, 0);
  for (const auto& b : T.lamella) ++T.vertex_lamella_offset[b[0] + 1], ++T.vertex_lamella_offset[b[1] + 1];
  for (int i = 0; i < s.n_wall(); ++i) T.vertex_lamella_offset[i + 1] += T.vertex_lamella_offset[i];
  T.vertex_lamella.resize(static_cast<std::size_t>(T.vertex_lamella_offset.back()));
  std::vector<int> fill(T.vertex_lamella_offset.begin(), T.vertex_lamella_offset.end() - 1);
  for (int b = 0; b < static_cast<int>(T.lamella.size()); ++b)
    for (int end : T.lamella[b]) T.vertex_lamella[fill[end]++] = b;
  s.lamella_broken_at.assign(T.lamella.size(), -1);
}

void initialise_tissue(const Params& p, Resolution res, Model& m, State& s, VoronoiTissue* voronoi) {
  if (p.tissue_geometry == TissueGeometry::voronoi) {
    VoronoiTissue t = voronoi_tissue(p, res);
    initialise(t.cells, res, m, s);
    if (voronoi) *voronoi = std::move(t);
  } else {
    initialise(tissue_cells(p, res), res, m, s);
  }
  add_tissue_forces(m, s);
}

namespace {

/// A state's cell D/D0 (projected mean diameter over the cell's fresh one), per cell.
std::vector<double> cell_diameter_ratios(const StateResult& fresh, const StateResult& st) {
  std::vector<double> d;
  for (std::size_t c = 0; c < st.metrics.cells.size() && c < fresh.metrics.cells.size(); ++c)
    d.push_back(st.metrics.cells[c].projected.mean.diameter / fresh.metrics.cells[c].projected.mean.diameter);
  return d;
}

double mean_pressure(const StateResult& st) {
  double sum = 0;
  for (const auto& c : st.metrics.cells) sum += c.fluid.mean_pressure;
  return st.metrics.cells.empty() ? NAN : sum / static_cast<double>(st.metrics.cells.size());
}

int leaked(const StateResult& st) {
  int n = 0;
  for (const auto& c : st.metrics.cells) n += c.leaked_fluid;
  return n;
}

}  // namespace

Spread spread_of(const std::vector<double>& v) {
  Spread s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / (n - 1.0)) : 0.0;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  return s;
}

Spread cell_diameter_spread(const StateResult& fresh, const StateResult& st) {
  return spread_of(cell_diameter_ratios(fresh, st));
}

std::string geometry_description(const Params& p) {
  if (p.tissue_geometry == TissueGeometry::spheres) return fmt::format("spheres on a {} lattice", option_name(p.tissue_lattice));
  if (p.tissue_seeds == TissueSeeds::jittered_lattice)
    return fmt::format("Voronoi cells of porosity {:g} at set-up", p.tissue_porosity);
  return p.tissue_radius_cv == 0.0
             ? fmt::format("Voronoi cells of a random sphere packing, porosity {:g} at set-up", p.tissue_porosity)
             : fmt::format("Laguerre cells of a random sphere packing of radius cv {:g}, porosity {:g} at set-up",
                           p.tissue_radius_cv, p.tissue_porosity);
}

std::string tissue_csv(const SeriesResult& r, const Params& p) {
  std::string out = fmt::format(
      "# celldry {} tissue moisture series, cell {}, {}x{}x{} cells ({}); ratios normalised by the "
      "fresh state (X/X0 = 1); tissue_mce is the tissue's consistency error over its cut planes (docs/model.md 14); cells_volume_ratio is the sum of the cells' wall volumes, envelope_volume_ratio the "
      "convex hull of every wall particle, porosity = 1 - cells volume / envelope volume; cell_diameter_ratio_* the "
      "spread over the cells of each cell's projected D/D0; the net force on a cell is the sum of the forces from "
      "other cells on it, over the load P_T0 pi R0^2 = {:.4g} N\n",
      version_string(), p.cell_name, p.tissue_cells_x, p.tissue_cells_y, p.tissue_cells_z, geometry_description(p),
      net_force_load(p));
  out += provenance_comment(p);
  out += "x_over_x0,steady,stop_reason,cells_volume_ratio,envelope_volume_ratio,porosity,cell_diameter_ratio_mean,"
         "cell_diameter_ratio_sd,cell_diameter_ratio_min,cell_diameter_ratio_max,lamella_bonds,lamella_broken,"
         "contact_pairs,tissue_mce,tissue_mce_largest_plane,largest_net_force_over_load,largest_net_force_n,total_force_n,total_torque_n_m,"
         "interpenetrating_wall_particles,leaked_fluid_particles,mean_pressure_kpa,cells_volume_um3,envelope_volume_um3,"
         "steps,simulated_time_s,wall_time_s\n";
  const TissueMeasurements& f = r.fresh.metrics.tissue;
  for (const auto& st : r.states) {
    const TissueMeasurements& t = st.metrics.tissue;
    const bool have = st.ok() && r.fresh.ok();
    auto num = [&](double v, int digits = 6) { return have ? fmt::format("{:.{}f}", v, digits) : std::string("nan"); };
    auto sci = [&](double v) { return have ? fmt::format("{:.4e}", v) : std::string("nan"); };
    const Spread d = cell_diameter_spread(r.fresh, st);
    out += fmt::format("{:g},{},{},{},{},{},{},{},{},{},", st.x_over_x0, st.ok() ? "true" : "false", st.outcome.stop_reason,
                       num(t.cells_volume / f.cells_volume), num(t.envelope_volume / f.envelope_volume), num(t.porosity()),
                       num(d.mean), num(d.sd), num(d.min), num(d.max));
    out += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{},{},{},", t.lamella_bonds, t.lamella_broken, t.contact_pairs,
                       num(t.consistency.error), num(t.consistency.largest_error), sci(t.largest_net_force / net_force_load(p)), sci(t.largest_net_force), sci(norm(t.total_force)),
                       sci(norm(t.total_torque)), t.interpenetrating, leaked(st), num(mean_pressure(st) / 1e3, 3),
                       num(t.cells_volume * 1e18, 1), num(t.envelope_volume * 1e18, 1));
    out += fmt::format("{},{:.6e},{:.2f}\n", st.outcome.steps, st.outcome.simulated_time, st.outcome.wall_time);
  }
  return out;
}

std::string tissue_cells_csv(const SeriesResult& r, const Model& m, const Params& p) {
  std::string out = fmt::format(
      "# celldry {} tissue moisture series, cell {}: one row per cell and state; ratios normalised by the cell's "
      "fresh state; centre is the mean wall particle position; net force is the sum of the forces from other cells "
      "on the cell; mce is the single-cell consistency error, which does not hold for a cell pressed or pulled by "
      "its neighbours\n",
      version_string(), p.cell_name);
  out += provenance_comment(p);
  out += "x_over_x0,cell,steady,centre_x_um,centre_y_um,centre_z_um,diameter_ratio,volume_ratio,diameter_um,volume_um3,"
         "mean_pressure_kpa,net_force_x_n,net_force_y_n,net_force_z_n,net_force_over_load,mce,leaked_fluid_particles,"
         "shear_modulus_mpa,wall_thickness_um,contraction_a,contraction_b,permeability_m_per_pa_s\n";
  for (const auto& st : r.states) {
    const bool have = st.ok() && r.fresh.ok();
    auto num = [&](double v, int digits = 6) { return have ? fmt::format("{:.{}f}", v, digits) : std::string("nan"); };
    auto sci = [&](double v) { return have ? fmt::format("{:.4e}", v) : std::string("nan"); };
    for (std::size_t c = 0; c < st.metrics.cells.size(); ++c) {
      const CellMeasurements& cm = st.metrics.cells[c];
      const CellMeasurements& fm = r.fresh.metrics.cells[c];
      const Vec3 F = c < st.metrics.tissue.net_force.size() ? st.metrics.tissue.net_force[c] : Vec3{};
      const Params& cp = m.cells[c].p;
      out += fmt::format("{:g},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g}\n", st.x_over_x0, c,
                         have ? "true" : "false",
                         num(cm.wall.centroid.x * 1e6, 4), num(cm.wall.centroid.y * 1e6, 4), num(cm.wall.centroid.z * 1e6, 4),
                         num(cm.projected.mean.diameter / fm.projected.mean.diameter), num(cm.wall.volume / fm.wall.volume),
                         num(cm.projected.mean.diameter * 1e6, 4), num(cm.wall.volume * 1e18, 1),
                         num(cm.fluid.mean_pressure / 1e3, 3), sci(F.x), sci(F.y), sci(F.z), sci(norm(F) / net_force_load(p)),
                         num(cm.consistency.mce), cm.leaked_fluid, cp.shear_modulus / 1e6, cp.wall_thickness * 1e6,
                         cp.contraction_a, cp.contraction_b, cp.permeability);
    }
  }
  return out;
}

namespace {

nlohmann::json tissue_json(const Model& m, const Params& p, const SeriesResult& r, const VoronoiTissue& voronoi) {
  nlohmann::json j;
  j["cell"] = p.cell_name;
  j["celldry_version"] = version_string();
  j["seed"] = p.seed;
  j["resolution"] = to_string(m.resolution);
  j["parameters"] = params_to_json(p);
  j["cells"] = m.n_cells();
  j["fluid_particles"] = r.n_fluid;
  j["wall_particles"] = r.n_wall;
  j["contact_distance_m"] = m.tissue.contact_distance.empty() ? 0.0 : m.tissue.contact_distance.front();
  j["contact_stiffness_n_per_m"] = m.tissue.contact_stiffness.empty() ? 0.0 : m.tissue.contact_stiffness.front();
  j["lamella_bonds"] = m.tissue.lamella.size();
  if (p.tissue_geometry == TissueGeometry::voronoi) {
    std::vector<double> radius;
    for (double v : voronoi.volume) radius.push_back(std::cbrt(3.0 * v / (4.0 * std::numbers::pi)));
    j["voronoi"] = {{"lattice_spacing_m", voronoi.lattice_spacing},
                    {"box_m", {{voronoi.lo.x, voronoi.lo.y, voronoi.lo.z}, {voronoi.hi.x, voronoi.hi.y, voronoi.hi.z}}},
                    {"porosity", voronoi.porosity},
                    {"porosity_of_the_gaps_alone", voronoi.gap_porosity},
                    {"rounding_softness_m", voronoi.softness},
                    {"cell_volume_m3", voronoi.volume},
                    {"cell_volume_equivalent_radius_m", radius},
                    {"mesh_shortest_edge_over_mean", voronoi.worst.shortest},
                    {"mesh_longest_edge_over_mean", voronoi.worst.longest},
                    {"mesh_smallest_angle_deg", voronoi.worst.smallest_angle_deg},
                    {"mesh_negative_cotangent_weights", voronoi.worst.negative_cotangent}};
  }
  j["lamella_stiffness_n_per_m"] = m.tissue.lamella_k.empty() ? 0.0 : m.tissue.lamella_k.front();
  j["net_force_load_n"] = net_force_load(p);
  j["wall_time_s"] = r.wall_time;
  nlohmann::json states = nlohmann::json::array();
  for (const auto& st : r.states) {
    const TissueMeasurements& t = st.metrics.tissue;
    nlohmann::json e = outcome_json(st.outcome);
    e["x_over_x0"] = st.x_over_x0;
    e["simulated_time_s"] = st.outcome.simulated_time;
    e["cells_volume_m3"] = t.cells_volume;
    e["envelope_volume_m3"] = t.envelope_volume;
    e["porosity"] = t.porosity();
    e["lamella_broken"] = t.lamella_broken;
    e["contact_pairs"] = t.contact_pairs;
    e["largest_net_force_n"] = t.largest_net_force;
    e["total_force_n"] = {t.total_force.x, t.total_force.y, t.total_force.z};
    e["total_torque_n_m"] = {t.total_torque.x, t.total_torque.y, t.total_torque.z};
    e["interpenetrating_wall_particles"] = t.interpenetrating;
    e["tissue_mce"] = t.consistency.error;
    e["tissue_mce_largest_plane"] = t.consistency.largest_error;
    e["tissue_mce_planes"] = t.consistency.planes;
    nlohmann::json cells = nlohmann::json::array();
    for (std::size_t c = 0; c < st.metrics.cells.size(); ++c) {
      nlohmann::json cj = measurements_json(st.metrics.cells[c]);
      const Vec3 F = c < t.net_force.size() ? t.net_force[c] : Vec3{};
      cj["net_force_n"] = {F.x, F.y, F.z};
      cells.push_back(cj);
    }
    e["cells"] = cells;
    if (!st.outcome.health.ok) e["failure"] = failure_json(st.outcome.health);
    states.push_back(e);
  }
  j["states"] = states;
  // every cell's own parameters where they differ from the tissue's (tissue.*_cv)
  nlohmann::json cells = nlohmann::json::array();
  for (const CellModel& c : m.cells) {
    nlohmann::json own = nlohmann::json::object();
    const nlohmann::json all = params_to_json(c.p), base = params_to_json(p);
    for (const auto& [key, value] : all.items())
      if (base[key] != value) own[key] = value;
    cells.push_back({{"centre_m", {c.centre.x, c.centre.y, c.centre.z}}, {"parameters", own}});
  }
  j["cell_set_up"] = cells;
  return j;
}

}  // namespace

std::string voronoi_summary(const VoronoiTissue& t, const Model& m) {
  std::vector<double> radius, nw, nf;
  for (double v : t.volume) radius.push_back(std::cbrt(3.0 * v / (4.0 * std::numbers::pi)) * 1e6);
  for (const CellModel& c : m.cells) nw.push_back(c.n_wall()), nf.push_back(c.n_fluid());
  const Spread r = spread_of(radius), w = spread_of(nw), f = spread_of(nf);
  std::string seeds;
  if (!t.packing.centre.empty()) {
    std::vector<double> packed;
    for (double v : t.packing.radius) packed.push_back(v * 1e6);
    const Spread q = spread_of(packed);
    seeds = fmt::format("; seeds a random packing of spheres filling {:.3f} of the box, radius {:.4g} um (cv {:.3f}), "
                        "the cells' volume-equivalent radius cv {:.3f}",
                        t.packing.fraction, q.mean, q.mean > 0 ? q.sd / q.mean : 0.0, r.mean > 0 ? r.sd / r.mean : 0.0);
  }
  return fmt::format(
      "Voronoi cells: lattice spacing {:.4g} um, porosity {:.4f} (the gaps alone {:.4f}), rounding softness {:.4g} "
      "um; volume-equivalent radius {:.4g} um (sd {:.3g}, {:.4g} to {:.4g}); {:.0f} to {:.0f} wall and {:.0f} to {:.0f} "
      "fluid particles a cell; mesh edges {:.2f} to {:.2f} of the mean, smallest angle {:.1f} deg, {} negative "
      "cotangent weights{}",
      t.lattice_spacing * 1e6, t.porosity, t.gap_porosity, t.softness * 1e6, r.mean, r.sd, r.min, r.max, w.min, w.max,
      f.min, f.max, t.worst.shortest, t.worst.longest, t.worst.smallest_angle_deg, t.worst.negative_cotangent, seeds);
}

TissueResult write_tissue(const Params& p, Resolution res, const std::vector<double>& xs, const SeriesOutput& out) {
  Model model;
  State init;
  VoronoiTissue voronoi;
  initialise_tissue(p, res, model, init, &voronoi);
  if (out.log) {
    out.log(fmt::format("tissue of {} {} cells ({}x{}x{}, {}): {} middle-lamella bonds, contact distance {:.3g} um",
                        model.n_cells(), p.cell_name, p.tissue_cells_x, p.tissue_cells_y, p.tissue_cells_z,
                        geometry_description(p),
                        model.tissue.lamella.size(),
                        model.tissue.contact_distance.empty() ? 0.0 : model.tissue.contact_distance.front() * 1e6));
    if (p.tissue_geometry == TissueGeometry::voronoi)
      out.log(voronoi_summary(voronoi, model));
  }
  SeriesOutput so = out;
  const LogFn log = out.log;
  so.hooks.after_state = [log, then = out.hooks.after_state](const Simulation& sim, const StateResult& st) {
    if (then) then(sim, st);
    const TissueMeasurements& t = st.metrics.tissue;
    if (log && t.present)
      log(fmt::format("X/X0 = {:g}: {} of {} middle-lamella bonds broken, {} contact pairs, porosity {:.4f}",
                      st.x_over_x0, t.lamella_broken, t.lamella_bonds, t.contact_pairs, t.porosity()));
  };
  const auto state_dir = [&](double x) { return (fs::path(out.dir) / state_dir_name(x)).string(); };
  TissueResult tr;
  tr.series = run_series_with_files(model, init, xs, so, StateFolders{state_dir, {}});
  tr.n_cells = model.n_cells();
  // the tissue's own parameters (each cell's varied ones are in cells.csv and tissue.json)
  write_file_atomic((fs::path(out.dir) / "tissue.csv").string(), tissue_csv(tr.series, p));
  write_file_atomic((fs::path(out.dir) / "cells.csv").string(), tissue_cells_csv(tr.series, model, p));
  write_file_atomic((fs::path(out.dir) / "tissue.json").string(), tissue_json(model, p, tr.series, voronoi).dump(2) + "\n");
  return tr;
}

}  // namespace celldry
