// `conformod render` (and the picture options of `conformod module`) on the real scans, run as a user would.

#include <gtest/gtest.h>

#include <filesystem>

#include "conformod/render/image.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using conformod::RgbaImage;
using conformod::test::meshPath;
using conformod::test::runCli;
using conformod::test::scratchDir;

namespace {

struct Counts {
  double inked = 0;      ///< fraction of non-white pixels
  double checkerDark = 0;  ///< fraction of bluish (dark checker) pixels
  double isoRed = 0;     ///< fraction of red (first iso-line function) pixels
};

Counts countPixels(const RgbaImage& image) {
  long long inked = 0, dark = 0, red = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = image.pixel(x, y);
      if (p[0] < 250 || p[1] < 250 || p[2] < 250) ++inked;
      if (p[2] > p[0] + 35) ++dark;
      if (p[0] > p[1] + 90 && p[0] > p[2] + 90) ++red;
    }
  const double n = static_cast<double>(image.width) * image.height;
  return {inked / n, dark / n, red / n};
}

}  // namespace

TEST(RenderCli, QuadrilateralFaceIsDrawnWithCheckerboardAndIsoLines) {
  REQUIRE_MESH_DIR();
  const std::string out = scratchDir("render-quad") + "/face.png";
  const auto r = runCli({"render", meshPath("disk_face_bff.obj"), "--png", out, "--width", "400", "--iso", "6"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("wrote"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("quadrilateral"), std::string::npos) << r.out;
  const RgbaImage image = conformod::readPng(out);
  EXPECT_EQ(image.width, 400);
  EXPECT_GT(image.height, 300);
  EXPECT_LT(image.height, 2 * 400 + 100);
  const Counts c = countPixels(image);
  EXPECT_GT(c.inked, 0.4);
  EXPECT_GT(c.checkerDark, 0.1);
  EXPECT_GT(c.isoRed, 0.003);
}

TEST(RenderCli, AnnulusFaceWithAnUpAxis) {
  REQUIRE_MESH_DIR();
  const std::string dir = scratchDir("render-annulus");
  const auto r = runCli({"render", meshPath("annulus_face_sophie_mouth_choi.obj"), "--png", dir + "/sophie.png",
                         "--width", "300", "--up", "-x"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  EXPECT_NE(r.out.find("annulus"), std::string::npos) << r.out;
  const RgbaImage image = conformod::readPng(dir + "/sophie.png");
  EXPECT_EQ(image.width, 300);
  const Counts c = countPixels(image);
  EXPECT_GT(c.inked, 0.4);
  EXPECT_GT(c.checkerDark, 0.1);
  EXPECT_EQ(c.isoRed, 0);  // no --iso: no iso-lines
  // Same command, same pixels.
  const auto again = runCli({"render", meshPath("annulus_face_sophie_mouth_choi.obj"), "--png", dir + "/again.png",
                             "--width", "300", "--up", "-x"});
  ASSERT_EQ(again.exitCode, 0) << again.err;
  EXPECT_EQ(conformod::readPng(dir + "/again.png").rgba, image.rgba);
}

TEST(RenderCli, CircleDomainWithPolarIsoLines) {
  REQUIRE_MESH_DIR();
  const std::string dir = scratchDir("render-circles");
  for (int iso : {0, 8}) {
    const std::string out = dir + "/mask" + std::to_string(iso) + ".png";
    const auto r = runCli({"render", meshPath("multi4_face_mask_eyes_mouth_choi.obj"), "--png", out, "--width", "300",
                           "--iso", std::to_string(iso)});
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(r.err, "");  // no "--iso does nothing" warning any more
    EXPECT_NE(r.out.find("circle domain"), std::string::npos) << r.out;
    const Counts c = countPixels(conformod::readPng(out));
    EXPECT_GT(c.inked, 0.3);
    EXPECT_GT(c.checkerDark, 0.05);
    if (iso == 0) EXPECT_EQ(c.isoRed, 0);
    else EXPECT_GT(c.isoRed, 0.002);
  }
}

TEST(RenderCli, FailuresHaveExitCodesAndLeaveNoFile) {
  REQUIRE_MESH_DIR();
  const std::string dir = scratchDir("render-fail");
  const std::string disk = meshPath("disk_face_dense_gpp.obj");
  EXPECT_EQ(runCli({"render", disk, "--png", dir + "/a.png", "--width", "5"}).exitCode, 2);
  EXPECT_EQ(runCli({"render", disk, "--png", dir + "/a.png", "--up", "sideways"}).exitCode, 2);
  EXPECT_EQ(runCli({"render", disk, "--png", dir + "/a.png", "--corners", "1,2,3"}).exitCode, 2);
  EXPECT_EQ(runCli({"render", disk}).exitCode, 2);  // --png is required
  EXPECT_EQ(runCli({"render", dir + "/missing.obj", "--png", dir + "/a.png"}).exitCode, 3);
  const auto closed = runCli({"render", meshPath("closed_maxplanck_head_gpp.off"), "--png", dir + "/a.png"});
  EXPECT_EQ(closed.exitCode, 4) << closed.err;
  const auto unwritable = runCli({"render", disk, "--png", dir + "/no/such/dir/a.png", "--width", "64"});
  EXPECT_EQ(unwritable.exitCode, 3) << unwritable.err;
  EXPECT_EQ(std::count(unwritable.err.begin(), unwritable.err.end(), '\n'), 1) << unwritable.err;
  EXPECT_TRUE(fs::is_empty(dir));
}

TEST(RenderCli, ModulePicturesOfThePlanarImage) {
  REQUIRE_MESH_DIR();
  const std::string dir = scratchDir("module-pictures");
  const auto r = runCli({"module", meshPath("annulus_face_sophie_mouth_choi.obj"), "--png", dir + "/map.png", "--svg",
                         dir + "/map.svg", "--width", "500"});
  ASSERT_EQ(r.exitCode, 0) << r.err;
  const RgbaImage image = conformod::readPng(dir + "/map.png");
  EXPECT_EQ(image.width, 500);
  EXPECT_GT(countPixels(image).inked, 0.3);
  ASSERT_TRUE(fs::exists(dir + "/map.svg"));
  EXPECT_GT(fs::file_size(dir + "/map.svg"), 1000u);
}
