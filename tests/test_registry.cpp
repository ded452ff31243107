// The plugin registry: names are unique, unknown names list the known ones,
// unread keys are errors, and every registered plugin documents itself.
#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "core/registry.h"
#include "test_support.h"
#include "styles/visualiser.h"

using namespace vf;

namespace {
struct Thing {
  virtual ~Thing() = default;
  double size = 0;
};
struct Box : Thing {
  Box(Params& p, const BuildContext&) { size = p.getDouble("size", 1.0, "edge"); }
};
Registry<Thing>::Factory boxFactory() {
  return [](Params& p, const BuildContext& c) { return std::unique_ptr<Thing>(new Box(p, c)); };
}
}  // namespace

TEST(Registry, RefusesADuplicateNameInsteadOfReplacingTheFirst) {
  Registry<Thing> r("thing");
  r.add("Box", "a box", boxFactory());
  try {
    r.add("Box", "another box", boxFactory());
    ADD_FAILURE() << "a second registration under one name must be refused";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Internal);
    EXPECT_NE(std::string(e.what()).find("'Box'"), std::string::npos) << e.what();
  }
  EXPECT_EQ(r.find("Box")->description, "a box");
}

TEST(Registry, BuildsFromATableAndReportsUnknownNamesAndKeys) {
  Registry<Thing> r("thing");
  r.add("Box", "a box", boxFactory());
  toml::table t{{"size", 2.5}};
  Params p(&t, "s.toml", "swarm \"a\" thing");
  EXPECT_DOUBLE_EQ(r.make("Box", p)->size, 2.5);
  toml::table bad{{"sise", 2.5}};
  Params q(&bad, "s.toml", "swarm \"a\" thing");
  test::expectBadInput([&] { r.make("Box", q); }, {"s.toml", "unknown key 'sise'", "size"});
  Params e(&t, "s.toml", "swarm \"a\" thing");
  test::expectBadInput([&] { r.make("Bx", e); }, {"unknown thing 'Bx'", "Box"});
}

TEST(Registry, EveryPluginDocumentsItsParameters) {
  for (const auto& n : behaviourRegistry().names()) {
    EXPECT_FALSE(behaviourRegistry().find(n)->description.empty()) << n;
    behaviourRegistry().parameters(n);  // must not throw without a table
  }
  for (const auto& n : visualiserRegistry().names()) {
    EXPECT_FALSE(visualiserRegistry().find(n)->description.empty()) << n;
    visualiserRegistry().parameters(n);
  }
  EXPECT_TRUE(behaviourRegistry().find("InitIsoBruteforce"));
  EXPECT_TRUE(visualiserRegistry().find("Dots"));
}
