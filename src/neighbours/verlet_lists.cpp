#include "neighbours/verlet_lists.hpp"

#include <algorithm>
#include <span>

namespace celldry {
namespace {

/// Transpose of a CSR list: for each column c, the entries e (positions in idx) with idx[e] == c,
/// in increasing row order.
void transpose(int n_rows, const std::vector<int>& off, const std::vector<int>& idx, int n_cols,
               std::vector<int>& t_off, std::vector<int>& t_entry) {
  t_off.assign(static_cast<std::size_t>(n_cols) + 1, 0);
  for (int v : idx) ++t_off[v + 1];
  for (int c = 0; c < n_cols; ++c) t_off[c + 1] += t_off[c];
  t_entry.resize(idx.size());
  std::vector<int> fill(t_off.begin(), t_off.end() - 1);
  for (int r = 0; r < n_rows; ++r)
    for (int e = off[r]; e < off[r + 1]; ++e) t_entry[fill[idx[e]]++] = e;
}

/// The fluid-fluid pairs' slots (NeighbourLists::ff_group_offset, ff_slot_j), from the rows; the
/// transpose's entries become slots.
void slot_pairs(int nf, NeighbourLists& L) {
  const int G = L.lanes;
  const int ng = (nf + G - 1) / G;
  const auto row_length = [&](int i) { return L.ff_offset[i + 1] - L.ff_offset[i]; };
  L.ff_group_offset.assign(static_cast<std::size_t>(ng) + 1, 0);
  for (int g = 0; g < ng; ++g) {
    int longest = 0;
    for (int i = g * G; i < std::min(nf, (g + 1) * G); ++i) longest = std::max(longest, row_length(i));
    L.ff_group_offset[g + 1] = L.ff_group_offset[g] + G * longest;
  }
  L.ff_slot_j.resize(static_cast<std::size_t>(L.ff_group_offset[ng]));
  std::vector<int> slot_of_entry(L.ff.size());
  for (int g = 0; g < ng; ++g) {
    const int base = L.ff_group_offset[g], longest = (L.ff_group_offset[g + 1] - base) / G;
    for (int lane = 0; lane < G; ++lane) {
      const int i = g * G + lane;
      for (int k = 0; k < longest; ++k) {
        const int slot = base + k * G + lane;
        if (i < nf && k < row_length(i)) {
          L.ff_slot_j[slot] = L.ff[L.ff_offset[i] + k];
          slot_of_entry[L.ff_offset[i] + k] = slot;
        } else {
          L.ff_slot_j[slot] = std::min(i, nf - 1);  // padding
        }
      }
    }
  }
  for (int& e : L.ff_second_pair) e = slot_of_entry[e];
}

void flatten_rows(const std::vector<std::vector<int>>& r, std::vector<int>& off, std::vector<int>& idx) {
  off.assign(r.size() + 1, 0);
  for (std::size_t i = 0; i < r.size(); ++i) off[i + 1] = off[i] + static_cast<int>(r[i].size());
  idx.resize(static_cast<std::size_t>(off.back()));
  for (std::size_t i = 0; i < r.size(); ++i) std::copy(r[i].begin(), r[i].end(), idx.begin() + off[i]);
}

void nonempty_rows(const std::vector<int>& off, std::vector<int>& out) {
  out.clear();
  for (std::size_t r = 0; r + 1 < off.size(); ++r)
    if (off[r + 1] > off[r]) out.push_back(static_cast<int>(r));
}

}  // namespace

void build_lists(const std::vector<Vec3>& xf, const std::vector<Vec3>& xw, const std::vector<Vec3>& sites,
                 const std::vector<ListCell>& cells, double skin_over_h, int lanes, bool with_sites,
                 bool with_kernel_walls, NeighbourLists& L, double contact_range) {
  const int nf = static_cast<int>(xf.size());
  L.valid = true;
  ++L.builds;
  L.xf_ref = xf;
  L.xw_ref = xw;
  L.skin_over_h = skin_over_h;
  L.h_ref.clear();
  L.site_range_ref.clear();
  for (const auto& c : cells) L.h_ref.push_back(c.h), L.site_range_ref.push_back(c.site_range);
  L.lanes = lanes;
  std::vector<std::vector<int>> rows(static_cast<std::size_t>(nf));
  // fluid -> fluid, within each cell
  for (const auto& c : cells) {
    const double skin = skin_over_h * c.h;
    const double reach = 2.0 * c.h + skin;
    const std::span<const Vec3> own(xf.data() + c.fluid.begin, static_cast<std::size_t>(c.fluid.size()));
    L.fluid_cells.build(own, reach);
    const int first = c.fluid.begin, last = c.fluid.end;
#pragma omp parallel for schedule(static)
    for (int i = first; i < last; ++i) {
      rows[i].clear();
      L.fluid_cells.for_each_within(xf[i], reach, own, [&](int j, const Vec3&, double) {
        if (j + first > i) rows[i].push_back(j + first);
      });
    }
  }
  flatten_rows(rows, L.ff_offset, L.ff);
  transpose(nf, L.ff_offset, L.ff, nf, L.ff_second_offset, L.ff_second_pair);
  slot_pairs(nf, L);
  // fluid -> site, site -> fluid, within each cell, over the force's range only (the pairs left
  // out contribute exactly zero)
  // each cell's fluid particles against the cell's range (range_of) of `points` within reach_of
  // of it, appended to `rows` (system indices)
  const auto fluid_to_points = [&](const std::vector<Vec3>& points, auto&& range_of, auto&& reach_of) {
    for (const auto& c : cells) {
      const Range own_range = range_of(c);
      const double reach = reach_of(c);
      const std::span<const Vec3> own(points.data() + own_range.begin, static_cast<std::size_t>(own_range.size()));
      L.site_cells.build(own, reach);
      const int first = c.fluid.begin, last = c.fluid.end, point0 = own_range.begin;
#pragma omp parallel for schedule(static)
      for (int i = first; i < last; ++i)
        L.site_cells.for_each_within(xf[i], reach, own, [&](int k, const Vec3&, double) { rows[i].push_back(k + point0); });
    }
  };
  for (auto& r : rows) r.clear();
  if (with_sites)
    fluid_to_points(sites, [](const ListCell& c) { return c.sites; },
                    [&](const ListCell& c) { return c.site_range + skin_over_h * c.h; });
  flatten_rows(rows, L.fs_offset, L.fs);
  transpose(nf, L.fs_offset, L.fs, static_cast<int>(sites.size()), L.sf_offset, L.sf);
  nonempty_rows(L.fs_offset, L.fs_rows);
  nonempty_rows(L.sf_offset, L.sf_rows);
  // fluid -> wall particle, within each cell, over the kernel's support
  for (auto& r : rows) r.clear();
  L.kernel_walls = with_kernel_walls;
  if (with_kernel_walls)
    fluid_to_points(xw, [](const ListCell& c) { return c.wall; },
                    [&](const ListCell& c) { return 2.0 * c.h + skin_over_h * c.h; });
  flatten_rows(rows, L.fk_offset, L.fk);
  if (with_kernel_walls) {
    transpose(nf, L.fk_offset, L.fk, static_cast<int>(xw.size()), L.kf_offset, L.kf);
    L.fk_row.resize(L.fk.size());
    for (int i = 0; i < nf; ++i)
      for (int e = L.fk_offset[i]; e < L.fk_offset[i + 1]; ++e) L.fk_row[e] = i;
  } else {
    L.kf_offset.clear();
    L.kf.clear();
    L.fk_row.clear();
  }
  // site -> sites of the other cells, over the contact range
  L.ss_offset.clear();
  L.ss.clear();
  L.ss_rows.clear();
  L.contact_skin = 0;
  if (contact_range > 0 && cells.size() > 1) {
    double h_min = cells.front().h;
    for (const auto& c : cells) h_min = std::min(h_min, c.h);
    L.contact_skin = skin_over_h * h_min;
    const double reach = contact_range + L.contact_skin;
    const int ns = static_cast<int>(sites.size());
    std::vector<int> site_cell(static_cast<std::size_t>(ns), -1);
    for (std::size_t c = 0; c < cells.size(); ++c)
      for (int k = cells[c].sites.begin; k < cells[c].sites.end; ++k) site_cell[k] = static_cast<int>(c);
    L.contact_cells.build(sites, reach);
    std::vector<std::vector<int>> site_rows(static_cast<std::size_t>(ns));
#pragma omp parallel for schedule(static)
    for (int k = 0; k < ns; ++k) {
      L.contact_cells.for_each_within(sites[k], reach, sites, [&](int j, const Vec3&, double) {
        if (site_cell[j] != site_cell[k]) site_rows[k].push_back(j);
      });
      std::sort(site_rows[k].begin(), site_rows[k].end());
    }
    flatten_rows(site_rows, L.ss_offset, L.ss);
    nonempty_rows(L.ss_offset, L.ss_rows);
  }
}

bool lists_expired(const NeighbourLists& L, const std::vector<ListCell>& cells, double df, double dw) {
  for (std::size_t c = 0; c < cells.size(); ++c) {
    const double growth = 2.0 * std::max(0.0, cells[c].h - L.h_ref[c]);
    // the fluid-site pairs: the range may grow too (coupling.gap_follows_smoothing)
    const double site_growth = std::max(0.0, cells[c].site_range - L.site_range_ref[c]);
    double need = std::max(growth + 2.0 * df, site_growth + df + dw);
    if (L.kernel_walls) need = std::max(need, growth + df + dw);  // the fluid-wall pairs within 2h
    if (need >= L.skin_over_h * L.h_ref[c]) return true;
  }
  // the contact pairs: both sites may have moved towards each other (a midpoint site moves no
  // farther than its bond's ends)
  return L.contact_skin > 0 && 2.0 * dw >= L.contact_skin;
}

bool lists_comparable(const NeighbourLists& L, int n_fluid, int n_wall) {
  return L.valid && L.xf_ref.size() == static_cast<std::size_t>(n_fluid) &&
         L.xw_ref.size() == static_cast<std::size_t>(n_wall);
}

}  // namespace celldry
