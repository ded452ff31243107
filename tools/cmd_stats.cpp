// stats: runs a scene's scripts and reports each swarm's quality — particle
// count, distance to the surface, nearest-neighbour uniformity, and the
// energy per step of DistributeFloaters — optionally after every step.
// JSON goes through nlohmann-json (escaping, non-finite numbers as null).
#include <cstdio>
#include <memory>

#include <nlohmann/json.hpp>

#include "commands.h"
#include "core/error.h"
#include "core/parallel.h"
#include "json_output.h"
#include "particles/quality.h"
#include "particles/swarm_stats.h"

namespace vf::cli {

namespace {

struct Row {
  std::string swarm, after;
  SwarmQuality q;
  std::vector<double> energy;
  std::vector<double> smoothness;  // SmoothField's mean field angle per step, degrees
  size_t offSurface = 0;           // flies with no surface within 1 voxel along their normal
};

// --json: one object per row. Units: surface_error_* in voxels, nn_mean and
// nn_median in window units (the longest axis spans 0..1), nn_cv, nn_clumps,
// nn_holes and lattice are ratios, normal_angle_median_deg and normal_angle_p90_deg degrees (the
// angle between a fly's normal and each of its 4 nearest neighbours'), off_surface a count of flies with no
// surface within 1 voxel along their normal (lib/particles/swarm_stats.h), energy is the dimensionless cotangent
// energy per DistributeFloaters step, smoothness degrees (docs/redistribution.md).
void printRows(const std::vector<Row>& rows, bool json) {
  if (json) {
    nlohmann::ordered_json out = nlohmann::ordered_json::array();
    for (const auto& r : rows) {
      const SwarmQuality& q = r.q;
      out.push_back({{"swarm", r.swarm}, {"after", r.after}, {"particles", q.particles},
                     {"surface_error_mean", q.surfaceErrorMean}, {"surface_error_max", q.surfaceErrorMax},
                     {"surface_error_p99", q.surfaceErrorP99}, {"nn_mean", q.nnMean}, {"nn_median", q.nnMedian},
                     {"nn_cv", q.nnCv}, {"nn_clumps", q.nnClumps}, {"nn_holes", q.nnHoles}, {"lattice", q.lattice},
                     {"normal_angle_median_deg", q.normalAngleMedianDeg}, {"normal_angle_p90_deg", q.normalAngleP90Deg},
                     {"isolated", q.isolated}, {"outside", q.outside}, {"off_surface", r.offSurface},
                     {"energy", r.energy},
                     {"smoothness", r.smoothness}});
    }
    std::printf("%s\n", dumpText(out, 2).c_str());
    return;
  }
  std::printf("%-12s %-22s %10s %13s %12s %12s %9s %10s %7s %7s %7s %7s %8s %8s\n", "swarm", "after", "particles",
              "surf_err_mean", "surf_err_p99", "surf_err_max", "off_surf", "nn_mean", "nn_cv", "clumps", "holes",
              "lattice", "nang_med", "nang_p90");
  for (const auto& r : rows) {
    std::printf("%-12s %-22s %10zu %13.4f %12.4f %12.4f %9zu %10.6f %7.4f %7.4f %7.4f %7.3f %8.3f %8.3f\n",
                r.swarm.c_str(), r.after.c_str(), r.q.particles, r.q.surfaceErrorMean, r.q.surfaceErrorP99,
                r.q.surfaceErrorMax, r.offSurface, r.q.nnMean, r.q.nnCv, r.q.nnClumps, r.q.nnHoles, r.q.lattice,
                r.q.normalAngleMedianDeg, r.q.normalAngleP90Deg);
    if (!r.energy.empty())
      std::printf("%12s energy per step: %g -> %g (%zu steps)\n", "", r.energy.front(), r.energy.back(),
                  r.energy.size());
    if (!r.smoothness.empty()) {
      std::printf("%12s field smoothness per step (mean angle to neighbours, degrees):", "");
      for (double v : r.smoothness) std::printf(" %.2f", v);
      std::printf("\n");
    }
  }
  std::printf("(surface error in voxels, off_surf = flies with no surface within 1 voxel along their normal,\n"
              " nn_mean in window units, nn_cv = std/mean of nearest-neighbour distance,\n"
              " clumps/holes = fraction of flies whose nearest neighbour is under 0.5x/over 1.5x the median,\n"
              " lattice = neighbour directions within 5 deg of a grid axis / share for random directions, 1 = none,\n"
              " nang_med/nang_p90 = median/90th percentile of the angle between a fly's normal and its 4 nearest\n"
              " neighbours', degrees)\n");
}

}  // namespace

void addStats(CLI::App& app, Common& common) {
  auto a = std::make_shared<RenderArgs>();
  auto json = std::make_shared<bool>(false), each = std::make_shared<bool>(false);
  auto* c = app.add_subcommand("stats", "run a scene's scripts and report each swarm's surface error and uniformity");
  c->add_option("SCENE", a->scene, "scene file (.toml)")->required();
  c->add_flag("--json", *json, "machine-readable output");
  c->add_flag("--each-step", *each, "report after every script step, not only at the end");
  addComputeOptions(c, *a, common.session);
  c->callback([a, json, each, &common] {
    Scene scene = parseSceneFile(a->scene, common.session.limits());
    Session& session = common.session;
    Progress& progress = session.progress();
    progress.setQuiet(common.quiet || *json);
    RunOptions opt = toRunOptions(*a);
    const SceneVolumes volumes = loadSceneVolumes(session, scene, a->threads);
    const int threads = resolveThreads(a->threads);
    std::vector<Row> rows;
    auto measure = [&](const SwarmSpec& s, size_t k) {
      Row r{s.style.name, s.script.empty() ? std::string("copy") : std::to_string(k + 1) + ":" + s.script[k].type, {}, {}, {}};
      double iso = s.swarm.isoNormalised >= 0 ? s.swarm.isoNormalised : 0.5;
      const Volume& volume = volumes.of(s);
      r.q = measureSwarm(s.swarm, volume, iso, threads);
      if (s.swarm.isoNormalised >= 0) r.offSurface = countOffSurface(s.swarm, volume, iso, 1.0, threads);
      // The energy of the latest step up to k that has one (a Freeze after
      // DistributeFloaters keeps its series visible).
      for (size_t j = std::min(k + 1, s.script.size()); j-- > 0;) {
        auto series = s.script[j].behaviour->series();
        if (series.count("energy") && r.energy.empty()) r.energy = series["energy"];
        if (series.count("smoothness") && r.smoothness.empty()) r.smoothness = series["smoothness"];
      }
      rows.push_back(std::move(r));
    };
    if (*each) opt.afterStep = measure;
    runScripts(session, scene, volumes, opt);
    if (!*each)
      for (const auto& s : scene.swarms) measure(s, s.script.empty() ? 0 : s.script.size() - 1);
    printRows(rows, *json);
  });
}

}  // namespace vf::cli
