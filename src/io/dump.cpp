#include "io/dump.hpp"

#include <cstdio>
#include <filesystem>
#include <fstream>

#include <fmt/format.h>

#include "core/error.hpp"
#include "core/version.hpp"
#include "io/files.hpp"

namespace celldry {
namespace fs = std::filesystem;

namespace {
const char* kind_name(ParticleKind k) {
  switch (k) {
    case ParticleKind::Fluid: return "fluid";
    case ParticleKind::Wall: return "wall";
    default: return "virtual";
  }
}
/// The `Z` column: an atomic-number label per kind, so that readers which need chemical elements
/// (ASE) can load the file; the names in `type` are what OVITO shows. Not chemistry.
int kind_number(ParticleKind k) {
  switch (k) {
    case ParticleKind::Fluid: return 1;  // H
    case ParticleKind::Wall: return 6;   // C
    default: return 0;                   // X, ASE's dummy atom
  }
}
constexpr double kUm = 1e6;  // m -> um
}  // namespace

std::vector<DumpParticle> dump_particles(const Model& m, const State& s, const std::vector<double>& pressure) {
  std::vector<DumpParticle> out;
  const int nf = s.n_fluid(), nv = s.n_wall();
  out.reserve(static_cast<std::size_t>(nf + nv) + (m.virtual_sites ? m.top.bonds.size() : 0));
  long id = 1;
  for (int i = 0; i < nf; ++i)
    out.push_back({ParticleKind::Fluid, id++, m.fluid_cell[i], s.xf[i], s.vf[i], s.rho[i], pressure[i], s.mass[i]});
  for (int i = 0; i < nv; ++i)
    out.push_back({ParticleKind::Wall, id++, m.wall_cell[i], s.xw[i], s.vw[i], 0.0, 0.0, m.cells[m.wall_cell[i]].wall_mass});
  if (m.virtual_sites)
    for (const auto& b : m.top.bonds)
      out.push_back({ParticleKind::Virtual, id++, m.wall_cell[b[0]], (s.xw[b[0]] + s.xw[b[1]]) * 0.5,
                     (s.vw[b[0]] + s.vw[b[1]]) * 0.5, 0.0, 0.0, 0.0});
  return out;
}

namespace {
std::string xyz_text(const Model& m, const State& s, const std::vector<double>& pressure, const std::vector<char>* offending) {
  const auto ps = dump_particles(m, s, pressure);
  std::string out = fmt::format("{}\n", ps.size());
  out += fmt::format(
      "Properties=type:S:1:Z:I:1:id:I:1:cell_id:I:1:pos:R:3:velo:R:3:density:R:1:pressure:R:1:mass:R:1:radius:R:1{} "
      "Time={:.9g} pbc=\"F F F\" units=\"pos um, velo m/s, density kg/m^3, pressure Pa (absolute), mass kg, radius um, "
      "Time s\" cell={} cells={} x_over_x0={:g} step={} celldry_version={} seed={} parameters=\"see summary.json\"\n",
      offending ? ":offending:I:1" : "", s.time, m.p.cell_name, m.n_cells(), s.cells.front().x_over_x0, s.step, version_string(),
      m.p.seed);
  // drawn sizes: half the fluid spacing for fluid particles, a quarter of the gap r0 for wall
  // particles and sites, of their cell
  for (std::size_t i = 0; i < ps.size(); ++i) {
    const auto& p = ps[i];
    const CellModel& c = m.cells[p.cell];
    const double radius = p.kind == ParticleKind::Fluid ? 0.5 * c.fluid_spacing * kUm : 0.5 * (0.5 * c.r0 * kUm);
    out += fmt::format("{} {} {} {} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.9g} {:.4g}",
                       kind_name(p.kind), kind_number(p.kind), p.id, p.cell, p.x.x * kUm, p.x.y * kUm, p.x.z * kUm, p.v.x, p.v.y, p.v.z, p.density, p.pressure, p.mass,
                       radius);
    out += offending ? fmt::format(" {}\n", i < offending->size() && (*offending)[i] ? 1 : 0) : std::string("\n");
  }
  return out;
}
}  // namespace

std::string xyz_frame(const Model& m, const State& s, const std::vector<double>& pressure) {
  return xyz_text(m, s, pressure, nullptr);
}

void write_crash_snapshot(const Model& m, const State& last_good, const std::vector<double>& last_good_pressure,
                          const State& at_failure, const std::vector<double>& failure_pressure,
                          const std::string& id_kind, const std::vector<int>& ids, const std::string& dir) {
  write_snapshot(m, last_good, last_good_pressure, dir, "crash_last_good");
  const std::size_t nf = at_failure.xf.size(), nw = at_failure.xw.size();
  std::vector<char> flag(nf + nw + (m.virtual_sites ? m.top.bonds.size() : 0), 0);
  for (int id : ids) {
    if (id < 0) continue;
    const auto k = static_cast<std::size_t>(id);
    if (id_kind == "fluid" && k < nf) flag[k] = 1;
    else if (id_kind == "wall" && k < nw) flag[nf + k] = 1;
    else if (id_kind == "triangle" && k < m.top.triangles.size())
      for (int v : m.top.triangles[k]) flag[nf + static_cast<std::size_t>(v)] = 1;
  }
  write_file_atomic((fs::path(dir) / "crash_at_failure.xyz").string(), xyz_text(m, at_failure, failure_pressure, &flag));
}

std::string lammps_data(const Model& m, const State& s) {
  // units micro: um, picogram (1e-15 kg), microsecond; velocity um/us = m/s
  const auto ps = dump_particles(m, s, std::vector<double>(s.xf.size(), 0.0));  // no pressure in a data file
  const int nf = s.n_fluid();
  double lo[3] = {1e300, 1e300, 1e300}, hi[3] = {-1e300, -1e300, -1e300};
  for (const auto& p : ps)
    for (int d = 0; d < 3; ++d) { lo[d] = std::min(lo[d], p.x[d]); hi[d] = std::max(hi[d], p.x[d]); }
  double largest_radius = 0;
  for (const auto& c : m.cells) largest_radius = std::max(largest_radius, c.R0);
  const double pad = 0.1 * largest_radius;
  double fluid_mass = 0;
  for (int i = 0; i < nf; ++i) fluid_mass += s.mass[i];
  fluid_mass = nf > 0 ? fluid_mass / nf : m.cells.front().fluid_mass0;
  // one mass per atom type: a system of several cells gets their wall particles' mean
  double wall_mass = m.cells.front().wall_mass;
  if (m.n_cells() > 1) {
    wall_mass = 0;
    for (int i = 0; i < s.n_wall(); ++i) wall_mass += m.cells[m.wall_cell[i]].wall_mass;
    wall_mass /= s.n_wall();
  }
  const int types = m.virtual_sites ? 3 : 2;
  std::string out = fmt::format(
      "celldry {} {} X/X0={:g} t={:.9g} s seed={} (LAMMPS units micro: um, pg, us; molecule = cell + 1; atom types 1 fluid, 2 wall, 3 "
      "virtual)\n\n",
      version_string(), m.p.cell_name, s.cells.front().x_over_x0, s.time, m.p.seed);
  out += fmt::format("{} atoms\n{} bonds\n{} atom types\n1 bond types\n\n", ps.size(), m.top.bonds.size(), types);
  const char* ax[3] = {"x", "y", "z"};
  for (int d = 0; d < 3; ++d)
    out += fmt::format("{:.9g} {:.9g} {}lo {}hi\n", (lo[d] - pad) * kUm, (hi[d] + pad) * kUm, ax[d], ax[d]);
  out += "\nMasses\n\n";
  out += fmt::format("1 {:.9g}  # fluid (mean; mass transfer changes it per particle)\n", fluid_mass * 1e15);
  out += fmt::format("2 {:.9g}  # wall{}\n", wall_mass * 1e15, m.n_cells() > 1 ? " (mean over the cells)" : "");
  if (m.virtual_sites) out += "3 1e-30  # virtual site (massless; OVITO needs a value)\n";
  out += "\nAtoms # bond\n\n";
  for (const auto& p : ps)
    out += fmt::format("{} {} {} {:.9g} {:.9g} {:.9g}\n", p.id, p.cell + 1, static_cast<int>(p.kind) + 1, p.x.x * kUm,
                       p.x.y * kUm, p.x.z * kUm);
  out += "\nVelocities\n\n";
  for (const auto& p : ps) out += fmt::format("{} {:.9g} {:.9g} {:.9g}\n", p.id, p.v.x, p.v.y, p.v.z);
  out += "\nBonds\n\n";
  for (std::size_t k = 0; k < m.top.bonds.size(); ++k)
    out += fmt::format("{} 1 {} {}\n", k + 1, nf + 1 + m.top.bonds[k][0], nf + 1 + m.top.bonds[k][1]);
  return out;
}

std::string vtp_file(const Model& m, const State& s, const std::vector<double>& pressure) {
  const int nf = s.n_fluid(), nv = s.n_wall(), n = nf + nv;
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  out += fmt::format("  <!-- celldry {} {} X/X0={:g}; points in um, velocity m/s, density kg/m^3, pressure Pa, mass kg -->\n",
                     version_string(), m.p.cell_name, s.cells.front().x_over_x0);
  {
    // the full configuration as an XML comment ("--" may not appear inside one)
    std::string params = params_to_json(m.p).dump();
    for (std::size_t at = params.find("--"); at != std::string::npos; at = params.find("--", at)) params.replace(at, 2, "- -");
    out += fmt::format("  <!-- seed {}; parameters: {} -->\n", m.p.seed, params);
  }
  out += "  <PolyData>\n    <FieldData>\n";
  out += fmt::format("      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{:.9g}</DataArray>\n",
                     s.time);
  out += "    </FieldData>\n";
  out += fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
                     "NumberOfPolys=\"{}\">\n",
                     n, nf, m.top.triangles.size());
  auto point = [&](int i) { return i < nf ? s.xf[i] : s.xw[i - nf]; };
  auto vel = [&](int i) { return i < nf ? s.vf[i] : s.vw[i - nf]; };
  out += "      <PointData Scalars=\"pressure\" Vectors=\"velocity\">\n";
  out += "        <DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += fmt::format("{}\n", i + 1);
  out += "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"kind\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += i < nf ? "0\n" : "1\n";
  out += "        </DataArray>\n        <DataArray type=\"Int32\" Name=\"cell_id\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += fmt::format("{}\n", i < nf ? m.fluid_cell[i] : m.wall_cell[i - nf]);
  out += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) { const Vec3 v = vel(i); out += fmt::format("{:.9g} {:.9g} {:.9g}\n", v.x, v.y, v.z); }
  out += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"density\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += fmt::format("{:.9g}\n", i < nf ? s.rho[i] : 0.0);
  out += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"pressure\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i)
    out += fmt::format("{:.9g}\n", i < nf ? pressure[i] : 0.0);
  out += "        </DataArray>\n        <DataArray type=\"Float64\" Name=\"mass\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) out += fmt::format("{:.9g}\n", i < nf ? s.mass[i] : m.cells[m.wall_cell[i - nf]].wall_mass);
  out += "        </DataArray>\n      </PointData>\n";
  out += "      <Points>\n        <DataArray type=\"Float64\" Name=\"position_um\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (int i = 0; i < n; ++i) { const Vec3 x = point(i); out += fmt::format("{:.9g} {:.9g} {:.9g}\n", x.x * kUm, x.y * kUm, x.z * kUm); }
  out += "        </DataArray>\n      </Points>\n";
  out += "      <Verts>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (int i = 0; i < nf; ++i) out += fmt::format("{}\n", i);
  out += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (int i = 0; i < nf; ++i) out += fmt::format("{}\n", i + 1);
  out += "        </DataArray>\n      </Verts>\n";
  out += "      <Polys>\n        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& t : m.top.triangles) out += fmt::format("{} {} {}\n", nf + t[0], nf + t[1], nf + t[2]);
  out += "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < m.top.triangles.size(); ++k) out += fmt::format("{}\n", 3 * (k + 1));
  out += "        </DataArray>\n      </Polys>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
  return out;
}

