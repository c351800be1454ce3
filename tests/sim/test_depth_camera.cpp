#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/depth_camera.hpp"
#include "ports/linux/sim/raycast.hpp"

namespace revisit::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;

World plane_world(double x) {
  World w;
  w.boxes.push_back(WorldBox{"plane", {x, -50, -50}, {x + 1, 50, 50}, false, 1.0, 1});
  w.reset_presence();
  return w;
}

double distance_to_nearest_box(const World& w, const Eigen::Vector3d& p) {
  double best = 1e9;
  for (const WorldBox& b : w.boxes)
    best = std::min(best, std::sqrt(squared_distance_to_box(p, b.min, b.max)));
  return best;
}

Eigen::Vector3d v(const hal::Vec3f& p) { return {p.x, p.y, p.z}; }

TEST(DepthCamera, RaysCoverTheConfiguredFieldOfView) {
  const World w = plane_world(3);
  DepthCameraConfig c;
  DepthCamera cam(w, c);
  ASSERT_EQ(cam.ray_directions().size(), 160u * 60u);
  double max_h = 0, max_v = 0;
  for (const Eigen::Vector3d& d : cam.ray_directions()) {
    EXPECT_NEAR(d.norm(), 1.0, 1e-12);
    EXPECT_GT(d.x(), 0.0);
    max_h = std::max(max_h, std::fabs(std::atan2(d.y(), d.x())));
    max_v = std::max(max_v, std::fabs(std::atan2(d.z(), d.x())));
  }
  EXPECT_LT(max_h, 57.5 * kPi / 180);
  EXPECT_GT(max_h, 56.5 * kPi / 180);
  EXPECT_LT(max_v, 30.0 * kPi / 180);
  EXPECT_GT(max_v, 29.0 * kPi / 180);
  EXPECT_EQ(cam.info().max_points(), 160u * 60u);
  // First ray is the top-left pixel: looking left (+y) and up (+z).
  EXPECT_GT(cam.ray_directions().front().y(), 0);
  EXPECT_GT(cam.ray_directions().front().z(), 0);
}

TEST(DepthCamera, NoiselessPointsLieExactlyOnSurfaces) {
  WorldParseResult r = load_world("apartment");
  ASSERT_TRUE(r.ok);
  DepthCameraConfig c;
  c.width_px = 80;
  c.height_px = 30;
  DepthCamera cam(r.world, c);
  std::vector<hal::Vec3f> pts(cam.info().max_points());
  hal::Scan scan;
  for (double yaw : {0.0, 1.0, 2.5, -2.0}) {
    ASSERT_EQ(cam.capture_at(hal::Pose{{0.f, 0.f, 1.f}, static_cast<float>(yaw)}, pts.data(),
                             pts.size(), &scan),
              Status::kOk);
    EXPECT_EQ(scan.count, pts.size());
    std::size_t hits = 0;
    for (std::size_t i = 0; i < scan.count; ++i) {
      const Eigen::Vector3d p = v(pts[i]);
      if ((p - Eigen::Vector3d(0, 0, 1)).norm() > 7.0) continue;  // a miss
      ++hits;
      EXPECT_LT(distance_to_nearest_box(r.world, p), 1e-5);  // on (float-rounded) a surface
    }
    EXPECT_EQ(hits + scan.misses, scan.count);
    EXPECT_GT(hits, scan.count / 2);
  }
}

TEST(DepthCamera, PointsAgreeWithIndependentRayCastsFromThePose) {
  const World w = plane_world(2.5);
  DepthCamera cam(w, DepthCameraConfig{});
  std::vector<hal::Vec3f> pts(cam.info().max_points());
  hal::Scan scan;
  const hal::Pose pose{{0.3f, -0.2f, 1.1f}, 0.4f};
  ASSERT_EQ(cam.capture_at(pose, pts.data(), pts.size(), &scan), Status::kOk);
  const Eigen::Vector3d o(0.3f, -0.2f, 1.1f);
  for (std::size_t i = 0; i < scan.count; ++i) {
    const Eigen::Vector3d& d = cam.ray_directions()[i];
    const double yaw = 0.4f;
    const Eigen::Vector3d dw(std::cos(yaw) * d.x() - std::sin(yaw) * d.y(),
                             std::sin(yaw) * d.x() + std::cos(yaw) * d.y(), d.z());
    const RayHit h = cast_ray(w, o, dw, 7.0);
    const Eigen::Vector3d expected =
        h.hit ? Eigen::Vector3d(o + h.t * dw) : Eigen::Vector3d(o + 14.0 * dw);
    EXPECT_LT((v(pts[i]) - expected).norm(), 1e-5) << i;
  }
  EXPECT_FLOAT_EQ(scan.origin.x, 0.3f);
  EXPECT_FLOAT_EQ(scan.max_range_m, 7.0f);
}

