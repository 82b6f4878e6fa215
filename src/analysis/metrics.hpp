// Measurements of a state (docs/model.md, section 10). Reads the state; never changes it.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "state/model.hpp"
#include "state/state.hpp"

namespace celldry {

struct Outline {
  double area = 0;       // projected area A [m^2]
  double perimeter = 0;  // outline perimeter P [m]
  double diameter = 0;   // D = sqrt(4A/pi) [m]
  double roundness = 0;  // 4 pi A / P^2 [-]
};

/// How the projected outline is measured (docs/model.md, section 10: the cell as a microscope sees it).
struct OutlineOptions {
  /// "raster": the projected wall triangles are rasterised at `pixel` with `supersample`^2
  /// sub-samples per pixel; the area is the covered fraction, the perimeter the length of the 0.5
  /// iso-contour of the coverage image (marching squares with linear interpolation). Works for
  /// non-convex outlines and does not grow with particle noise.
  /// "convex_hull": the 2-D convex hull of the projected wall particles.
  OutlineMethod method = OutlineMethod::raster;
  double pixel = 0;     // pixel size [m]; required for "raster"
  int supersample = 4;  // sub-samples per pixel along each axis
};

/// Outline of the closed triangulated surface (x, triangles) projected orthographically along the
/// coordinate axis `axis` (0, 1, 2).
Outline projected_outline(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles, int axis,
                          const OutlineOptions& opt);

/// Metrics of the three orthogonal views (along x, y and z), their mean and their spread
/// (max - min over the views) for each quantity.
struct ProjectedMetrics {
  Outline mean;
  Outline spread;
  std::array<Outline, 3> views;
};
ProjectedMetrics projected_metrics(const std::vector<Vec3>& x, const std::vector<std::array<int, 3>>& triangles,
                                   const OutlineOptions& opt);
/// The options the parameters ask for (analysis.outline, analysis.pixels_per_radius, ...).
OutlineOptions outline_options(const Params& p);

/// One cell's wall as a closed surface of its own: its wall particles' positions and its
/// triangles numbered within them (for projected_metrics).
struct CellSurface {
  std::vector<Vec3> x;
  std::vector<std::array<int, 3>> triangles;
};
CellSurface cell_surface(const Model& m, const State& s, int cell);

struct WallGeometry {
  Vec3 centroid;         // mean wall particle position [m]
  double mean_radius = 0;  // mean distance of wall particles from the centroid [m]
  double volume = 0;     // enclosed volume (divergence theorem over the triangles) [m^3]
  double area = 0;       // wall surface area [m^2]
};
/// The wall geometry of one cell.
WallGeometry wall_geometry(const Model& m, const State& s, int cell);

struct FluidSummary {
  double mean_pressure = 0;  // [Pa]
  double volume = 0;         // sum m/rho [m^3]
  double radius = 0;         // volume-equivalent radius [m]
  double rms_speed = 0;      // rms fluid speed relative to the cell's centre-of-mass velocity [m/s]
  double kinetic_energy = 0;  // fluid + wall [J]
  double total_mass = 0;     // [kg]
  double min_density = 0, max_density = 0;
};
/// The fluid of one cell; `pressure` holds every fluid particle's absolute pressure [Pa]
/// (physics/pressure.hpp).
FluidSummary fluid_summary(const Model& m, const State& s, int cell, const std::vector<double>& pressure);

/// The generalised winding number of `cell`'s wall about the point p: 1 inside, 0 outside. The
/// sum of its triangles' solid angles: one arctangent per triangle, the reference for the counted
/// winding number (geometry/inside.hpp) that wall_inside_other_cells uses.
double winding_number(const Vec3& p, const Model& m, const State& s, int cell);
/// The wall particles that lie inside another cell's wall (a tissue's interpenetration), in
/// increasing order: those about which another cell's wall winds at least once, counted along a
/// ray (SurfaceWinding).
std::vector<int> wall_inside_other_cells(const Model& m, const State& s);

/// The principal stretches of a triangle whose unstressed edge lengths are l01 = |x1 - x0|, l02
/// and l12, now with corners x0, x1, x2: the square roots of the eigenvalues of C = F^T F, F the
/// in-plane deformation gradient from the unstressed triangle laid in a plane to the current one
/// in its own plane [-]. A smallest stretch below 1 is a compression of the wall in that direction.
struct PrincipalStretches {
  double largest = 1, smallest = 1;
};
PrincipalStretches principal_stretches(double l01, double l02, double l12, const Vec3& x0, const Vec3& x1, const Vec3& x2);
/// principal_stretches(...).largest.
double largest_principal_stretch(double l01, double l02, double l12, const Vec3& x0, const Vec3& x1, const Vec3& x2);

}  // namespace celldry
