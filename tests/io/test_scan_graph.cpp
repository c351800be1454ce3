#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "graph_fixture.hpp"
#include "ports/linux/io/scan_graph_reader.hpp"

namespace revisit::io {
namespace {

using test::put_f64;
using test::put_u32;
using test::small_graph_bytes;

// Offsets in small_graph_bytes(): node 0 starts at 4 with 2 points.
constexpr std::size_t kNode0 = 4;
constexpr std::size_t kNode0Pose = kNode0 + 4 + 2 * kGraphPointBytes;
constexpr std::size_t kNode1 = kNode0Pose + kGraphPoseBytes + 4;

bool read(const std::vector<std::uint8_t>& bytes, std::vector<Scan>* scans, GraphError* error) {
  return read_scan_graph_bytes(bytes.data(), bytes.size(), scans, error);
}

TEST(ScanGraph, ReadsAGraphWrittenByLiboctomap) {
  const std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  std::vector<Scan> scans;
  GraphError error;
  ASSERT_TRUE(read(bytes, &scans, &error)) << error.text();
  ASSERT_EQ(scans.size(), 3u);
  for (std::size_t i = 0; i < scans.size(); ++i) {
    EXPECT_EQ(scans[i].id, i);
    EXPECT_FLOAT_EQ(scans[i].origin[0], static_cast<float>(i));
    EXPECT_FLOAT_EQ(scans[i].origin[1], 2.0f);
    EXPECT_FLOAT_EQ(scans[i].origin[2], 3.0f);
    ASSERT_EQ(scans[i].point_count(), i + 2);
    for (std::size_t j = 0; j < scans[i].point_count(); ++j) {
      // Yaw 90 degrees maps sensor (x, y, z) to world (-y, x, z), then the translation.
      const float sx = 1.0f + static_cast<float>(j), sy = 0.5f * static_cast<float>(j),
                  sz = -static_cast<float>(j);
      EXPECT_NEAR(scans[i].points_xyz[3 * j + 0], static_cast<float>(i) - sy, 1e-5);
      EXPECT_NEAR(scans[i].points_xyz[3 * j + 1], 2.0f + sx, 1e-5);
      EXPECT_NEAR(scans[i].points_xyz[3 * j + 2], 3.0f + sz, 1e-5);
    }
  }
}

TEST(ScanGraph, FileReaderStreamsTheSameScansAsTheMemoryReader) {
  const std::vector<std::uint8_t> bytes = small_graph_bytes(4);
  const std::string path = (std::filesystem::temp_directory_path() /
                            ("revisit_graph_" + std::to_string(::getpid()) + ".graph"))
                               .string();
  {
    std::ofstream out(path, std::ios::binary);
    out.write(reinterpret_cast<const char*>(bytes.data()),
              static_cast<std::streamsize>(bytes.size()));
  }
  std::vector<Scan> expected;
  GraphError error;
  ASSERT_TRUE(read(bytes, &expected, &error));
  ScanGraphFile file;
  ASSERT_TRUE(file.open(path, &error)) << error.text();
  EXPECT_EQ(file.layout().node_count, 4u);
  EXPECT_EQ(file.layout().edge_count, 3u);
  EXPECT_EQ(file.layout().total_points, 2u + 3u + 4u + 5u);
  EXPECT_EQ(file.layout().max_points_per_node, 5u);
  Scan scan;
  std::size_t n = 0;
  while (file.next(&scan, &error)) {
    ASSERT_LT(n, expected.size());
    EXPECT_EQ(scan.points_xyz, expected[n].points_xyz);
    ++n;
  }
  EXPECT_TRUE(error.message.empty()) << error.text();
  EXPECT_EQ(n, 4u);
  std::remove(path.c_str());
}

TEST(ScanGraph, MissingFileIsAnError) {
  ScanGraphFile file;
  GraphError error;
  EXPECT_FALSE(file.open("/nonexistent/revisit.graph", &error));
  EXPECT_NE(error.message.find("cannot open"), std::string::npos);
}

TEST(ScanGraph, EmptyGraphIsValid) {
  std::vector<std::uint8_t> bytes(8, 0);  // 0 nodes, 0 edges
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_TRUE(read(bytes, &scans, &error)) << error.text();
  EXPECT_TRUE(scans.empty());
}

TEST(ScanGraph, EveryTruncationIsRejectedWithAnOffsetInsideTheFile) {
  const std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    std::vector<Scan> scans;
    GraphError error;
    EXPECT_FALSE(read_scan_graph_bytes(bytes.data(), size, &scans, &error)) << size;
    EXPECT_FALSE(error.message.empty()) << size;
    EXPECT_LE(error.offset, size) << size;
  }
}

TEST(ScanGraph, HugePointCountIsRejectedBeforeAnyAllocation) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_u32(bytes, kNode0, 0xFFFFFFFFu);
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_EQ(error.offset, kNode0);
  EXPECT_NE(error.message.find("node 0: point count 4294967295"), std::string::npos)
      << error.text();
}

TEST(ScanGraph, PointCountOffByOneIsRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_u32(bytes, kNode0, 3);  // one more than written: the walk lands inside the pose
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_FALSE(error.message.empty());
}

TEST(ScanGraph, HugeNodeCountIsRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_u32(bytes, 0, 100000000u);
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_EQ(error.offset, 0u);
  EXPECT_NE(error.message.find("node count 100000000"), std::string::npos) << error.text();
}

TEST(ScanGraph, WrongPointComponentCountIsRejectedAtItsOffset) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  const std::size_t point1 = kNode0 + 4 + kGraphPointBytes;
  put_u32(bytes, point1, 7);
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_EQ(error.offset, point1);
  EXPECT_NE(error.message.find("node 0 point 1: component count 7"), std::string::npos)
      << error.text();
}

TEST(ScanGraph, NonUnitQuaternionIsRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_f64(bytes, kNode0Pose + 28 + 4, 2.0);  // w = 2
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_NE(error.message.find("quaternion"), std::string::npos) << error.text();
}

TEST(ScanGraph, NonFinitePoseIsRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_f64(bytes, kNode1 + 4 + 3 * kGraphPointBytes + 4, std::nan(""));
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_NE(error.message.find("node 1 pose: non-finite"), std::string::npos) << error.text();
}

TEST(ScanGraph, CorruptEdgeCountIsRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  const std::size_t edges = bytes.size() - 4 - 2 * kGraphEdgeBytes;
  put_u32(bytes, edges, 1000);
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_EQ(error.offset, edges);
  EXPECT_NE(error.message.find("edge count 1000"), std::string::npos) << error.text();
}

TEST(ScanGraph, TrailingBytesAreRejected) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  bytes.push_back(0);
  std::vector<Scan> scans;
  GraphError error;
  EXPECT_FALSE(read(bytes, &scans, &error));
  EXPECT_NE(error.message.find("trailing"), std::string::npos) << error.text();
}

TEST(ScanGraph, NanPointsAreDeliveredForTheMapToReject) {
  std::vector<std::uint8_t> bytes = small_graph_bytes(3);
  put_f64(bytes, kNode0 + 4 + 4, std::nan(""));
  std::vector<Scan> scans;
  GraphError error;
  ASSERT_TRUE(read(bytes, &scans, &error)) << error.text();
  EXPECT_TRUE(std::isnan(scans[0].points_xyz[0]) || std::isnan(scans[0].points_xyz[1]));
}

}  // namespace
}  // namespace revisit::io
