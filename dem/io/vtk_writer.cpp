#include "io/vtk_writer.hpp"

#include <fstream>
#include <stdexcept>

namespace crushlab {

void write_particles_vtp(const std::string& path, const Particles& p) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot write VTK file");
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
  if (!o) throw std::runtime_error(path + ": error while writing VTK file");
}

}  // namespace crushlab
