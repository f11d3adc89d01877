// VTK XML PolyData (.vtp) snapshot of the particles for ParaView: points at the centres with
// radius, velocity, angular velocity, force and id as point data (use ParaView's "Glyph" filter
// with sphere glyphs scaled by "radius" to see the spheres).
#pragma once
#include <string>

#include "core/particles.hpp"

namespace crushlab {

void write_particles_vtp(const std::string& path, const Particles& p);

}  // namespace crushlab