TEST(DepthCamera, MissesArePlacedAtTwiceMaxRangeAndCounted) {
  World empty;
  DepthCameraConfig c;
  c.width_px = 8;
  c.height_px = 4;
  DepthCamera cam(empty, c);
  std::vector<hal::Vec3f> pts(32);
  hal::Scan scan;
  ASSERT_EQ(cam.capture_at(hal::Pose{}, pts.data(), pts.size(), &scan), Status::kOk);
  EXPECT_EQ(scan.misses, 32u);
  for (const hal::Vec3f& p : pts) EXPECT_NEAR(v(p).norm(), hal::kMissRangeFactor * 7.0, 1e-4);
}

TEST(DepthCamera, TooSmallBufferIsReportedNotOverrun) {
  const World w = plane_world(2);
  DepthCameraConfig c;
  c.width_px = 8;
  c.height_px = 4;
  DepthCamera cam(w, c);
  std::vector<hal::Vec3f> pts(11, hal::Vec3f{-1, -1, -1});
  hal::Scan scan;
  EXPECT_EQ(cam.capture_at(hal::Pose{}, pts.data(), 10, &scan), Status::kCapacity);
  EXPECT_EQ(scan.count, 10u);
  EXPECT_EQ(pts[10].x, -1.0f);
}

TEST(DepthCamera, CaptureUsesThePoseSourceAndRejectsBadPoses) {
  const World w = plane_world(2);
  DepthCamera unattached(w, DepthCameraConfig{});
  hal::Vec3f p[1];
  hal::Scan scan;
  EXPECT_EQ(unattached.capture(p, 1, &scan), Status::kNotInitialised);
  EXPECT_EQ(unattached.capture_at(hal::Pose{{NAN, 0, 0}, 0}, p, 1, &scan),
            Status::kInvalidArgument);
}

// Sensor noise: per point, along the ray, sigma = ratio * voxel; mean zero.
TEST(DepthCamera, SensorNoiseHasTheConfiguredSigmaAlongTheRay) {
  const World w = plane_world(3);
  DepthCameraConfig c;
  c.sensor_noise_ratio = 0.5;
  c.voxel_size_m = 0.1;
  DepthCamera cam(w, c);
  std::vector<hal::Vec3f> pts(cam.info().max_points());
  hal::Scan scan;
  double sum = 0, sum2 = 0;
  std::size_t n = 0;
  for (int s = 0; s < 10; ++s) {
    ASSERT_EQ(cam.capture_at(hal::Pose{}, pts.data(), pts.size(), &scan), Status::kOk);
    for (std::size_t i = 0; i < scan.count; ++i) {
      const Eigen::Vector3d& d = cam.ray_directions()[i];
      const double true_range = 3.0 / d.x();
      if (true_range > 6.5) continue;  // keep away from the max-range cut
      const double e = v(pts[i]).norm() - true_range;
      // The error is along the ray: the point stays on the ray.
      EXPECT_LT((v(pts[i]) - v(pts[i]).norm() * d).norm(), 1e-5);
      sum += e;
      sum2 += e * e;
      ++n;
    }
  }
  ASSERT_GT(n, 50000u);
  const double mean = sum / n;
  const double sigma = std::sqrt(sum2 / n - mean * mean);
  EXPECT_NEAR(mean, 0.0, 5 * 0.05 / std::sqrt(double(n)) + 1e-6);
  EXPECT_NEAR(sigma, 0.05, 0.05 * 0.02);
}

