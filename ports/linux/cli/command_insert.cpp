// revisit insert: integrate an OctoMap scan graph into a DynamicMap and report throughput.
#include "ports/linux/cli/command.hpp"

namespace revisit::cli {
namespace {

void declare(FlagSet& flags) {
  flags.add_required_string("graph", "OctoMap binary scan graph (.graph) to integrate");
  flags.add_required_double("res", "voxel size in metres", 0.001, 100.0);
  flags.add_required_double("max-range", "sensor max range in metres (beyond: free up to it)", 0.0,
                            1.0e4);
  flags.add_enum("preset", "default", {"default", "fast"},
                 "sensor model preset (thesis Table 4.1)");
  flags.add_int("max-blocks", 0, "block pool capacity (8^3 voxels each); 0 = from the graph", 0,
                1 << 26);
  flags.add_output_file("out", "", "write the map (.rvm)");
  flags.add_output_file("export-bt", "", "write an OctoMap .bt (opens in octovis)");
  flags.add_output_file("export-ply", "", "write occupied voxel centres as PLY");
  flags.add_bool("ascii-ply", false, "write the PLY as ASCII instead of binary");
}

int run(CommandContext& context) {
  return failure(context, "the dynamic map is not available yet");
}

}  // namespace

const Command& command_insert() {
  static const Command command{"insert", "integrate an OctoMap scan graph into a map", declare,
                               run};
  return command;
}

}  // namespace revisit::cli
