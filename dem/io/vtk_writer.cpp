#include "io/vtk_writer.hpp"

#include <fstream>
#include <optional>
#include <stdexcept>

#include "io/case_error.hpp"

namespace crushlab {

namespace {

std::ofstream open_vtk(const std::string& path) {
  std::ofstream o(path);
  if (!o) throw OutputError(path + ": cannot write VTK file");
  o.precision(10);
  return o;
}

// The file header, the piece's counts (a vertex per point; lines when given) and the points.
void write_head_and_points(std::ostream& o, const std::vector<Vec3>& x, std::optional<std::size_t> nlines) {
  const std::size_t n = x.size();
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"0.1\" byte_order=\"LittleEndian\">\n"
    << "<PolyData><Piece NumberOfPoints=\"" << n << "\" NumberOfVerts=\"" << n << "\"";
  if (nlines) o << " NumberOfLines=\"" << *nlines << "\"";
  o << ">\n<Points>\n<DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& p : x) o << p.x << " " << p.y << " " << p.z << "\n";
  o << "</DataArray>\n</Points>\n";
}

void write_scalar_array(std::ostream& o, const std::string& name, const std::vector<double>& v) {
  o << "<DataArray type=\"Float64\" Name=\"" << name << "\" format=\"ascii\">\n";
  for (double s : v) o << s << "\n";
  o << "</DataArray>\n";
}

void write_vector_array(std::ostream& o, const std::string& name, const std::vector<Vec3>& v) {
  o << "<DataArray type=\"Float64\" Name=\"" << name << "\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const Vec3& x : v) o << x.x << " " << x.y << " " << x.z << "\n";
  o << "</DataArray>\n";
}

// One vertex cell per point.
void write_verts(std::ostream& o, std::size_t n) {
  o << "<Verts>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << i + 1 << "\n";
  o << "</DataArray>\n</Verts>\n";
}

void finish_vtk(std::ofstream& o, const std::string& path) {
  o << "</Piece>\n</PolyData>\n</VTKFile>\n";
  o.flush();
  if (!o) throw OutputError(path + ": error while writing VTK file (disk full?)");
}

}  // namespace

void write_particles_vtp(const std::string& path, const Particles& p) {
  std::ofstream o = open_vtk(path);
  write_head_and_points(o, p.position, std::nullopt);
  o << "<PointData Scalars=\"radius\">\n";
  write_scalar_array(o, "radius", p.radius);
  o << "<DataArray type=\"Int64\" Name=\"id\" format=\"ascii\">\n";
  for (auto id : p.id) o << id << "\n";
  o << "</DataArray>\n";
  write_vector_array(o, "velocity", p.velocity);
  write_vector_array(o, "angular_velocity", p.angular_velocity);
  write_vector_array(o, "force", p.force);
  o << "</PointData>\n";
  write_verts(o, p.size());
  finish_vtk(o, path);
}

void write_bonded_vtp(const std::string& path, const std::vector<Vec3>& x, const std::vector<double>& r,
                      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bonds,
                      const std::vector<std::uint8_t>& state) {
  std::ofstream o = open_vtk(path);
  const std::size_t n = x.size(), nb = bonds.size();
  write_head_and_points(o, x, nb);
  o << "<PointData Scalars=\"radius\">\n";
  write_scalar_array(o, "radius", r);
  o << "</PointData>\n<CellData Scalars=\"bond_state\">\n"
    << "<DataArray type=\"Int32\" Name=\"bond_state\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < n; ++i) o << "-1\n";  // vertices carry no bond state
  for (std::size_t b = 0; b < nb; ++b) o << int(b < state.size() ? state[b] : 0) << "\n";
  o << "</DataArray>\n</CellData>\n";
  write_verts(o, n);
  o << "<Lines>\n<DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& [i, j] : bonds) o << i << " " << j << "\n";
  o << "</DataArray>\n<DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t b = 0; b < nb; ++b) o << 2 * (b + 1) << "\n";
  o << "</DataArray>\n</Lines>\n";
  finish_vtk(o, path);
}

void write_points_vtp(const std::string& path, const std::vector<Vec3>& x, const std::vector<VtpField>& fields) {
  std::ofstream o = open_vtk(path);
  const std::size_t n = x.size();
  write_head_and_points(o, x, std::nullopt);
  o << "<PointData>\n";
  for (const VtpField& f : fields) {
    if (!f.scalar.empty() && f.scalar.size() != n) throw OutputError(path + ": field " + f.name + " has the wrong length");
    if (!f.vector.empty() && f.vector.size() != n) throw OutputError(path + ": field " + f.name + " has the wrong length");
    if (!f.scalar.empty())
      write_scalar_array(o, f.name, f.scalar);
    else
      write_vector_array(o, f.name, f.vector);
  }
  o << "</PointData>\n";
  write_verts(o, n);
  finish_vtk(o, path);
}

}  // namespace crushlab
