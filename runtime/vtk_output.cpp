#include "runtime/vtk_output.hpp"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "common/atomic_file.hpp"
#include "common/exit_status.hpp"
#include "runtime/runner.hpp"
#include "runtime/wet_coupling.hpp"

namespace munsat::runtime {

namespace {
constexpr const char* kHeader =
    "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"0.1\" byte_order=\"LittleEndian\">\n";

std::string vec3(double x, double y, double z) { return fmt::format("{:.9g} {:.9g} {:.9g}\n", x, y, z); }

}  // namespace

void bridge_forces(const Engine& eng, std::vector<Vec3>& per_particle, std::vector<BridgeForce>& bridges) {
  const Pairs& P = eng.pairs;
  const std::vector<double>& r = eng.particles().r;
  per_particle.assign(eng.size(), Vec3::Zero());
  bridges.clear();
  if (!eng.wet || P.capillary.size() != P.size()) return;
  for (std::size_t k = 0; k < P.size(); ++k) {
    if (!P.bridge[k]) continue;
    const int i = P.i[k], j = P.j[k];
    const Vec3 l = branch_vector(eng, k);
    const double d = l.norm(), gap = d - r[i] - r[j];
    const bool contact = P.touching[k] != 0;
    if (!contact && P.capillary.bridge[k].ruptured(gap)) continue;
    const double F = contact ? P.capillary.force_at_contact[k] : P.capillary.bridge[k].force_newton(gap);
    const Vec3 on_j = -F / d * l;
    per_particle[static_cast<std::size_t>(j)] += on_j;
    per_particle[static_cast<std::size_t>(i)] -= on_j;
    bridges.push_back({k, F, gap, contact});
  }
}

namespace {

// Points and line cells (sphere i to i + l) of the pairs ks.
void write_lines(std::ostream& o, const Engine& eng, const std::vector<Vec3>& x, const std::vector<std::size_t>& ks) {
  o << kHeader << "<UnstructuredGrid><Piece NumberOfPoints=\"" << 2 * ks.size() << "\" NumberOfCells=\"" << ks.size()
    << "\">\n<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k : ks) {
    const Vec3 a = x[eng.pairs.i[k]], b = a + branch_vector(eng, k);
    o << fmt::format("{:.9g} {:.9g} {:.9g}\n{:.9g} {:.9g} {:.9g}\n", a[0], a[1], a[2], b[0], b[1], b[2]);
  }
  o << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < ks.size(); ++k) o << 2 * k << " " << 2 * k + 1 << "\n";
  o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < ks.size(); ++k) o << 2 * k + 2 << "\n";
  o << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < ks.size(); ++k) o << "3\n";
  o << "</DataArray></Cells>\n";
}

void write_particles(const std::string& path, const Engine& eng, const std::vector<Vec3>& x, bool wet,
                     const std::vector<Vec3>& fcap) {
  const std::size_t n = eng.size();
  const Particles& p = eng.particles();
  std::ostringstream o;
  o << kHeader << "<UnstructuredGrid><Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n<Points>"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& xk : x) o << vec3(xk[0], xk[1], xk[2]);
  o << "</DataArray></Points>\n<Cells><DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << k << "\n";
  o << "</DataArray><DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << k + 1 << "\n";
  o << "</DataArray><DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << "1\n";
  o << "</DataArray></Cells>\n<PointData Scalars=\"radius\" Vectors=\"velocity\">\n"
    << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << fmt::format("{:.9g}\n", p.r[k]);
  o << "</DataArray><DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << p.id[k] << "\n";
  o << "</DataArray><DataArray type=\"Float64\" Name=\"velocity\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) {
    const Vec3 v = Vec3(p.v[0][k], p.v[1][k], p.v[2][k]) + eng.L * x[k];
    o << vec3(v[0], v[1], v[2]);
  }
  o << "</DataArray><DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << vec3(p.f[0][k], p.f[1][k], p.f[2][k]);
  if (wet) {
    o << "</DataArray><DataArray type=\"Float64\" Name=\"capillary_force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& f : fcap) o << vec3(f[0], f[1], f[2]);
  }
  if (eng.par.orientations) {  // unit quaternion (w, x, y, z)
    o << "</DataArray><DataArray type=\"Float64\" Name=\"orientation\" NumberOfComponents=\"4\" format=\"ascii\">\n";
    for (std::size_t k = 0; k < n; ++k)
      o << fmt::format("{:.9g} {:.9g} {:.9g} {:.9g}\n", p.q[0][k], p.q[1][k], p.q[2][k], p.q[3][k]);
  }
  o << "</DataArray></PointData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  write_file_atomically(path, o.str());
}

