#pragma once

namespace revisit::hal {

// A point or vector in metres, world frame (x forward/east, y left/north, z up) unless a
// comment says otherwise. Plain data so that it can live in caller buffers and static arrays.
struct Vec3f {
  float x = 0.0f;
  float y = 0.0f;
  float z = 0.0f;
};

// A drone pose: position plus heading. Roll and pitch are not commanded; the camera is level.
// yaw_rad is counter-clockwise about +z from +x, in (-pi, pi].
struct Pose {
  Vec3f position;
  float yaw_rad = 0.0f;
};

}  // namespace revisit::hal
