#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "ports/linux/sim/builtin_worlds.hpp"
#include "ports/linux/sim/raycast.hpp"

namespace revisit::sim {
namespace {

const char* const kExplorationWorlds[] = {"empty-room", "empty-room-dynamic",
                                          "four-rooms", "four-rooms-dynamic",
                                          "apartment",  "apartment-dynamic"};

World load(const std::string& name) {
  WorldParseResult r = load_world(name);
  EXPECT_TRUE(r.ok) << name << ": " << (r.errors.empty() ? "" : r.errors[0].text());
  return r.world;
}

TEST(BuiltinWorlds, AllExpectedWorldsExistAndParse) {
  std::set<std::string> names;
  for (const BuiltinWorld& w : builtin_worlds()) {
    names.insert(w.name);
    EXPECT_TRUE(parse_world(w.text, w.name).ok) << w.name;
  }
  for (const char* n : kExplorationWorlds) EXPECT_TRUE(names.count(n)) << n;
  EXPECT_TRUE(names.count("mapping-wall"));
  for (const std::string& n : names) EXPECT_EQ(load(n).name, n);
}

TEST(BuiltinWorlds, MissingFileIsOneErrorNamingThePath) {
  const WorldParseResult r = load_world("/nonexistent/x.world");
  EXPECT_FALSE(r.ok);
  ASSERT_EQ(r.errors.size(), 1u);
  EXPECT_EQ(r.errors[0].file, "/nonexistent/x.world");
  // About the whole file: no line number.
  EXPECT_EQ(r.errors[0].text().rfind("/nonexistent/x.world: cannot read world file", 0), 0u)
      << r.errors[0].text();
}

TEST(BuiltinWorlds, DynamicVariantIsTheBasePlusThreeDynamicBoxes) {
  for (const std::string base : {"empty-room", "four-rooms", "apartment"}) {
    const World a = load(base);
    const World b = load(base + "-dynamic");
    EXPECT_EQ(a.dynamic_count(), 0u) << base;
    ASSERT_EQ(b.boxes.size(), a.boxes.size() + 3) << base;
    EXPECT_EQ(b.dynamic_count(), 3u);
    for (std::size_t i = 0; i < a.boxes.size(); ++i) {
      EXPECT_EQ(a.boxes[i].name, b.boxes[i].name);
      EXPECT_EQ(a.boxes[i].min, b.boxes[i].min);
      EXPECT_EQ(a.boxes[i].max, b.boxes[i].max);
    }
    for (std::size_t i = a.boxes.size(); i < b.boxes.size(); ++i) {
      EXPECT_DOUBLE_EQ(b.boxes[i].presence, 0.5);
    }
    EXPECT_EQ(a.regions.size(), b.regions.size());
    EXPECT_EQ(a.home, b.home);
  }
}

// Fig. 4.8: the objects are in the leftmost room / corner (smallest x of the world).
TEST(BuiltinWorlds, DynamicBoxesLieInsideTheLeftmostRegion) {
  for (const std::string name : {"empty-room-dynamic", "four-rooms-dynamic", "apartment-dynamic"}) {
    const World w = load(name);
    const WorldRegion* leftmost = &w.regions[0];
    for (const WorldRegion& r : w.regions) {
      if (r.min.x() + r.max.x() < leftmost->min.x() + leftmost->max.x()) leftmost = &r;
    }
    for (const WorldBox& b : w.boxes) {
      if (!b.dynamic) continue;
      EXPECT_TRUE((b.min.array() >= leftmost->min.array()).all() &&
                  (b.max.array() <= leftmost->max.array()).all())
          << name << " " << b.name << " outside " << leftmost->name;
    }
  }
}

TEST(BuiltinWorlds, HomeIsAtTheThesisPoseWithRoomForTheDrone) {
  for (const char* name : kExplorationWorlds) {
    const World w = load(name);
    EXPECT_EQ(w.home, Eigen::Vector3d(0, 0, 1)) << name;
    for (const WorldBox& b : w.boxes) {
      EXPECT_GT(std::sqrt(squared_distance_to_box(w.home, b.min, b.max)), 0.5) << name << b.name;
    }
  }
}

// Every ray from home ends on a surface: walls, floor and ceiling close the world.
TEST(BuiltinWorlds, ExplorationWorldsAreClosed) {
  for (const char* name : kExplorationWorlds) {
    const World w = load(name);
    for (int i = 0; i < 2000; ++i) {
      const double z = -1.0 + 2.0 * (i + 0.5) / 2000.0;  // spiral over the sphere
      const double phi = i * 2.39996322972865332;
      const double r = std::sqrt(1.0 - z * z);
      const Eigen::Vector3d dir(r * std::cos(phi), r * std::sin(phi), z);
      EXPECT_TRUE(cast_ray(w, w.home, dir, 40.0).hit) << name << " ray " << i;
    }
  }
}

TEST(BuiltinWorlds, RegionCentresAreFreeSpace) {
  for (const char* name : kExplorationWorlds) {
    const World w = load(name);
    EXPECT_GE(w.regions.size(), 4u) << name;
    for (const WorldRegion& r : w.regions) {
      EXPECT_FALSE(w.occupied(0.5 * (r.min + r.max))) << name << " " << r.name;
    }
  }
}

TEST(BuiltinWorlds, FourRoomsOuterRoomsAreCongruent) {
  const World w = load("four-rooms");
  ASSERT_EQ(w.regions.size(), 5u);
  const int centre = w.find_region("centre");
  ASSERT_GE(centre, 0);
  const Eigen::Vector3d c_size = w.regions[centre].max - w.regions[centre].min;
  double volume = -1.0;
  for (const char* room : {"east", "north", "west", "south"}) {
    const int i = w.find_region(room);
    ASSERT_GE(i, 0) << room;
    const Eigen::Vector3d s = w.regions[i].max - w.regions[i].min;
    if (volume < 0) volume = s.prod();
    EXPECT_NEAR(s.prod(), volume, 1e-9) << room;
    EXPECT_GT(s.prod(), c_size.prod());  // the centre room is the small one
  }
}

TEST(BuiltinWorlds, MappingWallIsOneByTenByTenVoxels) {
  const World w = load("mapping-wall");
  const int i = w.find_box("wall");
  ASSERT_GE(i, 0);
  const Eigen::Vector3d size = w.boxes[i].max - w.boxes[i].min;
  EXPECT_NEAR(size.x(), 0.1, 1e-9);
  EXPECT_NEAR(size.y(), 1.0, 1e-9);
  EXPECT_NEAR(size.z(), 1.0, 1e-9);
  EXPECT_TRUE(w.boxes[i].dynamic);
  EXPECT_EQ(w.home, Eigen::Vector3d::Zero());
  // The background wall is behind it, farther from the sensor.
  const int bg = w.find_box("background");
  ASSERT_GE(bg, 0);
  EXPECT_GT(w.boxes[bg].min.x(), w.boxes[i].max.x() + 0.3);
}

}  // namespace
}  // namespace revisit::sim

