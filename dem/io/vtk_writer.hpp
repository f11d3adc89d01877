// VTK XML PolyData (.vtp) snapshot of the particles for ParaView: points at the centres with
// radius, velocity, angular velocity, force and id as point data (use ParaView's "Glyph" filter
// with sphere glyphs scaled by "radius" to see the spheres).
#pragma once
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/particles.hpp"

namespace crushlab {

void write_particles_vtp(const std::string& path, const Particles& p);

// Balls as points (with radius) and bonds as lines (with state: 0 intact, 1 broken in
// tension, 2 broken in shear).
void write_bonded_vtp(const std::string& path, const std::vector<Vec3>& centres, const std::vector<double>& radii,
                      const std::vector<std::pair<std::uint32_t, std::uint32_t>>& bonds,
                      const std::vector<std::uint8_t>& state);

// Points with named scalar and 3-vector point data (e.g. grain centroids and their displacements).
struct VtpField {
  std::string name;
  std::vector<double> scalar;  // one per point, or empty
  std::vector<Vec3> vector;    // one per point, or empty
};
void write_points_vtp(const std::string& path, const std::vector<Vec3>& points, const std::vector<VtpField>& fields);

}  // namespace crushlab
