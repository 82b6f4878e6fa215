// The model consistency error (docs/model.md, "Model consistency error"): at a steady state the
// wall's tension across a plane through the cell's centre balances the turgor on the plane's
// cross-section (Young-Laplace). The wall's side is the force its terms' evaluators give across
// the cut, the very forces the kernels apply.
#pragma once
#include <vector>

#include "analysis/metrics.hpp"
#include "core/vec3.hpp"
#include "state/model.hpp"

namespace celldry {

struct Consistency {
  double model_hoop = 0;        // mean over planes of the wall's force across the plane [N]
  double theory_hoop = 0;       // P pi R^2 [N]
  double radius = 0;            // R used [m]
  double pressure = 0;          // P used [Pa]
  double mce = 0;               // (model - theory) / theory [-]
  double mce_wall_radius = 0;   // the same with R = volume-equivalent wall radius, for reference
};

/// The consistency error of one cell: the bond forces (stiff, contraction, dashpot) and, with
/// analysis.mce_include_bending, the bending forces of the hinges straddling each plane.
Consistency model_consistency(const Model& m, const State& s, int cell);

/// How far the fluid's own density agrees with its particle positions, in the bulk of one cell:
/// the fluid particles within half the wall's mean radius of its centroid (`wall`, the cell's
/// wall_geometry), where the kernel's support lies wholly inside the fluid. There the density the
/// model carries (the continuity density, or the summed one) and the kernel summation
/// sum_j m_j W(r_ij, h) over the cell's fluid particles (h the cell's smoothing length now) should
/// agree.
///
/// And the fluid's side of the consistency error: at a steady state the fluid above a plane
/// through the wall's centroid is held by the wall's push on it, which must balance the fluid's
/// pressure over the cut, p pi R_f^2 (R_f the fluid's volume-equivalent radius, p the bulk's mean
/// pressure as the SPH force uses it: P - P_T under coupling.turgor_load = wall_traction, P in the
/// literal reading). The push is the wall-fluid force of every wall site on the fluid particles
/// above the plane, and under coupling.pressure_boundary = mirror the force of their images,
/// along the plane's normal, averaged over analysis.mce_planes planes.
struct FluidConsistency {
  int bulk_particles = 0;
  double bulk_density = 0;            // mean density the model carries, of the bulk particles [kg/m^3]
  double bulk_summation_density = 0;  // mean kernel-summation density of the same particles [kg/m^3]
  double bulk_pressure = 0;           // mean pressure of the bulk particles as the SPH force uses it [Pa]
  double wall_push = 0;               // the wall's push on the fluid above the plane [N]
  double pressure_push = 0;           // bulk_pressure pi R_f^2 [N]
  /// wall_push / pressure_push - 1; NaN where the fluid carries no pressure to pass (|p| below
  /// 1e-3 of the turgor, as under the wall traction with P pinned to P_T)
  double fluid_side_mce = 0;
};
FluidConsistency fluid_consistency(const Model& m, const State& s, int cell, const WallGeometry& wall);

/// The normal force the wall of one cell transmits across the plane through `point` with unit
/// normal `nrm`: minus the normal component of its bond forces (stiff, contraction, dashpot) and,
/// with analysis.mce_include_bending, of its hinges' forces on its particles above the plane from
/// the elements that straddle it [N]. Positive when the wall is in tension across the plane.
double wall_force_across(const Model& m, const State& s, int cell, const Vec3& point, const Vec3& nrm);

/// The area of the cross-section the plane through `point` with unit normal `nrm` cuts from one
/// cell's wall: the normal component of the area vector of the wall's part above the plane, each
/// triangle clipped to it [m^2]. 0 when the plane misses the cell.
double cut_area(const Model& m, const State& s, int cell, const Vec3& point, const Vec3& nrm);

/// The consistency error of a tissue (docs/model.md 14): for cut planes through the tissue (three
/// per cell, through its wall's centroid along the axes), the pressure of every cut cell on its
/// cross-section, sum_c P_c A_c, against the internal forces crossing the plane: every cut
/// cell's wall (wall_force_across) and the forces between cells (contact and middle lamella,
/// `ftissue` per wall particle) on the wall particles above the plane. At a steady state they
/// balance; error = sum over planes of the forces / sum of the pressures' - 1, and the largest
/// |error| of a single plane.
struct TissueConsistency {
  int planes = 0;
  double model = 0, theory = 0;  // summed over the planes [N]
  double error = 0, largest_error = 0;
};
TissueConsistency tissue_consistency(const Model& m, const State& s, const std::vector<Vec3>& ftissue);

/// Directions spread over a hemisphere (Fibonacci), the first three the coordinate axes.
std::vector<Vec3> plane_normals(int n);

}  // namespace celldry
