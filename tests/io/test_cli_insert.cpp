// End-to-end checks of `revisit insert` and the CLI conventions (exit codes, one-line errors,
// created folders, the "wrote" summary), running the real executable.
#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "cli_runner.hpp"
#include "graph_fixture.hpp"
#include "ports/linux/io/map_file_io.hpp"
#include "ports/linux/io/voxel_sets.hpp"

namespace revisit::io {
namespace {

using Outcome = ::revisit::test::CliOutcome;
using ::revisit::test::run_cli;

class CliInsert : public ::testing::Test {
 protected:
  void SetUp() override {
    graph_ = (dir_ / "small.graph").string();
    const std::vector<std::uint8_t> bytes = test::small_graph_bytes(3);
    std::ofstream(graph_, std::ios::binary)
        .write(reinterpret_cast<const char*>(bytes.data()),
               static_cast<std::streamsize>(bytes.size()));
  }

  ::revisit::test::TempDir tmp_{"revisit_cli_"};
  const std::filesystem::path& dir_ = tmp_.dir();
  std::string graph_;
};

TEST_F(CliInsert, HelpListsEveryCommandAndExitsZero) {
  const Outcome o = run_cli("--help");
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_NE(o.out.find("insert"), std::string::npos);
}

TEST_F(CliInsert, VersionPrintsTheProjectVersionAndExitsZero) {
  const Outcome o = run_cli("--version");
  EXPECT_EQ(o.exit_code, 0);
  EXPECT_EQ(o.out, std::string("revisit ") + REVISIT_PROJECT_VERSION + "\n");
}

TEST_F(CliInsert, CommandHelpListsEveryFlagWithItsDefault) {
  const Outcome o = run_cli("insert --help");
  EXPECT_EQ(o.exit_code, 0);
  for (const char* flag :
       {"--graph", "--res", "--max-range", "--preset default|fast", "(default: default)",
        "--max-blocks", "--out", "--export-bt", "--export-ply"}) {
    EXPECT_NE(o.out.find(flag), std::string::npos) << flag;
  }
}

TEST_F(CliInsert, IntegratesAGraphAndWritesExportsIntoNewFolders) {
  const std::string bt = (dir_ / "new" / "map.bt").string();
  const std::string ply = (dir_ / "other" / "occupied.ply").string();
  const Outcome o = run_cli("insert --graph " + graph_ + " --res 0.1 --max-range 5 --export-bt " +
                            bt + " --export-ply " + ply);
  ASSERT_EQ(o.exit_code, 0) << o.out;
  EXPECT_NE(o.out.find("3 scans, 9 points"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("scans/s"), std::string::npos);
  EXPECT_NE(o.out.find("known voxels:"), std::string::npos);
  EXPECT_NE(o.out.find("memory:"), std::string::npos);
  EXPECT_NE(o.out.find("wrote " + bt), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("wrote " + ply), std::string::npos) << o.out;
  octomap::OcTree tree(0.1);
  EXPECT_TRUE(tree.readBinary(bt));
  EXPECT_GT(tree.getNumLeafNodes(), 0u);
  EXPECT_TRUE(std::filesystem::exists(ply));
}

// OctoMap's own graph2tree (octomap-tools) integrates the same graph with the same model and
// writes the same pruned maximum-likelihood tree: the files must be identical.
TEST_F(CliInsert, ExportedBtIsByteIdenticalToGraph2tree) {
  const char* graph2tree = "/usr/bin/graph2tree";
  if (!std::filesystem::exists(graph2tree)) GTEST_SKIP() << "octomap-tools not installed";
  const std::string room = (dir_ / "room.graph").string();
  const std::vector<std::uint8_t> bytes = test::room_graph_bytes();
  std::ofstream(room, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  const std::string ours = (dir_ / "ours.bt").string();
  const std::string theirs = (dir_ / "theirs.bt").string();
  const Outcome o =
      run_cli("insert --graph " + room + " --res 0.1 --max-range 4 --export-bt " + ours);
  ASSERT_EQ(o.exit_code, 0) << o.out;
  const std::string command =
      std::string(graph2tree) + " -i " + room + " -o " + theirs + " -res 0.1 -m 4 >/dev/null 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  auto read_all = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  };
  const std::string a = read_all(ours), b = read_all(theirs);
  EXPECT_GT(a.size(), 100u);
  EXPECT_TRUE(a == b) << "revisit " << a.size() << " bytes, graph2tree " << b.size() << " bytes";
}

TEST_F(CliInsert, SavedRvmHoldsTheSameVoxelsAsTheBtExport) {
  const std::string rvm = (dir_ / "maps" / "small.rvm").string();
  const std::string bt = (dir_ / "small.bt").string();
  const Outcome o = run_cli("insert --graph " + graph_ + " --res 0.1 --max-range 5 --out " + rvm +
                            " --export-bt " + bt);
  ASSERT_EQ(o.exit_code, 0) << o.out;
  EXPECT_NE(o.out.find("wrote " + rvm), std::string::npos) << o.out;
  LoadedMap loaded;
  std::string error;
  ASSERT_TRUE(load_map_file(rvm, 0, &loaded, &error)) << error;
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(bt));
  const VoxelSets from_rvm = map_voxel_sets(loaded.map);
  const VoxelSets from_bt = octree_voxel_sets(tree);
  EXPECT_FALSE(from_rvm.free.empty());
  EXPECT_EQ(from_rvm.occupied, from_bt.occupied);
  EXPECT_EQ(from_rvm.free, from_bt.free);
}

TEST_F(CliInsert, BadFlagValuesExitTwoWithOneLineNamingTheFlag) {
  for (const std::string& args :
       {std::string("insert --graph g --res abc --max-range 5"),
        std::string("insert --graph g --res 0.1 --max-range nan"),
        std::string("insert --graph g --res 0.1 --max-range 5 --preset slow"),
        std::string("insert --graph g --res 0.1 --max-range 5 --bogus 1"),
        std::string("insert --graph g --res 0.1 --max-range"),
        std::string("insert --graph g --max-range 5")}) {
    const Outcome o = run_cli(args);
    EXPECT_EQ(o.exit_code, 2) << args << ": " << o.out;
    EXPECT_EQ(std::count(o.out.begin(), o.out.end(), '\n'), 1) << args << ": " << o.out;
    EXPECT_NE(o.out.find("--"), std::string::npos) << args;
  }
}

TEST_F(CliInsert, UnknownCommandExitsTwo) { EXPECT_EQ(run_cli("frobnicate").exit_code, 2); }

TEST_F(CliInsert, CorruptGraphFailsWithTheByteOffset) {
  std::vector<std::uint8_t> bytes = test::small_graph_bytes(3);
  test::put_u32(bytes, 4, 0x7FFFFFFFu);
  std::ofstream(graph_, std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
  const Outcome o = run_cli("insert --graph " + graph_ + " --res 0.1 --max-range 5");
  EXPECT_EQ(o.exit_code, 1) << o.out;
  EXPECT_NE(o.out.find("byte 4: node 0: point count 2147483647"), std::string::npos) << o.out;
}

TEST_F(CliInsert, FullBlockPoolIsReportedAndFails) {
  const Outcome o =
      run_cli("insert --graph " + graph_ + " --res 0.01 --max-range 5 --max-blocks 1");
  EXPECT_EQ(o.exit_code, 1) << o.out;
  EXPECT_NE(o.out.find("block pool is full"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("--max-blocks"), std::string::npos) << o.out;
}

}  // namespace
}  // namespace revisit::io
