// The model's named choices (wall.contraction_mode, steady.method, ...) as enums, each with the
// names a configuration file uses for it. An option is declared once here; config/params.def
// gives each option-valued key its default, and the reader, `--set`, `schema` and the echo take
// the allowed names from Option<E>::names.
#pragma once
#include <optional>
#include <string>
#include <string_view>

namespace celldry {

/// Names of an option's values, indexed by the enumerator (the file spelling).
template <class E>
struct Option;

#define CELLDRY_OPTION_NAMES(Enum, ...)                               \
  template <>                                                         \
  struct Option<Enum> {                                               \
    static constexpr std::string_view names[] = {__VA_ARGS__};        \
  }

/// Stiff-bond prefactor c in T = c (lambda - lambda^-5) (docs/model.md, "Stiff bond").
enum class BondCoefficient { cotangent, area_weighted, paper };
CELLDRY_OPTION_NAMES(BondCoefficient, "cotangent", "area_weighted", "paper");

/// L_n of the bending energy: edge length over its initial length, or the length in metres.
enum class BendingLength { relative, metric };
CELLDRY_OPTION_NAMES(BendingLength, "relative", "metric");

/// The contraction force acts only on bonds longer than their target, or both ways.
enum class ContractionMode { one_sided, two_sided };
CELLDRY_OPTION_NAMES(ContractionMode, "one_sided", "two_sided");

/// The dashpot acts on the full relative velocity of a bond's ends or on its axial part.
enum class DampingMode { full, axial };
CELLDRY_OPTION_NAMES(DampingMode, "full", "axial");

/// Virtual wall sites: one at every bond midpoint, or none.
enum class VirtualParticles { edge_midpoints, none };
CELLDRY_OPTION_NAMES(VirtualParticles, "edge_midpoints", "none");

/// How the turgor reaches the wall: a traction on the triangles, or through the fluid particles.
enum class TurgorLoad { wall_traction, fluid_particles };
CELLDRY_OPTION_NAMES(TurgorLoad, "wall_traction", "fluid_particles");

/// A dried state's initial fluid mass: the fresh steady masses, or scaled with the contraction.
enum class DriedFluidMass { fresh, scaled };
CELLDRY_OPTION_NAMES(DriedFluidMass, "fresh", "scaled");

/// How a dryness state X/X0 dries the cell: the paper's contraction law (the wall's bonds pulled
/// towards a target length, turgor and osmotic potential prescribed), or the loss of the water
/// itself (the fluid's mass set by X/X0, the turgor an output; docs/model.md 4.9).
enum class Drying { contraction, water_loss };
CELLDRY_OPTION_NAMES(Drying, "contraction", "water_loss");

/// The initial lattice of the fluid particles.
enum class LatticeKind { cubic, fcc };
CELLDRY_OPTION_NAMES(LatticeKind, "cubic", "fcc");

/// Arithmetic of the SPH fluid-fluid pair forces.
enum class SphPrecision { double_precision, single_precision };
CELLDRY_OPTION_NAMES(SphPrecision, "double", "single");

/// How the fluid density is obtained: integrated by the continuity equation, or summed over the
/// particle positions.
enum class DensityMethod { continuity, summation };
CELLDRY_OPTION_NAMES(DensityMethod, "continuity", "summation");

/// What the SPH pressure force sees at the wall: nothing (a half-empty kernel; the wall-fluid
/// repulsion alone holds the fluid), or the mirror images of the particles across the wall.
enum class PressureBoundary { none, mirror };
CELLDRY_OPTION_NAMES(PressureBoundary, "none", "mirror");

/// How a state reaches its steady state.
enum class SteadyMethod { relaxation, dynamic };
CELLDRY_OPTION_NAMES(SteadyMethod, "relaxation", "dynamic");

/// The radius R of the theoretical hoop force P pi R^2 of the consistency error.
enum class MceRadius { automatic, fluid_volume, wall, wall_minus_gap };
CELLDRY_OPTION_NAMES(MceRadius, "auto", "fluid_volume", "wall", "wall_minus_gap");

/// How the projected outline of a cell is measured.
enum class OutlineMethod { raster, convex_hull };
CELLDRY_OPTION_NAMES(OutlineMethod, "raster", "convex_hull");

/// How the cells of a tissue are shaped and placed (`celldry tissue`).
enum class TissueGeometry { spheres, voronoi };
CELLDRY_OPTION_NAMES(TissueGeometry, "spheres", "voronoi");

/// When a tissue's middle-lamella bonds form.
enum class LamellaFormed { set_up, fresh_state };
CELLDRY_OPTION_NAMES(LamellaFormed, "set_up", "fresh_state");

/// The lattice of a tissue's cell centres (tissue.geometry = spheres).
enum class TissueLattice { cubic, hexagonal };
CELLDRY_OPTION_NAMES(TissueLattice, "cubic", "hexagonal");

/// Where a Voronoi tissue's seeds lie.
enum class TissueSeeds { jittered_lattice, random_packing };
CELLDRY_OPTION_NAMES(TissueSeeds, "jittered_lattice", "random_packing");

/// How water leaves a cell between the compression test's plates.
enum class Drainage { undrained, drained, timed };
CELLDRY_OPTION_NAMES(Drainage, "undrained", "drained", "timed");

#undef CELLDRY_OPTION_NAMES

/// The file name of an option value.
template <class E>
constexpr std::string_view option_name(E value) {
  return Option<E>::names[static_cast<int>(value)];
}

/// The value a file name stands for, or nothing for a name the option does not have.
template <class E>
constexpr std::optional<E> parse_option(std::string_view name) {
  int i = 0;
  for (std::string_view n : Option<E>::names) {
    if (n == name) return static_cast<E>(i);
    ++i;
  }
  return std::nullopt;
}

}  // namespace celldry
