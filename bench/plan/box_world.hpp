#pragma once
// The planner benchmark's world: a 20 x 12 x 3 m building of axis-aligned boxes, and the exact
// collision function both planners use (a cube robot swept along a segment, i.e. the segment
// against every box grown by the robot's half size).
#include <vector>

namespace revisit::bench {

struct Box {
  double min[3];
  double max[3];
};

class BoxWorld {
 public:
  BoxWorld();

  // Robot: an axis-aligned cube of this half size.
  static constexpr double kRobotHalf_m = 0.3;
  static constexpr double kSize_m[3] = {20.0, 12.0, 3.0};

  // True when the swept cube from a to b touches no box (a and b inside the bounds).
  bool segment_free(const double a[3], const double b[3]) const;
  bool point_free(const double p[3]) const { return segment_free(p, p); }

  const std::vector<Box>& boxes() const { return boxes_; }  // as built, not grown
  // Planning bounds: the building shrunk by the robot's half size.
  void bounds(double lo[3], double hi[3]) const;

 private:
  std::vector<Box> boxes_;
  std::vector<Box> grown_;
};

}  // namespace revisit::bench
