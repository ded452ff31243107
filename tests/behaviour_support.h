// Running one behaviour plugin on its own in a test, as a scene's script
// would: built from its table, prepared on the volume, stepped until done.
#pragma once
#include <memory>
#include <string>

#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "core/params.h"
#include "volume/volume.h"

namespace vf::test {

// Returns the finished behaviour, for its series() and report(). `file` and
// `site` are what its error messages name (default "test" and the type).
// It runs in `session` when given (to share its caches with other runs),
// else in a session of its own.
inline std::unique_ptr<Behaviour> runBehaviour(const std::string& type, toml::table t, const Volume& vol, Swarm& s,
                                               int threads = 2, const std::string& file = "test",
                                               const std::string& site = "", Session* session = nullptr) {
  Params p(&t, file, site.empty() ? type : site);
  auto b = makeBehaviour(type, p);
  Session own;
  Session& in = session ? *session : own;
  b->prepare(vol, in.limits());
  RunContext ctx{in, vol};
  ctx.threads = threads;
  b->init(s, ctx);
  while (!b->done()) b->step(s, ctx);
  return b;
}

}  // namespace vf::test
