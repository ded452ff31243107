// Writes flies as a binary little-endian PLY point cloud, the format
// ParaView, MeshLab and Blender open as points with named attributes.
//
// Layout: one `vertex` element holding the flies of every swarm, swarm after
// swarm in the order given, each fly in its swarm's order. Those tools load
// only `vertex` as points, so the swarms share it and a `swarm` property
// (uchar, or ushort beyond 256 swarms) says whose fly each vertex is; the
// swarm names are in `comment swarm K = NAME ...` lines. Properties, in order:
//
//   x y z          float, world coordinates of the volume file (Volume::windowToWorld)
//   nx ny nz       float, unit normal in the same axes (inverse transpose of the
//                  window-to-world map, so oriented and sheared grids are right;
//                  anisotropic voxels are already absorbed by the window)
//   swarm          uchar/ushort, index into the comment list
//   visible        uchar, 1 when the view sees the fly: a filtering swarm's
//                  visibility label is 1; a non-filtering swarm's fly faces the
//                  eye (stored normal · toEye > 0, what Dots draws by default)
//   then every optional field (particles/swarm.h VF_SWARM_FIELDS) that any swarm
//   has filled, in list order, converted to world units:
//   k1x k1y k1z k2x k2y k2z d1x ... d2z   float, unit tangent directions in world axes
//   kappa1 kappa2  float, 1/world unit (the swarm's 1/window unit ÷ windowLength;
//                  exact unless the file's axes are sheared)
//   rho            float, unitless
//   link0 link1    int, vertex indices in this file of the linked flies, -1 = none
//
// A swarm lacking a field another swarm filled writes NaN there (-1 for
// links). The header carries the caller's comments first, then the volume
// source, units, world frame and one line per swarm. No timestamps: the same
// input gives the same bytes. The file appears atomically.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include "particles/swarm.h"

namespace vf {

class Volume;
struct View;

struct PlySwarm {
  const Swarm* swarm = nullptr;
  std::string name;
  // The view's visibility labels (view/cone_splat.h) when the swarm
  // filters; null: visible means front-facing.
  const std::vector<uint8_t>* labels = nullptr;
};

// Throws BadInput naming `path` when it cannot be written.
void writeParticlesPly(const std::string& path, const std::vector<PlySwarm>& swarms, const Volume& volume,
                       const View& view, const std::vector<std::string>& comments = {});

// True for the extensions writeParticlesPly is for (.ply, any case).
bool isParticleFormat(const std::string& path);

// How the writer converts an optional field from window to world units:
// "direction", "inverse length", "unitless", "fly index", or "" for a field
// it does not know (then writing a swarm with that field filled is an
// internal error: give the field a unit in output/fly_frame.cpp).
std::string plyFieldConversion(const std::string& field);

}  // namespace vf