namespace revisit::sim {
namespace {

TEST(BuiltinWorlds, DynamicObjectsAreSeparateAndRestOnTheFloor) {
  for (const std::string name : {"empty-room-dynamic", "four-rooms-dynamic", "apartment-dynamic"}) {
    const World w = load(name);
    std::vector<const WorldBox*> objects;
    for (const WorldBox& b : w.boxes) {
      if (b.dynamic) objects.push_back(&b);
    }
    for (std::size_t i = 0; i < objects.size(); ++i) {
      for (std::size_t j = i + 1; j < objects.size(); ++j) {
        const Eigen::Vector3d overlap =
            objects[i]->max.cwiseMin(objects[j]->max) - objects[i]->min.cwiseMax(objects[j]->min);
        EXPECT_FALSE((overlap.array() > 0).all())
            << name << " " << objects[i]->name << " " << objects[j]->name;
      }
      // Stands on the floor: the voxel below its base is occupied by the floor slab.
      World statics = w;
      for (std::size_t k = 0; k < statics.boxes.size(); ++k) {
        statics.present[k] = statics.boxes[k].dynamic ? 0 : 1;
      }
      const Eigen::Vector3d c = 0.5 * (objects[i]->min + objects[i]->max);
      EXPECT_TRUE(statics.occupied({c.x(), c.y(), objects[i]->min.z() - 0.01})) << name;
    }
  }
}

}  // namespace
}  // namespace revisit::sim
