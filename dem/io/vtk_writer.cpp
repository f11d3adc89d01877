#include "io/vtk_writer.hpp"

#include <fstream>
#include <stdexcept>

#include "io/case_error.hpp"

namespace crushlab {

void write_particles_vtp(const std::string& path, const Particles& p) {
  std::ofstream o(path);
  if (!o) throw OutputError(path + ": cannot write VTK file");
  o.precision(10);
  const std::size_t n = p.size();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n<Points>\n"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& x : p.position) o << x.x << " " << x.y << " " << x.z << "\n";
  o << "</DataArray>\n</Points>\n<PointData Scalars=\"radius\">\n";
  o << "<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double r : p.radius) o << r << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (auto id : p.id) o << id << "\n";
  o << "</DataArray>\n";
  auto vec = [&](const char* name, const std::vector<Vec3>& v) {
    o << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
    for (const Vec3& x : v) o << x.x << " " << x.y << " " << x.z << "\n";
    o << "</DataArray>\n";
  };
  vec("velocity", p.velocity);
  vec("angular_velocity", p.angular_velocity);
  vec("force", p.force);
  o << "</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << "\n";
  o << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  o.flush();
  if (!o) throw OutputError(path + ": error while writing VTK file (disk full?)");
}

void write_bonded_vtp(const std::string& path, const std::vector<Vec3>& x, const std::vector<double>& r,
                      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bonds,
                      const std::vector<std::uint8_t>& state) {
  std::ofstream o(path);
  if (!o) throw OutputError(path + ": cannot write VTK file");
  o.precision(10);
  const std::size_t n = x.size(), nb = bonds.size();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\" NumberOfLines=\"" << nb << "\">\n"
    << "<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : x) o << p.x << " " << p.y << " " << p.z << "\n";
  o << "</DataArray>\n</Points>\n<PointData Scalars=\"radius\">\n<DataArray type=\"Float64\" Name=\"radius\" format=\"ascii\">\n";
  for (double v : r) o << v << "\n";
  o << "</DataArray>\n</PointData>\n<CellData Scalars=\"bond_state\">\n"
    << "<DataArray type=\"Int32\" Name=\"bond_state\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "-1\n";  // vertices carry no bond state
  for (std::size_t b = 0; b < nb; ++b) o << int(b < state.size() ? state[b] : 0) << "\n";
  o << "</DataArray>\n</CellData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << "\n";
  o << "</DataArray>\n</Verts>\n<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& [i, j] : bonds) o << i << " " << j << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t b = 0; b < nb; ++b) o << 2 * (b + 1) << "\n";
  o << "</DataArray>\n</Lines>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  o.flush();
  if (!o) throw OutputError(path + ": error while writing VTK file (disk full?)");
}

void write_points_vtp(const std::string& path, const std::vector<Vec3>& x, const std::vector<VtpField>& fields) {
  std::ofstream o(path);
  if (!o) throw OutputError(path + ": cannot write VTK file");
  o.precision(10);
  const std::size_t n = x.size();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\">\n<Points>\n"
    << "<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : x) o << p.x << " " << p.y << " " << p.z << "\n";
  o << "</DataArray>\n</Points>\n<PointData>\n";
  for (const VtpField& f : fields) {
    if (!f.scalar.empty() && f.scalar.size() != n) throw OutputError(path + ": field " + f.name + " has the wrong length");
    if (!f.vector.empty() && f.vector.size() != n) throw OutputError(path + ": field " + f.name + " has the wrong length");
    if (!f.scalar.empty()) {
      o << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" format=\"ascii\">\n";
      for (double v : f.scalar) o << v << "\n";
      o << "</DataArray>\n";
    } else {
      o << "<DataArray type=\"Float64\" Name=\"" << f.name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
      for (const Vec3& v : f.vector) o << v.x << " " << v.y << " " << v.z << "\n";
      o << "</DataArray>\n";
    }
  }
  o << "</PointData>\n<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << "\n";
  o << "</DataArray>\n</Verts>\n</Piece>\n</PolyData>\n</VTKFile>\n";
  o.flush();
  if (!o) throw OutputError(path + ": error while writing VTK file (disk full?)");
}

}  // namespace crushlab
