// Volume: normalisation, window geometry, sampling agreeing with OpenVDB's
// own sampler, iso-value units.
#include <openvdb/tools/Interpolation.h>

#include "test_support.h"
#include "volume/phantom.h"
#include "volume/volume.h"
#include "volume/volume_grid.h"

using namespace vf;

namespace {
VoxelData ramp(size_t nx, size_t ny, size_t nz, Vec3d spacing) {
  VoxelData v;
  v.dims = {nx, ny, nz};
  v.spacing = spacing;
  v.type = ScalarType::UInt8;
  v.values.resize(nx * ny * nz);
  for (size_t k = 0; k < nz; ++k)
    for (size_t j = 0; j < ny; ++j)
      for (size_t i = 0; i < nx; ++i) v.values[i + nx * (j + ny * k)] = float((i * 7 + j * 3 + k * 11) % 256);
  v.source = "ramp";
  return v;
}
}  // namespace

TEST(Volume, NormalisesOverTheFormatRange) {
  Volume vol(ramp(8, 8, 8, Vec3d(1.0)));
  EXPECT_DOUBLE_EQ(vol.formatRange()[0], 0.0);
  EXPECT_DOUBLE_EQ(vol.formatRange()[1], 255.0);
  EXPECT_NEAR(vol.value(vol.indexToWindow(Vec3d(3, 2, 1))), (3 * 7 + 2 * 3 + 11) / 255.0, 1e-6);
  EXPECT_DOUBLE_EQ(vol.toNormalised(51), 0.2);
  EXPECT_DOUBLE_EQ(vol.isoNormalised(IsoValue::parse("20%")), 0.2);
  EXPECT_DOUBLE_EQ(vol.isoNormalised(IsoValue::parse("0.2 normalised")), 0.2);
  EXPECT_DOUBLE_EQ(vol.isoNormalised(IsoValue::parse("51")), 0.2);
}

TEST(Volume, WindowScalesNonIsotropicVoxelsUniformly) {
  Volume vol(ramp(11, 21, 5, Vec3d(2.0, 1.0, 5.0)));
  // Extents 20, 20, 20 physical: all axes span 0..1.
  EXPECT_NEAR(vol.windowExtent()[0], 1.0, 1e-12);
  EXPECT_NEAR(vol.windowExtent()[1], 1.0, 1e-12);
  EXPECT_NEAR(vol.windowExtent()[2], 1.0, 1e-12);
  EXPECT_NEAR(vol.voxelInWindow()[2], 0.25, 1e-12);
  Volume flat(ramp(11, 11, 3, Vec3d(1.0)));
  EXPECT_NEAR(flat.windowExtent()[2], 0.2, 1e-12);
}

TEST(Volume, SamplingMatchesOpenVdbSampler) {
  Volume vol(ramp(9, 7, 6, Vec3d(1.0, 1.5, 2.0)));
  auto grid = volumeGrid(vol);
  openvdb::tools::GridSampler<openvdb::FloatGrid, openvdb::tools::BoxSampler> sampler(*grid);
  for (double x = 0.2; x < 7.5; x += 0.73)
    for (double y = 0.1; y < 5.5; y += 0.61)
      for (double z = 0.3; z < 4.5; z += 0.57) {
        Vec3d ijk(x, y, z);
        EXPECT_NEAR(vol.valueIndex(x, y, z), sampler.isSample(ijk), 1e-5);
        // The grid's transform maps index to world with the spacing.
        Vec3d world = grid->indexToWorld(ijk);
        EXPECT_NEAR(world[1], y * 1.5, 1e-9);
      }
}

TEST(Volume, SafeOutsideTheGrid) {
  Volume vol(ramp(4, 4, 4, Vec3d(1.0)));
  EXPECT_FLOAT_EQ(vol.value(Vec3d(-5, -5, -5)), vol.value(Vec3d(0, 0, 0)));
  EXPECT_FLOAT_EQ(vol.value(Vec3d(9, 9, 9)), vol.value(vol.windowExtent()));
  Vec3d g = vol.gradient(Vec3d(50, 50, 50));
  EXPECT_TRUE(std::isfinite(g[0]) && std::isfinite(g[1]) && std::isfinite(g[2]));
}

TEST(Volume, GradientPointsUpTheSphere) {
  Volume vol(makePhantom(PhantomShape::Sphere, 48));
  // Inside is bright, so the gradient points inwards and -g outwards.
  Vec3d p(0.5 + 0.35, 0.5, 0.5);
  Vec3d g = vol.gradient(p);
  EXPECT_LT(g[0], 0.0);
  EXPECT_NEAR(std::abs(g[1]) + std::abs(g[2]), 0.0, 1e-3 * g.length());
}

TEST(Volume, IsoOutsideTheDataRangeIsRejected) {
  Volume vol(ramp(4, 4, 4, Vec3d(1.0)));
  test::expectBadInput([&] { vol.checkedIso(IsoValue::parse("300"), "scene.toml:3"); },
                       {"scene.toml:3", "outside the data range"});
  test::expectBadInput([] { IsoValue::parse("fifty"); }, {"fifty", "not a number"});
}

TEST(Volume, WorldPositionsGoThroughTheFileTransform) {
  VoxelData d = ramp(6, 5, 4, Vec3d(2.0, 1.0, 3.0));
  d.origin = Vec3d(10, 20, 30);
  d.direction = openvdb::math::Mat3d(1, 0, 0, 0, -1, 0, 0, 0, -1);  // y and z flipped, as LIDC2.mha
  Volume vol(std::move(d));
  const Vec3d ijk(2.5, 1.25, 2.0);
  const Vec3d world(10 + 2.5 * 2.0, 20 - 1.25 * 1.0, 30 - 2.0 * 3.0);
  EXPECT_NEAR((vol.windowToWorld(vol.indexToWindow(ijk)) - world).length(), 0.0, 1e-9);
  EXPECT_FLOAT_EQ(vol.valueAtWorld(world), vol.valueIndex(ijk[0], ijk[1], ijk[2]));
}

TEST(Volume, PatientRotationConvertsTheFileSpaceToLps) {
  VoxelData d = ramp(4, 4, 4, Vec3d(1.0));
  d.space = "RAS";  // NIfTI: +x right, +y anterior
  Volume ras(std::move(d));
  // Index +x points to the subject's right in RAS, which is -x in LPS.
  const Vec3d x = ras.patientRotation() * Vec3d(1, 0, 0);
  const Vec3d y = ras.patientRotation() * Vec3d(0, 1, 0);
  EXPECT_NEAR(x[0], -1.0, 1e-12);
  EXPECT_NEAR(y[1], -1.0, 1e-12);
  EXPECT_NEAR((ras.patientRotation() * Vec3d(0, 0, 1))[2], 1.0, 1e-12);
  Volume lps(ramp(4, 4, 4, Vec3d(1.0)));
  EXPECT_NEAR((lps.patientRotation() * Vec3d(1, 0, 0))[0], 1.0, 1e-12);
}