std::string pvd_file(const std::vector<std::pair<double, std::string>>& frames) {
  std::string out = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
                    "  <!-- timestep = simulated time [s] -->\n  <Collection>\n";
  for (const auto& [t, file] : frames)
    out += fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, file);
  out += "  </Collection>\n</VTKFile>\n";
  return out;
}

void write_snapshot(const Model& m, const State& s, const std::vector<double>& pressure, const std::string& dir,
                    const std::string& stem) {
  const fs::path d(dir);
  write_file_atomic((d / (stem + ".xyz")).string(), xyz_frame(m, s, pressure));
  write_file_atomic((d / (stem + ".data")).string(), lammps_data(m, s));
  write_file_atomic((d / (stem + ".vtp")).string(), vtp_file(m, s, pressure));
  write_file_atomic((d / (stem + ".pvd")).string(), pvd_file({{s.time, stem + ".vtp"}}));
}

TrajectoryWriter::TrajectoryWriter(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "trajectory", ec);
  if (ec) throw IoError(fmt::format("cannot create folder '{}': {}", (fs::path(dir_) / "trajectory").string(), ec.message()));
  fs::remove(fs::path(dir_) / "trajectory.xyz", ec);  // a new run starts a new trajectory
}

void TrajectoryWriter::write(const Model& m, const State& s, const std::vector<double>& pressure) {
  const std::string name = fmt::format("trajectory/frame_{:06d}.vtp", frames_.size());
  write_file_atomic((fs::path(dir_) / name).string(), vtp_file(m, s, pressure));
  frames_.emplace_back(s.time, name);
  write_file_atomic((fs::path(dir_) / "trajectory.pvd").string(), pvd_file(frames_));
  // a whole frame in one write, so an interrupted run leaves complete frames only
  const std::string frame = xyz_frame(m, s, pressure);
  std::FILE* f = std::fopen((fs::path(dir_) / "trajectory.xyz").c_str(), "ab");
  if (!f || std::fwrite(frame.data(), 1, frame.size(), f) != frame.size() || std::fclose(f) != 0)
    throw IoError(fmt::format("cannot append to '{}'", (fs::path(dir_) / "trajectory.xyz").string()));
}

}  // namespace celldry
