#include "run/run_job.hpp"

#include <chrono>
#include <filesystem>

#include "run/paper.hpp"
#include "run/setup.hpp"
#include "run/summary.hpp"

namespace celldry {

RunJobResult run_job(const RunJob& job) {
  namespace fs = std::filesystem;
  check_moisture(job.x_over_x0);
  RunJobResult out;
  State init;
  initialise(job.params, job.resolution, out.model, init);
  if (job.on_built) job.on_built(out.model);
  const auto t0 = std::chrono::steady_clock::now();
  const double x = job.x_over_x0;
  const std::string dir = job.dir;
  // the target state in DIR, a dried run's fresh state in DIR/fresh; a trajectory of the target only
  const StateFolders folders{[dir, x](double state) { return state == x ? dir : (fs::path(dir) / "fresh").string(); },
                             [x](double state) { return state == x; }};
  SeriesOutput so;
  so.dir = dir;
  so.log = job.log;
  so.progress = job.progress;
  so.dump_every = job.dump_every;
  so.checkpoint_every = job.checkpoint_every;
  so.resume = job.resume;
  const SeriesResult sr = run_series_with_files(out.model, init, {x}, so, folders);
  ProcedureResult& r = out.result;
  r.fresh = sr.fresh;
  if (x < 1.0 && sr.fresh.ok()) r.dried = sr.states.front();
  r.n_fluid = sr.n_fluid;
  r.n_wall = sr.n_wall;
  out.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  out.summary = summary_json(out.model, r, out.wall_time);
  out.summary_path = (fs::path(dir) / "summary.json").string();
  write_file_atomic(out.summary_path, out.summary.dump(2) + "\n");
  write_file_atomic((fs::path(dir) / "history_fresh.csv").string(), history_csv(r.fresh, out.model.p));
  if (r.dried) write_file_atomic((fs::path(dir) / "history.csv").string(), history_csv(*r.dried, out.model.p));
  return out;
}

}  // namespace celldry
