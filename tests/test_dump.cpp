// The OVITO / ParaView writers read back: counts, ids, kinds, positions and fields as written.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "physics/pressure.hpp"
#include "run/setup.hpp"
#include "io/dump.hpp"
#include "run/simulation.hpp"

using namespace celldry;
namespace fs = std::filesystem;

namespace {

struct Fixture {
  Model m;
  State s;
  Fixture() {
    initialise(load_params("apple"), Resolution::Coarse, m, s);
    // give the particles distinct velocities, densities and masses so the read-back means something
    for (int i = 0; i < s.n_fluid(); ++i) {
      s.vf[i] = Vec3{1e-3 * i, -2e-3 * i, 0.5};
      s.rho[i] = 1000.0 + 0.01 * i;
      s.mass[i] *= 1.0 + 1e-4 * i;
    }
    for (int i = 0; i < s.n_wall(); ++i) s.vw[i] = Vec3{0.25, 1e-4 * i, -1e-4 * i};
    s.time = 1.25e-5;
  }
};

std::string slurp(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

/// The numbers inside <DataArray ... Name="name" ...> ... </DataArray> (first match).
std::vector<double> vtk_array(const std::string& xml, const std::string& name) {
  const auto at = xml.find("Name=\"" + name + "\"");
  EXPECT_NE(at, std::string::npos) << name;
  if (at == std::string::npos) return {};
  const auto start = xml.find('>', at) + 1;
  const auto end = xml.find("</DataArray>", start);
  std::stringstream ss(xml.substr(start, end - start));
  std::vector<double> v;
  double x;
  while (ss >> x) v.push_back(x);
  return v;
}

}  // namespace

TEST(Dump, ExtendedXyzReadsBack) {
  Fixture f;
  const std::string text = xyz_frame(f.m, f.s, fluid_pressures(f.m, f.s));
  std::stringstream in(text);
  std::size_t n = 0;
  in >> n;
  const std::size_t nf = f.s.xf.size(), nw = f.s.xw.size(), nb = f.m.top.bonds.size();
  ASSERT_EQ(n, nf + nw + nb);
  std::string header;
  std::getline(in, header);  // rest of line 1
  std::getline(in, header);
  EXPECT_NE(header.find("Properties=type:S:1:Z:I:1:id:I:1:cell_id:I:1:pos:R:3:velo:R:3:density:R:1:pressure:R:1:mass:R:1:radius:R:1"),
            std::string::npos);
  std::smatch t;
  ASSERT_TRUE(std::regex_search(header, t, std::regex("Time=([0-9.eE+-]+)")));
  EXPECT_DOUBLE_EQ(std::stod(t[1]), 1.25e-5);
  EXPECT_NE(header.find("pos um"), std::string::npos);
  std::map<std::string, int> kinds;
  for (std::size_t i = 0; i < n; ++i) {
    std::string kind;
    long id;
    int z_label, cell_id;
    double x, y, z, vx, vy, vz, rho, p, mass, radius;
    ASSERT_TRUE(in >> kind >> z_label >> id >> cell_id >> x >> y >> z >> vx >> vy >> vz >> rho >> p >> mass >> radius)
        << "row " << i;
    ++kinds[kind];
    EXPECT_EQ(z_label, kind == "fluid" ? 1 : kind == "wall" ? 6 : 0);
    EXPECT_EQ(cell_id, 0);
    EXPECT_EQ(id, static_cast<long>(i) + 1);
    if (i < nf) {
      EXPECT_EQ(kind, "fluid");
      EXPECT_NEAR(x, f.s.xf[i].x * 1e6, 1e-6);
      EXPECT_NEAR(vy, f.s.vf[i].y, 1e-12);
      EXPECT_NEAR(rho, f.s.rho[i], 1e-6);
      EXPECT_NEAR(mass / f.s.mass[i], 1.0, 1e-8);
    } else if (i < nf + nw) {
      EXPECT_EQ(kind, "wall");
      EXPECT_NEAR(z, f.s.xw[i - nf].z * 1e6, 1e-6);
      EXPECT_NEAR(vx, 0.25, 1e-12);
    } else {
      EXPECT_EQ(kind, "virtual");
      const auto& b = f.m.top.bonds[i - nf - nw];
      EXPECT_NEAR(y, 0.5 * (f.s.xw[b[0]].y + f.s.xw[b[1]].y) * 1e6, 1e-6);
    }
  }
  EXPECT_EQ(kinds["fluid"], static_cast<int>(nf));
  EXPECT_EQ(kinds["wall"], static_cast<int>(nw));
  EXPECT_EQ(kinds["virtual"], static_cast<int>(nb));
}

TEST(Dump, LammpsDataReadsBackWithTheWallBonds) {
  Fixture f;
  std::stringstream in(lammps_data(f.m, f.s));
  const std::size_t nf = f.s.xf.size(), nw = f.s.xw.size(), nb = f.m.top.bonds.size();
  std::string line;
  std::size_t atoms = 0, bonds = 0;
  std::map<std::string, std::vector<std::string>> sections;
  std::string current;
  std::getline(in, line);  // title
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    std::smatch mt;
    if (std::regex_match(line, mt, std::regex(R"((\d+) atoms)"))) atoms = std::stoul(mt[1]);
    else if (std::regex_match(line, mt, std::regex(R"((\d+) bonds)"))) bonds = std::stoul(mt[1]);
    else if (line == "Masses" || line.rfind("Atoms", 0) == 0 || line == "Velocities" || line == "Bonds") current = line;
    else if (!current.empty()) sections[current].push_back(line);
  }
  EXPECT_EQ(atoms, nf + nw + nb);
  EXPECT_EQ(bonds, nb);
  ASSERT_EQ(sections["Atoms # bond"].size(), atoms);
  ASSERT_EQ(sections["Velocities"].size(), atoms);
  ASSERT_EQ(sections["Bonds"].size(), bonds);
  for (std::size_t i = 0; i < atoms; ++i) {
    std::stringstream a(sections["Atoms # bond"][i]);
    long id, mol;
    int type;
    double x, y, z;
    a >> id >> mol >> type >> x >> y >> z;
    EXPECT_EQ(id, static_cast<long>(i) + 1);
    EXPECT_EQ(mol, 1);  // the molecule is the cell + 1
    EXPECT_EQ(type, i < nf ? 1 : (i < nf + nw ? 2 : 3));
    if (i >= nf && i < nf + nw) {
      EXPECT_NEAR(x, f.s.xw[i - nf].x * 1e6, 1e-6);
    }
  }
  for (std::size_t k = 0; k < nb; ++k) {
    std::stringstream b(sections["Bonds"][k]);
    long id, type, a1, a2;
    b >> id >> type >> a1 >> a2;
    EXPECT_EQ(a1, static_cast<long>(nf) + 1 + f.m.top.bonds[k][0]);
    EXPECT_EQ(a2, static_cast<long>(nf) + 1 + f.m.top.bonds[k][1]);
  }
  std::stringstream v(sections["Velocities"][nf]);  // first wall particle
  long id;
  double vx;
  v >> id >> vx;
  EXPECT_NEAR(vx, 0.25, 1e-12);
}

