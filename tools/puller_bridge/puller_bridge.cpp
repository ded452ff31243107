// puller_bridge: the two conversions scripts/compare-puller.sh needs to run
// Teem's puller on our volumes and measure its particles with our figures.
//
//   puller_bridge nrrd VOLUME OUT.nrrd
//       VOLUME: a file any loader reads, or phantom:SHAPE[:SIZE]. Writes the
//       raw values (file units) as a float NRRD whose space directions are
//       our window units per voxel, so puller's positions are window
//       coordinates. Prints the window-units-per-voxel mean.
//   puller_bridge measure VOLUME POINTS.txt DX
//       POINTS.txt: one particle per line, x y z [more columns ignored], as
//       `unu save -f text` writes puller's output. Normals come from the
//       volume's gradient; the search radius is 4·DX, as `stats` uses for a
//       swarm located at Δx = DX. Prints one JSON object with the same keys
//       as `volumeflies stats --json`.
// A development tool, not part of the volumeflies command: it exists only
// to compare with another program.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <cstring>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/file_io.h"
#include "particles/quality.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
#include "volume/volume.h"

using namespace vf;

namespace {

VoxelData load(const std::string& spec) {
  if (spec.rfind("phantom:", 0) == 0) {
    std::string rest = spec.substr(8), shape = rest;
    int size = 96;
    if (auto c = rest.find(':'); c != std::string::npos) {
      shape = rest.substr(0, c);
      size = std::stoi(rest.substr(c + 1));
    }
    return makePhantom(parsePhantomShape(shape), size, 1);
  }
  return loadVoxelData(spec);
}

int writeNrrd(const std::string& spec, const std::string& out) {
  VoxelData data = load(spec);
  const Volume vol{VoxelData(data)};
  const Vec3d w = vol.indexToWindow(Vec3d(1.0));
  std::ostringstream header;
  header.precision(17);
  header << "NRRD0004\n# " << spec << " in VolumeFlies window coordinates\ntype: float\ndimension: 3\n"
         << "space dimension: 3\nsizes: " << data.dims[0] << " " << data.dims[1] << " " << data.dims[2] << "\n"
         << "space directions: (" << w[0] << ",0,0) (0," << w[1] << ",0) (0,0," << w[2] << ")\n"
         << "space origin: (0,0,0)\ncenterings: node node node\nendian: little\nencoding: raw\n\n";
  std::string bytes = header.str();
  const size_t start = bytes.size();
  bytes.resize(start + data.values.size() * sizeof(float));
  std::memcpy(bytes.data() + start, data.values.data(), data.values.size() * sizeof(float));
  writeFileAtomically(out, bytes);
  std::printf("%.9g\n", vol.meanVoxelInWindow());
  return 0;
}

int measure(const std::string& spec, const std::string& points, double dx) {
  const Volume vol(load(spec));
  std::ifstream in(points);
  if (!in) badInput(points + ": cannot open");
  std::vector<Vec3f> pos, normal;
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    double x, y, z;
    if (!(ls >> x >> y >> z)) continue;
    const Vec3d p(x, y, z);
    const Vec3d g = vol.gradient(p);
    pos.emplace_back(p);
    normal.emplace_back(g.length() > 0 ? -g / g.length() : Vec3d(0, 0, 1));
  }
  const SwarmQuality q = measurePoints(pos, normal, 4.0 * dx, 2);
  nlohmann::ordered_json j{{"particles", q.particles}, {"nn_mean", q.nnMean}, {"nn_median", q.nnMedian},
                           {"nn_cv", q.nnCv}, {"nn_clumps", q.nnClumps}, {"nn_holes", q.nnHoles},
                           {"lattice", q.lattice}, {"isolated", q.isolated}};
  std::printf("%s\n", j.dump().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    const std::string mode = argc > 1 ? argv[1] : "";
    if (mode == "nrrd" && argc == 4) return writeNrrd(argv[2], argv[3]);
    if (mode == "measure" && argc == 5) return measure(argv[2], argv[3], std::stod(argv[4]));
    std::fprintf(stderr, "usage: puller_bridge nrrd VOLUME OUT.nrrd | measure VOLUME POINTS.txt DX\n");
    return 2;
  } catch (const Error& e) {
    std::fprintf(stderr, "puller_bridge: error: %s\n", e.what());
    return 2;
  }
}
