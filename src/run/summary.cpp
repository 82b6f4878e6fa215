#include "run/summary.hpp"

#include <fmt/format.h>

#include "core/error.hpp"

namespace celldry {

nlohmann::json measurements_json(const CellMeasurements& mm) {
  nlohmann::json j;
  j["mce"] = mm.consistency.mce;
  j["mce_with_wall_radius"] = mm.consistency.mce_wall_radius;
  j["model_hoop_force_n"] = mm.consistency.model_hoop;
  j["theory_hoop_force_n"] = mm.consistency.theory_hoop;
  j["mce_radius_m"] = mm.consistency.radius;
  j["mean_pressure_pa"] = mm.fluid.mean_pressure;
  j["fluid_volume_m3"] = mm.fluid.volume;
  j["fluid_mass_kg"] = mm.fluid.total_mass;
  j["fluid_density_min_kg_m3"] = mm.fluid.min_density;
  j["fluid_density_max_kg_m3"] = mm.fluid.max_density;
  j["rms_fluid_speed_m_per_s"] = mm.fluid.rms_speed;
  // the fluid's bookkeeping against its particle positions (docs/model.md, section 10)
  j["fluid_volume_share"] = mm.fluid_volume_share();
  j["bulk_fluid_particles"] = mm.fluid_consistency.bulk_particles;
  j["bulk_density_kg_m3"] = mm.fluid_consistency.bulk_density;
  j["bulk_summation_density_kg_m3"] = mm.fluid_consistency.bulk_summation_density;
  j["bulk_pressure_sph_pa"] = mm.fluid_consistency.bulk_pressure;
  j["fluid_wall_push_n"] = mm.fluid_consistency.wall_push;
  j["fluid_pressure_push_n"] = mm.fluid_consistency.pressure_push;
  j["fluid_side_mce"] = mm.fluid_consistency.fluid_side_mce;  // null where the fluid carries no pressure to pass
  j["radius_m"] = mm.wall.mean_radius;
  j["volume_m3"] = mm.wall.volume;
  j["wall_area_m2"] = mm.wall.area;
  j["projected_area_m2"] = mm.projected.mean.area;
  j["projected_perimeter_m"] = mm.projected.mean.perimeter;
  j["diameter_m"] = mm.projected.mean.diameter;
  j["roundness"] = mm.projected.mean.roundness;
  auto outline = [](const Outline& o) {
    return nlohmann::json{{"area_m2", o.area}, {"perimeter_m", o.perimeter}, {"diameter_m", o.diameter},
                          {"roundness", o.roundness}};
  };
  nlohmann::json views = nlohmann::json::object();
  const char* axis[3] = {"along_x", "along_y", "along_z"};
  for (int a = 0; a < 3; ++a) views[axis[a]] = outline(mm.projected.views[a]);
  j["projected"] = {{"mean", outline(mm.projected.mean)},
                    {"spread_max_minus_min", outline(mm.projected.spread)},
                    {"views", views}};
  j["leaked_fluid_particles"] = mm.leaked_fluid;
  return j;
}

namespace {
nlohmann::json state_json(const StateResult& r) {
  nlohmann::json j;
  j["x_over_x0"] = r.x_over_x0;
  j["turgor_pa"] = r.turgor;
  j["osmotic_potential_pa"] = r.osmotic;
  j["water_potential_pa"] = r.water_potential();
  j["steady"] = r.outcome.steady;
  j["stop_reason"] = r.outcome.stop_reason;
  {
    const auto& t = r.outcome.phases;
    const double loop = t.total();
    j["performance"] = {
        {"steps_this_run", r.outcome.steps_this_run},
        {"threads", r.outcome.threads},
        {"kernel_isa", r.outcome.kernel_isa},
        {"loop_time_s", loop},
        {"particle_steps_per_s", loop > 0 ? static_cast<double>(r.outcome.steps_this_run) *
                                                static_cast<double>(r.outcome.particles) / loop
                                          : 0.0},
        {"phase_time_s",
         {{"neighbours", t.neighbours}, {"sph", t.sph}, {"wall", t.wall}, {"coupling", t.coupling},
          {"mass_transfer", t.transfer}, {"integration", t.integrate}, {"checks", t.checks}}}};
  }
  j["message"] = r.outcome.message;
  j["steps"] = r.outcome.steps;
  j["simulated_time_s"] = r.outcome.simulated_time;
  j["time_step_s"] = r.outcome.time_step;
  // relaxation method: when the damped stage ended (the rest was the undamped verification)
  j["damping_switched_off_at_s"] = r.outcome.damping_off_at >= 0 ? nlohmann::json(r.outcome.damping_off_at) : nlohmann::json();
  j["fluid_repacked_at_s"] = r.outcome.repacked_at >= 0 ? nlohmann::json(r.outcome.repacked_at) : nlohmann::json();
  j["wall_time_s"] = r.outcome.wall_time;
  j.update(measurements_json(r.metrics.one_cell()));
  if (!r.outcome.health.ok) j["failure"] = failure_json(r.outcome.health);
  return j;
}
}  // namespace

nlohmann::json failure_json(const HealthReport& h) {
  return {{"criterion", h.criterion}, {"message", h.message}, {"ids", h.particle_ids}};
}

nlohmann::json outcome_json(const RunOutcome& o) {
  return {{"steady", o.steady},
          {"stop_reason", o.stop_reason},
          {"message", o.message},
          {"steps", o.steps},
          {"wall_time_s", o.wall_time}};
}

nlohmann::json summary_json(const Model& model, const ProcedureResult& r, double total_wall_time_s) {
  const StateResult& t = r.target();
  nlohmann::json j = state_json(t);
  const CellModel& cell = model.cells.front();  // run and series write the summary of one cell
  j["cell"] = model.p.cell_name;
  j["celldry_version"] = version_string();
  j["seed"] = model.p.seed;
  j["resolution"] = to_string(model.resolution);
  j["n_fluid"] = r.n_fluid;
  j["n_wall"] = r.n_wall;
  j["total_wall_time_s"] = total_wall_time_s;
  if (r.dried) {
    j["fresh_state"] = state_json(r.fresh);
    const auto& f = r.fresh.metrics.one_cell().projected.mean;
    const auto& d = r.dried->metrics.one_cell().projected.mean;
    j["area_ratio"] = d.area / f.area;
    j["diameter_ratio"] = d.diameter / f.diameter;
    j["perimeter_ratio"] = d.perimeter / f.perimeter;
    j["roundness_ratio"] = d.roundness / f.roundness;
  } else if (t.x_over_x0 < 1.0) {
    j["fresh_state"] = state_json(r.fresh);  // fresh state failed; the dried state was not run
  }
  nlohmann::json derived;
  derived["smoothing_length_m"] = cell.h0;
  derived["wall_fluid_gap_r0_m"] = cell.r0;
  derived["outline_method"] = std::string(option_name(model.p.outline_method));
  derived["outline_pixel_m"] = outline_options(model.p).pixel;
  derived["wall_fluid_cutoff_m"] = cell.rcut;
  derived["repulsion_f0_n_m"] = cell.f0_rep;
  derived["attraction_f0_n_m"] = cell.f0_att;
  derived["fluid_spacing_m"] = cell.fluid_spacing;
  derived["fluid_particle_mass_kg"] = cell.fluid_mass0;
  if (cell.p.fluid_packing > 0) {  // the initial fluid's concentration, relative rms and largest deviation from its mean
    derived["fluid_packing_rms_deviation_before"] = cell.packing_rms_before;
    derived["fluid_packing_rms_deviation_after"] = cell.packing_rms_after;
    derived["fluid_packing_max_deviation_before"] = cell.packing_max_before;
    derived["fluid_packing_max_deviation_after"] = cell.packing_max_after;
  }
  derived["wall_particle_mass_kg"] = cell.wall_mass;
  derived["n_bonds"] = model.top.bonds.size();
  derived["n_triangles"] = model.top.triangles.size();
  derived["sound_speed_m_per_s"] = model.limits.sound_speed;
  derived["dt_limit_cfl_s"] = model.limits.cfl;
  derived["dt_limit_viscous_s"] = model.limits.viscous;
  derived["dt_limit_wall_spring_s"] = model.limits.wall_spring;
  derived["dt_limit_wall_damped_contracted_s"] = model.limits.wall_damped;
  derived["dt_limit_coupling_s"] = model.limits.coupling;
  j["derived"] = derived;
  j["parameters"] = params_to_json(model.p);
  return j;
}

std::string provenance_comment(const Params& p) {
  return fmt::format("# celldry {}, seed {}, parameters: {}\n", version_string(), p.seed, params_to_json(p).dump());
}

std::string history_csv(const StateResult& r, const Params& p, int cell) {
  std::string out = fmt::format("# celldry {} convergence history, X/X0 = {:g}\n", version_string(), r.x_over_x0);
  out += provenance_comment(p);
  out += "step,time_s,volume_m3,radius_m,mean_pressure_pa,rms_fluid_speed_m_per_s,kinetic_energy_j,mce\n";
  for (const auto& h : r.outcome.history) {
    const CellSample& c = h.cells[cell];
    out += fmt::format("{},{:.9e},{:.9e},{:.9e},{:.9e},{:.6e},{:.6e},{:.6e}\n", h.step, h.time, c.volume, c.radius,
                       c.pressure, c.rms_speed, c.kinetic_energy, c.mce);
  }
  return out;
}

}  // namespace celldry
