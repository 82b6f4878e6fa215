// The parameter structs of every physical term of one cell, built once from its model: what the
// force kernels, the reference implementation and the consistency measure evaluate.
#pragma once
#include "physics/bending.hpp"
#include "physics/contraction.hpp"
#include "physics/dashpot.hpp"
#include "physics/mass_transfer.hpp"
#include "physics/sph_fluid.hpp"
#include "physics/wall_fluid.hpp"
#include "state/model.hpp"

namespace celldry {

struct CellTerms {
  law::TaitEos eos{};
  double viscosity = 0;  // mu [Pa s]
  law::WallFluidLJ wall_fluid{};
  law::Dashpot dashpot{};
  law::Bending bending{};
  law::DryingLaw drying{};
  law::MassTransfer transfer{};
  bool mass_transfer = true;  // fluid.mass_transfer

  static CellTerms of(const CellModel& c) {
    CellTerms t;
    t.eos = law::TaitEos::from(c.p);
    t.viscosity = c.p.viscosity;
    t.wall_fluid = {c.r0, c.rcut, c.f0_rep, c.f0_att};
    t.dashpot = law::Dashpot::from(c.p);
    t.bending = law::Bending::from(c.p);
    t.drying = law::DryingLaw::from(c.p);
    t.transfer = law::MassTransfer::from(c.p);
    t.mass_transfer = c.p.mass_transfer;
    return t;
  }
};

/// A cell's wall-fluid law now: the model's, or under coupling.gap_follows_smoothing scaled by
/// h / h0 (= D/D0 when fluid.smoothing_follows_diameter), as the fluid's spacing is.
inline law::WallFluidLJ wall_fluid_now(const CellModel& c, double h) {
  const law::WallFluidLJ base{c.r0, c.rcut, c.f0_rep, c.f0_att};
  return c.p.gap_follows_smoothing ? base.scaled(h / c.h0) : base;
}

/// The terms of every cell of a model, in cell order.
inline std::vector<CellTerms> terms_of(const Model& m) {
  std::vector<CellTerms> t;
  for (const auto& c : m.cells) t.push_back(CellTerms::of(c));
  return t;
}

}  // namespace celldry