void write_contacts(const std::string& path, const Engine& eng, const std::vector<Vec3>& x) {
  std::vector<std::size_t> cs;
  for (std::size_t k = 0; k < eng.pairs.size(); ++k)
    if (eng.pairs.touching[k]) cs.push_back(k);
  std::ostringstream o;
  write_lines(o, eng, x, cs);
  o << "<CellData Scalars=\"normal_force\" Vectors=\"force\">\n"
    << "<DataArray type=\"Float64\" Name=\"normal_force\" format=\"ascii\">\n";
  for (std::size_t k : cs) o << fmt::format("{:.9g}\n", eng.pairs.out[k].fn);
  o << "</DataArray><DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k : cs) o << vec3(eng.pairs.out[k].fx, eng.pairs.out[k].fy, eng.pairs.out[k].fz);
  o << "</DataArray></CellData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  write_file_atomically(path, o.str());
}

void write_bridges(const std::string& path, const Engine& eng, const std::vector<Vec3>& x,
                   const std::vector<BridgeForce>& bridges) {
  std::vector<BridgeForce> at_gap;
  for (const BridgeForce& b : bridges)
    if (!b.contact) at_gap.push_back(b);
  std::vector<std::size_t> ks;
  for (const BridgeForce& b : at_gap) ks.push_back(b.k);
  std::ostringstream o;
  write_lines(o, eng, x, ks);
  o << "<CellData Scalars=\"capillary_force\" Vectors=\"force\">\n"
    << "<DataArray type=\"Float64\" Name=\"capillary_force\" format=\"ascii\">\n";
  for (const BridgeForce& b : at_gap) o << fmt::format("{:.9g}\n", b.force);
  o << "</DataArray><DataArray type=\"Float64\" Name=\"force\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const BridgeForce& b : at_gap) {
    const Vec3 l = branch_vector(eng, b.k), f = -b.force / l.norm() * l;
    o << vec3(f[0], f[1], f[2]);
  }
  o << "</DataArray><DataArray type=\"Float64\" Name=\"gap\" format=\"ascii\">\n";
  for (const BridgeForce& b : at_gap) o << fmt::format("{:.9g}\n", b.gap);
  o << "</DataArray></CellData>\n</Piece></UnstructuredGrid></VTKFile>\n";
  write_file_atomically(path, o.str());
}
}  // namespace

void write_vtk_frame(const Engine& eng, bool wet, const std::string& dir, std::int64_t frame,
                     std::vector<double>& frame_times) {
  std::error_code ec;
  std::filesystem::create_directories(dir.empty() ? "." : dir, ec);
  if (ec) throw IoError(dir, "cannot create the directory: " + ec.message());
  const std::size_t n = eng.size();
  const Particles& p = eng.particles();
  std::vector<Vec3> x(n);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 s(p.s[0][k], p.s[1][k], p.s[2][k]);
    for (int d = 0; d < 3; ++d) s[d] -= std::floor(s[d]);
    x[k] = eng.H * s;
  }
  std::vector<Vec3> fcap;
  std::vector<BridgeForce> bridges;
  if (wet) bridge_forces(eng, fcap, bridges);
  const auto file = [&](const char* kind, std::int64_t f) { return fmt::format("{}_{:06d}.vtu", kind, f); };
  write_particles(path_join(dir, file("particles", frame)), eng, x, wet, fcap);
  write_contacts(path_join(dir, file("contacts", frame)), eng, x);
  if (wet) write_bridges(path_join(dir, file("bridges", frame)), eng, x, bridges);
  frame_times.push_back(eng.time);
  std::vector<const char*> kinds = {"particles", "contacts"};
  if (wet) kinds.push_back("bridges");
  for (const char* kind : kinds) {
    std::ostringstream o;
    o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n<Collection>\n";
    for (std::size_t f = 0; f < frame_times.size(); ++f)
      o << fmt::format("<DataSet timestep=\"{:.9g}\" part=\"0\" file=\"{}\"/>\n", frame_times[f],
                       file(kind, static_cast<std::int64_t>(f)));
    o << "</Collection>\n</VTKFile>\n";
    write_file_atomically(path_join(dir, std::string(kind) + ".pvd"), o.str());
  }
}

}  // namespace munsat::runtime