// Localisation noise: one offset per scan shared by every point; sigma = ratio * voxel per axis.
TEST(DepthCamera, LocalisationNoiseIsOneGaussianOffsetPerScan) {
  const World w = plane_world(3);
  DepthCameraConfig c;
  c.width_px = 6;
  c.height_px = 4;
  c.localisation_noise_ratio = 1.0;
  DepthCamera cam(w, c);
  hal::Vec3f pts[24];
  hal::Scan scan;
  double sum = 0, sum2 = 0;
  constexpr int kScans = 5000;
  for (int s = 0; s < kScans; ++s) {
    ASSERT_EQ(cam.capture_at(hal::Pose{}, pts, 24, &scan), Status::kOk);
    const Eigen::Vector3d offset = cam.last_truth().true_position;  // nominal pose is the origin
    // The plane is x = 3: a sensor displaced by offset sees it at x = 3 - offset.x, for every
    // point.
    for (const hal::Vec3f& p : pts) EXPECT_NEAR(p.x, 3.0 - offset.x(), 1e-5);
    sum += offset.y();
    sum2 += offset.y() * offset.y();
  }
  EXPECT_NEAR(sum / kScans, 0.0, 5 * 0.1 / std::sqrt(double(kScans)));
  EXPECT_NEAR(std::sqrt(sum2 / kScans), 0.1, 0.1 * 0.05);  // 5 standard errors
}

TEST(DepthCamera, YawNoiseRotatesTheTrueHeadingOnly) {
  const World w = plane_world(3);
  DepthCameraConfig c;
  c.width_px = 4;
  c.height_px = 2;
  c.localisation_yaw_noise_deg = 2.0;
  DepthCamera cam(w, c);
  hal::Vec3f pts[8];
  hal::Scan scan;
  double sum2 = 0;
  constexpr int kScans = 5000;
  for (int s = 0; s < kScans; ++s) {
    cam.capture_at(hal::Pose{{0, 0, 0}, 0.5f}, pts, 8, &scan);
    const double e = cam.last_truth().true_yaw_rad - 0.5f;
    sum2 += e * e;
    EXPECT_EQ(cam.last_truth().true_position, Eigen::Vector3d::Zero());
    EXPECT_FLOAT_EQ(scan.yaw_rad, 0.5f);
  }
  EXPECT_NEAR(std::sqrt(sum2 / kScans) * 180 / kPi, 2.0, 2.0 * 0.05);  // 5 standard errors
}

TEST(DepthCamera, SameSeedSameScanDifferentSeedDifferentScan) {
  const World w = plane_world(3);
  DepthCameraConfig c;
  c.width_px = 16;
  c.height_px = 8;
  c.sensor_noise_ratio = 1.0;
  c.localisation_noise_ratio = 1.0;
  DepthCamera a(w, c), b(w, c);
  c.noise_seed = 2;
  DepthCamera other(w, c);
  hal::Vec3f pa[128], pb[128], po[128];
  hal::Scan s;
  a.capture_at(hal::Pose{}, pa, 128, &s);
  b.capture_at(hal::Pose{}, pb, 128, &s);
  other.capture_at(hal::Pose{}, po, 128, &s);
  int same = 0, differ = 0;
  for (int i = 0; i < 128; ++i) {
    same += (pa[i].x == pb[i].x && pa[i].y == pb[i].y && pa[i].z == pb[i].z) ? 1 : 0;
    differ += pa[i].x != po[i].x ? 1 : 0;
  }
  EXPECT_EQ(same, 128);
  EXPECT_GT(differ, 120);
}

}  // namespace
}  // namespace revisit::sim

namespace revisit::sim {
namespace {

TEST(DepthCamera, RegionOfInterestKeepsTheFullCamerasRaysInsideIt) {
  const World w = plane_world(3);
  DepthCameraConfig full_config;
  DepthCameraConfig crop_config;
  crop_config.roi_max_tan_h = 0.3;
  crop_config.roi_max_tan_v = 0.2;
  DepthCamera full(w, full_config);
  DepthCamera crop(w, crop_config);
  std::vector<Eigen::Vector3d> expected;
  for (const Eigen::Vector3d& d : full.ray_directions()) {
    if (std::fabs(d.y() / d.x()) <= 0.3 && std::fabs(d.z() / d.x()) <= 0.2) expected.push_back(d);
  }
  ASSERT_FALSE(expected.empty());
  ASSERT_EQ(crop.ray_directions().size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_LT((crop.ray_directions()[i] - expected[i]).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace revisit::sim
