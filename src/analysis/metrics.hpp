// Measurements of a state (MODEL section 7). Reads the state; never changes it.
#pragma once
#include <array>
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

/// Outline of points projected orthographically along `axis` (0, 1, 2): their 2-D convex hull.
Outline projected_outline(const std::vector<Vec3>& points, int axis);

/// Metrics averaged over the three orthogonal views (x, y, z), with the spread (max - min) of D.
struct ProjectedMetrics {
  Outline mean;
  std::array<Outline, 3> views;
  double diameter_spread = 0;
};
ProjectedMetrics projected_metrics(const std::vector<Vec3>& points);

struct WallGeometry {
  Vec3 centroid;         // mean wall particle position [m]
  double mean_radius = 0;  // mean distance of wall particles from the centroid [m]
  double volume = 0;     // enclosed volume (divergence theorem over the triangles) [m^3]
  double area = 0;       // wall surface area [m^2]
};
WallGeometry wall_geometry(const Model& m, const State& s);

struct FluidSummary {
  double mean_pressure = 0;  // [Pa]
  double volume = 0;         // sum m/rho [m^3]
  double radius = 0;         // volume-equivalent radius [m]
  double rms_speed = 0;      // rms fluid speed relative to the cell's centre-of-mass velocity [m/s]
  double kinetic_energy = 0;  // fluid + wall [J]
  double total_mass = 0;     // [kg]
  double min_density = 0, max_density = 0;
};
FluidSummary fluid_summary(const Model& m, const State& s);

struct Consistency {
  double model_hoop = 0;        // mean over planes of the bond force across the plane [N]
  double theory_hoop = 0;       // P pi R^2 [N]
  double radius = 0;            // R used [m]
  double pressure = 0;          // P used [Pa]
  double mce = 0;               // (model - theory) / theory [-]
  double mce_wall_radius = 0;   // the same with R = volume-equivalent wall radius, for reference
};
/// Model consistency error; bond forces are stiff + contraction tension + damping.
Consistency model_consistency(const Model& m, const State& s);

/// Directions spread over a hemisphere (Fibonacci), the first three the coordinate axes.
std::vector<Vec3> plane_normals(int n);

}  // namespace celldry
