// gv host: synthetic geometry videos with exact geometry and exact stitch tables, for tests,
// conformance vectors, benchmarks and the README's default input. They stand in for the
// thesis' Ball (squash and stretch), a twisting torus (genus 1) and its Snake (a bending tube).
#pragma once

#include <string>

#include "host/frame.hpp"
#include "host/mesh.hpp"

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

// Mesh animations (shared connectivity) for the pre-process: the same three shapes and motions as
// triangle meshes, plus two disjoint balls (an input gv refuses with a clear message).
MeshAnimation ball_mesh(int subdivisions, int frames);   // icosphere, closed, genus 0
MeshAnimation torus_mesh(int nu, int nv, int frames);    // genus 1, twisting
MeshAnimation tube_mesh(int nu, int nv, int frames);     // open cylinder (two boundary loops), bending
MeshAnimation two_balls_mesh(int frames);
MeshAnimation mesh_by_name(const std::string& name, int frames);

}  // namespace gv::synth
