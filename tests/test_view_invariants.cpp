// Issue 23 §1: what no view changes (spacing, facing normals, the near
// field's surface points, the ID buffer's memory) is kept in the session
// between views, and keeping it never changes an answer.
#include <gtest/gtest.h>

#include "core/session.h"
#include "behaviour_support.h"
#include "test_support.h"
#include "view/view.h"
#include "view/view_invariants.h"
#include "view/visibility.h"
#include "volume/phantom.h"

using namespace vf;


TEST(ViewInvariants, KeptBetweenViewsTheAnswersAreTheSameAndMovedFliesAreNotMistaken) {
  const Volume vol(makePhantom(PhantomShape::Torus, 48));
  Swarm flies;
  test::runBehaviour("InitIsoBruteforce", toml::table{{"iso", 0.5}, {"step", 0.01}}, vol, flies);
  ASSERT_GT(flies.size(), 1000u);
  FilterSettings f;
  f.enabled = true;
  Page page;
  page.width = page.height = 150;
  Session session;
  auto labels = [&](double azimuth, Session* s) {
    CameraSettings cs;
    cs.azimuthDeg = azimuth;
    cs.elevationDeg = 35;
    const View view = makeView("v", cs, page, vol);
    return computeVisibility({&flies}, {f}, view, BufferSettings{}, 2, {&vol, s}).labels[0];
  };
  for (double az : {0.0, 40.0, 40.0, 170.0})
    EXPECT_EQ(labels(az, &session), labels(az, nullptr)) << "azimuth " << az;

  // Moving one fly changes the digest, so nothing kept for the old flies is used.
  const uint64_t before = fliesDigest(flies);
  flies.position[flies.size() / 2] += Vec3f(1e-6f, 0, 0);
  EXPECT_NE(fliesDigest(flies), before);
  flies.position.resize(flies.size() - 1);
  flies.normal.resize(flies.size());
  EXPECT_EQ(labels(40.0, &session), labels(40.0, nullptr)) << "after moving and dropping flies";

  // Digested in chunks side by side: the same for any thread count, and a
  // fly in a later chunk still counts.
  Swarm many;
  for (int i = 0; i < 100000; ++i)
    many.add(Vec3f(float(i % 97), float(i % 89), float(i)), Vec3f(0, 0, 1), 0.0f);
  const uint64_t one = fliesDigest(many, 1);
  EXPECT_EQ(fliesDigest(many, 2), one);
  EXPECT_EQ(fliesDigest(many, 0), one);
  many.normal[70000] = Vec3f(0, 1, 0);
  EXPECT_NE(fliesDigest(many, 2), one);
}
