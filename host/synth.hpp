// gv host: synthetic geometry videos with exact geometry and exact stitch tables, for tests,
// conformance vectors, benchmarks and the README's default input. They stand in for the
// thesis' Ball (squash and stretch), a twisting torus (genus 1) and its Snake (a bending tube).
#pragma once

#include <string>

#include "host/frame.hpp"

namespace gv::synth {

// Sphere on the octahedral map (Praun & Hoppe 2003): the four corners are one point and every
// edge folds onto itself about its midpoint. Squashes, stretches and bounces: each frame is an
// affine image of the first.
GeometryVideo ball(int n, int frames);
// Torus: opposite edges are identified, the corners are one point. Twists about its axis.
GeometryVideo torus(int n, int frames);
// Tube around the u axis, open at both ends: the left and right edges are identified. Bends.
GeometryVideo tube(int n, int frames);

GeometryVideo by_name(const std::string& name, int n, int frames);

}  // namespace gv::synth
