// What the visibility stage needs of a swarm that no view changes: its
// particle spacing, its flies' facing normals, and their surface points for
// the near-field walk. A turntable or the preview shows the same flies from
// view after view, so these are found once and kept in the session
// (core/session.h), keyed by the flies' contents and the volume, never by
// where a swarm happens to live: a swarm whose flies moved gets new ones.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "view/trilinear_ray.h"

namespace vf {

class Session;
class Volume;
struct Swarm;

struct SwarmInvariants {
  double spacing = 0.0;        // particleSpacing
  std::vector<Vec3f> facing;   // facingNormals; empty without a volume
};

// A 64-bit digest of the flies' positions and normals: equal flies, equal
// digest; any moved, added or removed fly changes it (barring a collision).
// The same for any thread count (0 = all cores).
uint64_t fliesDigest(const Swarm& swarm, int threads = 1);

// Without a session, or a volume with no identity (Volume::gridHandle),
// computed afresh each call.
// `digest` is fliesDigest(swarm), found once per view by the caller.
std::shared_ptr<const SwarmInvariants> swarmInvariants(Session* session, const Swarm& swarm, uint64_t digest,
                                                       const Volume* volume, int threads);
// The anchors hold at least the flies with want[i] != 0: a view finds only
// those it walks from, and a later view adds the ones it needs on top, so a
// single render pays no more than before and a turntable pays once.
std::shared_ptr<const SurfaceAnchors> cachedSurfaceAnchors(Session* session, const Swarm& swarm, uint64_t digest,
                                                           const Volume& volume,
                                                           const std::vector<double>& iso,
                                                           const std::vector<uint8_t>& want, int threads);

// How many entries of each kind a session keeps (the oldest goes first):
// a few swarms, with room for a re-run copy of each. About 40 bytes a fly.
constexpr size_t kMaxCachedSwarms = 8;

}  // namespace vf
