// The wall's mirror boundary for the SPH pressure force (coupling.pressure_boundary = mirror;
// docs/model.md 4.8): the fluid particles near the wall feel the pressure of the mirror images of
// their neighbours across the wall, as the summed density already counts their masses
// (physics/summation_density.hpp), and the wall takes the reactions.
//
// Without it a fluid particle near the wall has a kernel that is half empty. The symmetric SPH
// pressure force then does not pass the pressure P to the wall as P times its area: the force
// across any plane through the fluid falls short within ~2h of the wall, so the wall carries less
// than P pi R^2 across a plane through the cell's centre (docs/model-choices.md, "How the turgor
// reaches the wall"). The images complete each kernel, as the dummy particles of Adami, Hu & Adams
// (J. Comput. Phys. 2012, 231, 7057) do, but placed by reflection (Libersky et al. 1993;
// Colagrossi & Landrini 2003) so that they need no particles of their own: the image x_j' of
// neighbour j across i's wall plane carries j's mass, density and pressure.
//
// Where the reaction goes: the image of j stands for the fluid beyond the wall next to j, so the
// reaction of i's force from it acts on the wall next to j (next to i when j has no wall particle
// within 2h), shared among the wall particles within 2h of j by the kernel weights j's mirror was
// taken with. Then the wall near j carries the pressure the fluid near j would pass across it
// (docs/model.md 4.8). Only the pressure acts through the images (a free-slip wall: no
// viscosity between a particle and an image).
#pragma once
#include "core/vec3.hpp"
#include "physics/sph_kernel.hpp"

namespace celldry::law {

struct MirrorPressure {
  /// The pressure force on particle i (mass mi, P_i/rho_i^2 = ai) from the image x_j' of particle
  /// j (mass mj, P_j/rho_j^2 = aj): -mi mj (ai + aj) grad_i W(|x_i - x_j'|), the symmetric SPH
  /// pressure force of the pair; zero beyond 2h and for an image on i itself.
  static Vec3 force(double mi, double mj, double ai, double aj, const Vec3& xi, const Vec3& xj_image,
                    const CubicSplineAt& K) {
    const Vec3 d = xi - xj_image;
    const double r = norm(d);
    if (!(r > 0.0) || r >= 2.0 * K.h) return Vec3{};
    return d * (-mi * mj * (ai + aj) * K.dW(r) / r);
  }
  static Vec3 force(double mi, double mj, double ai, double aj, const Vec3& xi, const Vec3& xj_image, double h) {
    return force(mi, mj, ai, aj, xi, xj_image, CubicSplineAt::of(h));
  }
};

}  // namespace celldry::law