TEST(Dump, VtpAndPvdReadBack) {
  Fixture f;
  const std::string xml = vtp_file(f.m, f.s, fluid_pressures(f.m, f.s));
  const std::size_t nf = f.s.xf.size(), nw = f.s.xw.size(), nt = f.m.top.triangles.size();
  EXPECT_NE(xml.find(fmt::format("NumberOfPoints=\"{}\"", nf + nw)), std::string::npos);
  EXPECT_NE(xml.find(fmt::format("NumberOfVerts=\"{}\"", nf)), std::string::npos);
  EXPECT_NE(xml.find(fmt::format("NumberOfPolys=\"{}\"", nt)), std::string::npos);
  const auto pos = vtk_array(xml, "position_um");
  ASSERT_EQ(pos.size(), 3 * (nf + nw));
  EXPECT_NEAR(pos[3 * nf + 1], f.s.xw[0].y * 1e6, 1e-6);
  const auto ids = vtk_array(xml, "id");
  ASSERT_EQ(ids.size(), nf + nw);
  EXPECT_EQ(ids.back(), static_cast<double>(nf + nw));
  const auto rho = vtk_array(xml, "density");
  EXPECT_NEAR(rho[7], f.s.rho[7], 1e-6);
  const auto vel = vtk_array(xml, "velocity");
  EXPECT_NEAR(vel[3 * 9 + 0], f.s.vf[9].x, 1e-12);
  // the Polys connectivity follows the Verts connectivity in the file
  const auto polys_at = xml.find("<Polys>");
  const auto conn = vtk_array(xml.substr(polys_at), "connectivity");
  ASSERT_EQ(conn.size(), 3 * nt);
  EXPECT_EQ(conn[0], static_cast<double>(nf + f.m.top.triangles[0][0]));
  const auto time = vtk_array(xml, "TimeValue");
  ASSERT_EQ(time.size(), 1u);
  EXPECT_DOUBLE_EQ(time[0], 1.25e-5);

  const std::string pvd = pvd_file({{0.0, "a.vtp"}, {2.5e-6, "b.vtp"}});
  EXPECT_NE(pvd.find("timestep=\"2.5e-06\" group=\"\" part=\"0\" file=\"b.vtp\""), std::string::npos);
}

TEST(Dump, SnapshotAndTrajectoryFilesAreWritten) {
  Fixture f;
  const fs::path dir = fs::temp_directory_path() / "celldry-test-dump";
  fs::remove_all(dir);
  write_snapshot(f.m, f.s, fluid_pressures(f.m, f.s), dir.string());
  for (const char* name : {"final.xyz", "final.data", "final.vtp", "final.pvd"}) EXPECT_TRUE(fs::exists(dir / name)) << name;
  // a short run with a frame every 5 steps: frames at steps 0, 5, 10
  TrajectoryWriter traj(dir.string());
  Model m2 = f.m;
  m2.p.max_steps = 10;
  Simulation shortsim(m2, f.s);
  shortsim.set_observer(5, [&](const Simulation& s) { traj.write(s.model(), s.state(), fluid_pressures(s.model(), s.state())); });
  shortsim.run_to_steady();
  EXPECT_EQ(traj.frames(), 3);
  const std::string xyz = slurp(dir / "trajectory.xyz");
  std::size_t frames = 0;
  for (auto at = xyz.find("Properties="); at != std::string::npos; at = xyz.find("Properties=", at + 1)) ++frames;
  EXPECT_EQ(frames, 3u);
  const std::string pvd = slurp(dir / "trajectory.pvd");
  EXPECT_NE(pvd.find("trajectory/frame_000002.vtp"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "trajectory" / "frame_000002.vtp"));
}
