#include "run/tissue_metrics.hpp"

#include <algorithm>
#include <numbers>

#include "analysis/metrics.hpp"
#include "geometry/initial.hpp"

namespace celldry {

double net_force_load(const Params& p) { return p.turgor * std::numbers::pi * p.radius * p.radius; }

std::vector<Vec3> net_forces_on_cells(const Model& m, const std::vector<Vec3>& ftissue) {
  std::vector<Vec3> net(static_cast<std::size_t>(m.n_cells()), Vec3{});
  if (ftissue.size() == m.wall_cell.size())
    for (std::size_t i = 0; i < ftissue.size(); ++i) net[m.wall_cell[i]] += ftissue[i];
  return net;
}

TissueMeasurements tissue_measurements(const Model& m, const State& s, const Workspace& w) {
  TissueMeasurements t;
  if (!m.tissue.active()) return t;
  t.present = true;
  for (int c = 0; c < m.n_cells(); ++c) t.cells_volume += wall_geometry(m, s, c).volume;
  // the envelope: the convex hull's volume by the divergence theorem over its outward triangles
  for (const auto& tri : convex_hull_triangles(s.xw))
    t.envelope_volume += dot(s.xw[tri[0]], cross(s.xw[tri[1]], s.xw[tri[2]])) / 6.0;
  const TissueModel& T = m.tissue;
  t.lamella_bonds = static_cast<int>(T.lamella.size());
  t.lamella_broken = static_cast<int>(std::count_if(s.lamella_broken_at.begin(), s.lamella_broken_at.end(),
                                                    [](std::int64_t at) { return at >= 0; }));
  const auto& L = w.lists;
  if (T.contact && !L.ss_offset.empty())
    for (int k = 0; k + 1 < static_cast<int>(L.ss_offset.size()); ++k)
      for (int e = L.ss_offset[k]; e < L.ss_offset[k + 1]; ++e) {
        const int j = L.ss[e];
        const double d = 0.5 * (T.contact_distance[T.site_cell[k]] + T.contact_distance[T.site_cell[j]]);
        if (j > k && norm(w.sites[k] - w.sites[j]) < d) ++t.contact_pairs;
      }
  t.net_force = net_forces_on_cells(m, w.ftissue);
  if (w.ftissue.size() == s.xw.size())
    for (int i = 0; i < s.n_wall(); ++i) {
      t.total_force += w.ftissue[i];
      t.total_torque += cross(s.xw[i], w.ftissue[i]);
    }
  for (const Vec3& f : t.net_force) t.largest_net_force = std::max(t.largest_net_force, norm(f));
  t.interpenetrating = static_cast<int>(wall_inside_other_cells(m, s).size());
  t.consistency = tissue_consistency(m, s, w.ftissue);
  return t;
}

}  // namespace celldry
