// The synthetic world: determinism, labels that agree with the geometry, the depth sensor model,
// and datasets / walks in the layouts the ordinary readers load.
#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>
#include <sstream>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/core/image_io.h"
#include "t4t/core/paths.h"
#include "t4t/data/dataset.h"
#include "t4t/sim/builder.h"
#include "t4t/sim/dataset.h"
#include "t4t/sim/render.h"
#include "t4t/sim/walk.h"
#include "t4t/sim/world.h"
#include "test_util.h"

namespace t4t::sim {
namespace {

bool same(const cv::Mat& a, const cv::Mat& b) {
  return a.size() == b.size() && a.type() == b.type() && cv::norm(a, b, cv::NORM_INF) == 0;
}

// A 4 m x 6 m room with a glass door in the middle of the far wall (z = 6) and a room behind it.
struct DoorRoom {
  Scene scene;
  RoomSpec room;
};
DoorRoom door_room() {
  Rng rng(42);
  SceneBuilder b(rng);
  DoorRoom d;
  d.room.x0 = 0;
  d.room.x1 = 4;
  d.room.z0 = 0;
  d.room.z1 = 6;
  d.room.height = 2.8;
  d.room.openings[1].push_back({OpeningKind::glass_door, 2.0, 1.0, 0.0, 2.1});
  b.room(d.room);
  RoomSpec behind;
  behind.x0 = 0;
  behind.x1 = 4;
  behind.z0 = 6.15;
  behind.z1 = 10;
  behind.skip_wall[0] = true;
  b.room(behind);
  b.scene().lights.push_back(Light{{2, 2.5, 3}, {1, 1, 1}, 4});
  d.scene = b.finish();
  return d;
}

RenderOptions quiet_options() {
  RenderOptions o;
  o.threads = 1;
  o.color_noise = 0;
  o.dropout = 0;
  return o;
}

TEST(SimWorld, SameSeedGivesByteIdenticalFrames) {
  const SimView a = generate_view(3, 5, ViewStyle::room, 48, 64);
  const SimView b = generate_view(3, 5, ViewStyle::room, 48, 64);
  const RenderedFrame fa = render_view(a, 1), fb = render_view(b, 2);  // thread count must not matter
  EXPECT_TRUE(same(fa.bgr, fb.bgr));
  EXPECT_TRUE(same(fa.trans_ids, fb.trans_ids));
  EXPECT_TRUE(same(fa.general_ids, fb.general_ids));
  EXPECT_TRUE(same(fa.sensor_depth, fb.sensor_depth));
  EXPECT_TRUE(same(fa.depth, fb.depth));
  const SimView c = generate_view(3, 5, ViewStyle::closeup, 48, 64);
  EXPECT_TRUE(same(render_view(c, 1).bgr, render_view(generate_view(3, 5, ViewStyle::closeup, 48, 64), 2).bgr));
}

TEST(SimWorld, DifferentSeedsAndIndicesDiffer) {
  const RenderedFrame a = render_view(generate_view(3, 5, ViewStyle::room, 48, 64), 1);
  const RenderedFrame b = render_view(generate_view(4, 5, ViewStyle::room, 48, 64), 1);
  const RenderedFrame c = render_view(generate_view(3, 6, ViewStyle::room, 48, 64), 1);
  EXPECT_FALSE(same(a.bgr, b.bgr));
  EXPECT_FALSE(same(a.bgr, c.bgr));
}

TEST(SimWorld, GlassDoorPixelIsGlassDoorInBothHeads) {
  const DoorRoom d = door_room();
  Camera cam;
  cam.position = {2.0, 1.5, 1.0};
  cam.width = 64;
  cam.height = 48;
  const RenderedFrame f = render(d.scene, cam, quiet_options());
  // the middle of the door's glass, in the wall's middle plane (z = 6 + 0.15 / 2)
  double u, v, depth;
  ASSERT_TRUE(cam.project({2.0, 1.3, 6.075}, &u, &v, &depth));
  const int x = static_cast<int>(u), y = static_cast<int>(v);
  EXPECT_EQ(f.trans_ids.at<uint8_t>(y, x), trans_id::glass_door);
  EXPECT_EQ(f.general_ids.at<uint8_t>(y, x), general_id::door);
  EXPECT_NEAR(f.depth.at<float>(y, x), 5.075 - 0.006, 1e-4);  // the front face of the 12 mm pane
  // a ray cast by hand agrees
  Hit hit;
  ASSERT_TRUE(d.scene.intersect(cam.pixel_ray(x + 0.5, y + 0.5), 1e-4, 1e4, &hit));
  EXPECT_EQ(d.scene.object_of(hit.primitive).trans, trans_id::glass_door);
  EXPECT_TRUE(d.scene.material_of(hit.primitive).glass);
  // the wall beside the door is wall / background
  ASSERT_TRUE(cam.project({0.5, 1.3, 6.0}, &u, &v, &depth));
  EXPECT_EQ(f.general_ids.at<uint8_t>(static_cast<int>(v), static_cast<int>(u)), general_id::wall);
  EXPECT_EQ(f.trans_ids.at<uint8_t>(static_cast<int>(v), static_cast<int>(u)), trans_id::background);
}

// A door panel in a glass partition is door only up to door height: glass wall above its transom,
// glass wall in the panels beside it, and door through its own glass.
TEST(SimWorld, DoorInAGlassWallStopsAtItsTransom) {
  Rng rng(7);
  SceneBuilder b(rng);
  b.glass_wall(Placement{2.0, 3.0, 0.0}, 4.5, 3.0, 0.1, /*door_panel=*/1);
  Scene scene = b.finish();
  int door = -1;
  for (size_t i = 0; i < scene.objects.size(); ++i)
    if (scene.objects[i].trans == trans_id::glass_door) door = static_cast<int>(i);
  ASSERT_GE(door, 0) << "the wall has no door panel";
  const SceneObject& d = scene.objects[door];
  const double door_top = d.center.y + 0.5 * d.size.y;
  EXPECT_GE(door_top, 2.0 - 1e-6);
  EXPECT_LE(door_top, 2.3 + 1e-6);
  EXPECT_LT(d.center.x, 2.0) << "panel 1 of three or more lies left of the wall's middle";
  auto label_at = [&](double x, double y) {
    Hit hit;
    const bool hit_something = scene.intersect(Ray{{x, y, 1.0}, {0, 0, 1}}, 1e-4, 1e4, &hit);
    EXPECT_TRUE(hit_something) << "no hit at x " << x << ", y " << y;
    return hit_something ? static_cast<int>(scene.object_of(hit.primitive).trans) : -1;  // never index primitive -1
  };
  EXPECT_EQ(label_at(d.center.x, 1.3), trans_id::glass_door);
  EXPECT_EQ(label_at(d.center.x, 0.5 * (door_top + 2.9)), trans_id::glass_wall);  // the fixed pane over the door
  EXPECT_EQ(label_at(d.center.x + 0.5 * d.size.x + 0.3, 1.3), trans_id::glass_wall);  // the next panel
  // with door_panel -1 there is no door at all
  Rng rng2(7);
  SceneBuilder b2(rng2);
  b2.glass_wall(Placement{2.0, 3.0, 0.0}, 4.5, 3.0, 0.1, -1);
  for (const SceneObject& o : b2.finish().objects) EXPECT_NE(o.trans, trans_id::glass_door);
}

TEST(SimWorld, PixelLookingDownIsFloorAtTheRightDepth) {
  const DoorRoom d = door_room();
  Camera cam;
  cam.position = {2.0, 1.6, 1.0};
  cam.pitch = -0.7;
  cam.width = 64;
  cam.height = 48;
  const RenderedFrame f = render(d.scene, cam, quiet_options());
  const int x = 32, y = 44;
  EXPECT_EQ(f.general_ids.at<uint8_t>(y, x), general_id::floor);
  EXPECT_EQ(f.trans_ids.at<uint8_t>(y, x), trans_id::background);
  const Ray ray = cam.pixel_ray(x + 0.5, y + 0.5);
  const double t = -cam.position.y / ray.direction.y;  // where the ray meets y = 0
  EXPECT_NEAR(f.depth.at<float>(y, x), t, 1e-4);
}

TEST(SimWorld, WallDepthWithinSensorNoise) {
  const DoorRoom d = door_room();
  Camera cam;
  cam.position = {2.0, 1.5, 3.0};
  cam.yaw = 3.14159265358979;  // facing the wall at z = 0, 3 m away
  cam.width = 64;
  cam.height = 48;
  RenderOptions o = quiet_options();
  const RenderedFrame f = render(d.scene, cam, o);
  EXPECT_NEAR(f.depth.at<float>(24, 32), 3.0, 1e-4);
  const double sigma = o.depth_noise_a + o.depth_noise_b * 9.0;
  int valid = 0;
  for (int y = 16; y < 32; ++y)
    for (int x = 24; x < 40; ++x) {
      const int mm = f.sensor_depth.at<uint16_t>(y, x);
      if (mm == 0) continue;
      ++valid;
      EXPECT_NEAR(mm / 1000.0, f.depth.at<float>(y, x), 5 * sigma + 0.001);
    }
  EXPECT_GT(valid, 200);
}

TEST(SimWorld, NoDepthCloserThanMinimumRange) {
  const DoorRoom d = door_room();
  Camera cam;
  cam.position = {2.0, 1.5, 0.35};
  cam.yaw = 3.14159265358979;  // the wall at z = 0 is 0.35 m away
  cam.width = 64;
  cam.height = 48;
  const RenderedFrame f = render(d.scene, cam, quiet_options());
  int near = 0;
  for (int y = 0; y < f.depth.rows; ++y)
    for (int x = 0; x < f.depth.cols; ++x)
      if (f.depth.at<float>(y, x) > 0 && f.depth.at<float>(y, x) < 0.45) {
        ++near;
        EXPECT_EQ(f.sensor_depth.at<uint16_t>(y, x), 0);
      }
  EXPECT_GT(near, 1000);
}

TEST(SimWorld, GlassHasNoDepthOrTheDepthBehindIt) {
  const DoorRoom d = door_room();
  Camera cam;
  cam.position = {2.0, 1.5, 4.0};
  cam.width = 64;
  cam.height = 48;
  double u, v, depth;
  ASSERT_TRUE(cam.project({2.0, 1.3, 6.075}, &u, &v, &depth));
  int missing = 0, behind = 0;
  for (uint64_t s = 0; s < 12; ++s) {
    RenderOptions o = quiet_options();
    o.glass_seed = s;
    const RenderedFrame f = render(d.scene, cam, o);
    const int mm = f.sensor_depth.at<uint16_t>(static_cast<int>(v), static_cast<int>(u));
    if (mm == 0) ++missing;
    else if (mm > 2500) ++behind;  // the far wall of the room behind the door (6 m away)
  }
  EXPECT_GT(missing, 0);
  EXPECT_GT(behind, 0);
}

TEST(SimWorld, CloseupViewsCoverEveryTransparentClass) {
  for (int c = 1; c <= 11; ++c) {
    const SimView view = generate_view(11, static_cast<uint64_t>(c - 1), ViewStyle::closeup, 72, 96);
    ASSERT_EQ(view.focus_class, c);
    const RenderedFrame f = render_view(view, 2);
    EXPECT_GT(cv::countNonZero(f.trans_ids == c), 20) << "class " << c;
  }
}

// A generated Trans10K-layout dataset's options: `train` / `val` / `test` images of HxW, world `seed`.
DatasetOptions trans10k_options(const fs::path& out, int train, int val, int test, int h, int w, uint64_t seed) {
  DatasetOptions o;
  o.format = "trans10k";
  o.out = out;
  o.train = train;
  o.val = val;
  o.test = test;
  o.height = h;
  o.width = w;
  o.seed = seed;
  return o;
}

// The wide appearance (issue 42) re-draws materials, lights and camera effects only: every label,
// the depth and the camera pose of a view stay those of the standard view, the colour image changes,
// the same seed gives the same wide view, and over many views the colour casts and brightness spread
// wider than the standard look's.
TEST(SimAppearance, WideKeepsEveryLabelAndWidensTheLook) {
  struct Look {
    std::vector<double> brightness, warmth;  // per view: mean grey level, (R - B) / (R + G + B)
  };
  Look looks[2];
  int views = 0;
  for (ViewStyle style : {ViewStyle::closeup, ViewStyle::room})
    for (uint64_t i = 0; i < 14; ++i, ++views) {
      const SimView standard = generate_view(21, i, style, 36, 48);
      const SimView wide = generate_view(21, i, style, 36, 48, -1, Appearance::wide);
      const RenderedFrame a = render_view(standard, 1), b = render_view(wide, 1);
      EXPECT_TRUE(same(a.trans_ids, b.trans_ids)) << "view " << views;
      EXPECT_TRUE(same(a.general_ids, b.general_ids)) << "view " << views;
      EXPECT_TRUE(same(a.depth, b.depth)) << "view " << views;
      EXPECT_TRUE(same(a.object_ids, b.object_ids)) << "view " << views;
      EXPECT_GT(cv::norm(a.bgr, b.bgr, cv::NORM_L1) / a.bgr.total(), 3.0) << "view " << views << ": the look did not change";
      EXPECT_TRUE(same(b.bgr, render_view(generate_view(21, i, style, 36, 48, -1, Appearance::wide), 2).bgr))
          << "view " << views << ": the wide view is not reproducible";
      for (int k = 0; k < 2; ++k) {
        const cv::Scalar m = cv::mean(k == 0 ? a.bgr : b.bgr);
        looks[k].brightness.push_back((m[0] + m[1] + m[2]) / 3);
        looks[k].warmth.push_back((m[2] - m[0]) / std::max(1.0, m[0] + m[1] + m[2]));
      }
    }
  const auto spread = [](const std::vector<double>& v) {
    double mean = 0, sq = 0;
    for (double x : v) mean += x / v.size();
    for (double x : v) sq += (x - mean) * (x - mean) / v.size();
    return std::sqrt(sq);
  };
  EXPECT_GT(spread(looks[1].warmth), 1.5 * spread(looks[0].warmth));
  EXPECT_GT(spread(looks[1].brightness), 1.5 * spread(looks[0].brightness));
}

TEST(SimAppearance, NamesParseAndUnknownOnesAreErrors) {
  EXPECT_EQ(parse_appearance("standard"), Appearance::standard);
  EXPECT_EQ(parse_appearance("wide"), Appearance::wide);
  EXPECT_STREQ(appearance_name(Appearance::wide), "wide");
  try {
    parse_appearance("wild");
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'wild'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("standard or wide"), std::string::npos) << e.what();
  }
}

TEST(SimDataset, WideAppearanceWritesTheSameMasksAndSaysSo) {
  TempDir tmp;
  DatasetOptions standard = trans10k_options(tmp.path() / "standard", 3, 0, 1, 24, 32, 13);
  DatasetOptions wide = trans10k_options(tmp.path() / "wide", 3, 0, 1, 24, 32, 13);
  wide.appearance = Appearance::wide;
  write_dataset(standard);
  write_dataset(wide);
  for (uint64_t index : {uint64_t{0}, uint64_t{2}, 2 * kSplitIndexStride}) {
    const std::string name = sim_image_name(13, index);
    const char* split = index >= 2 * kSplitIndexStride ? "test" : "train";
    EXPECT_TRUE(same(read_label_png(standard.out / split / "masks_12" / (name + "_mask.png")),
                     read_label_png(wide.out / split / "masks_12" / (name + "_mask.png"))))
        << name;
    EXPECT_FALSE(same(read_image(standard.out / split / "images" / (name + ".jpg")),
                      read_image(wide.out / split / "images" / (name + ".jpg"))))
        << name;
  }
  EXPECT_EQ(nlohmann::json::parse(read_file(wide.out / "sim_trans10k.json"))["appearance"], "wide");
  EXPECT_EQ(nlohmann::json::parse(read_file(standard.out / "sim_trans10k.json"))["appearance"], "standard");
}

TEST(SimDataset, Trans10kLayoutLoadsThroughTheReader) {
  TempDir tmp;
  const DatasetOptions o = trans10k_options(tmp.path() / "Trans10K_cls12", 3, 1, 2, 32, 40, 9);
  write_dataset(o);
  EXPECT_EQ(list_files(o.out / "train" / "images", {".jpg"}).size(), 3u);
  EXPECT_EQ(list_files(o.out / "train" / "masks_12", {".png"}).size(), 3u);
  EXPECT_EQ(list_files(o.out / "validation" / "images", {".jpg"}).size(), 1u);
  EXPECT_EQ(list_files(o.out / "test" / "masks_12", {".png"}).size(), 2u);
  const std::string name = sim_image_name(9, 2 * kSplitIndexStride + 1);
  ASSERT_TRUE(fs::exists(o.out / "test" / "images" / (name + ".jpg")));
  const cv::Mat mask = read_label_png(o.out / "test" / "masks_12" / (name + "_mask.png"));
  const RenderedFrame f = render_view(generate_view(9, 2 * kSplitIndexStride + 1, ViewStyle::closeup, 32, 40), 1);
  EXPECT_TRUE(same(mask, f.trans_ids));
  auto ds = make_dataset("trans10k", o.out, t4t::DatasetOptions{"test"});
  ASSERT_EQ(ds->size(), 2u);
  const Sample s = ds->get(1);
  EXPECT_EQ(s.image.size(), cv::Size(40, 32));
  cv::Mat expected;
  f.trans_ids.convertTo(expected, CV_32S);
  expected.setTo(-1, f.trans_ids == 255);
  EXPECT_TRUE(same(s.label, expected));
}

TEST(SimDataset, RoomViewFractionMixesRoomViewsIntoTheTrans10kLayout) {
  int rooms = 0;
  for (uint64_t i = 0; i < 1000; ++i) rooms += is_room_view(0.3, i) ? 1 : 0;
  EXPECT_EQ(rooms, 300);
  EXPECT_FALSE(is_room_view(0.0, 5));
  EXPECT_TRUE(is_room_view(1.0, 5));
  TempDir tmp;
  DatasetOptions o = trans10k_options(tmp.path() / "mixed", 4, 0, 0, 24, 32, 5);
  o.room_views = 0.5;  // train images 1 and 3 are room views
  write_dataset(o);
  for (uint64_t i = 0; i < 4; ++i) {
    const ViewStyle style = i % 2 == 1 ? ViewStyle::room : ViewStyle::closeup;
    const RenderedFrame f = render_view(generate_view(5, i, style, 24, 32), 1);
    const cv::Mat mask = read_label_png(o.out / "train" / "masks_12" / (sim_image_name(5, i) + "_mask.png"));
    EXPECT_TRUE(same(mask, f.trans_ids)) << "image " << i;
  }
  DatasetOptions bad = o;
  bad.room_views = 1.5;
  EXPECT_THROW(write_dataset(bad), t4t::Error);
  bad.room_views = 0.5;
  bad.format = "stanford2d3d";
  EXPECT_THROW(write_dataset(bad), t4t::Error);
}

// Walk views (issue 42: a fine-tune that keeps what walking needs): frames of corridor walks of their
// own, in either layout, the labels those of a frame of that walk; the wide appearance keeps them.
TEST(SimDataset, WalkViewsAreFramesOfCorridorWalksOfTheirOwn) {
  TempDir tmp;
  DatasetOptions o = trans10k_options(tmp.path() / "walks", 4, 0, 0, 24, 32, 5);
  o.walk_views = 0.5;  // train images 1 and 3 are walk views, 0 and 2 close-ups
  o.room_views = 0.5;  // ... and not also room views
  write_dataset(o);
  DatasetOptions wide = o;
  wide.out = tmp.path() / "wide";
  wide.appearance = Appearance::wide;
  write_dataset(wide);
  for (uint64_t i = 0; i < 4; ++i) {
    const std::string name = sim_image_name(5, i);
    const cv::Mat mask = read_label_png(o.out / "train" / "masks_12" / (name + "_mask.png"));
    EXPECT_TRUE(same(mask, read_label_png(wide.out / "train" / "masks_12" / (name + "_mask.png")))) << name;
    if (i % 2 == 0) {
      EXPECT_TRUE(same(mask, render_view(generate_view(5, i, ViewStyle::closeup, 24, 32), 1).trans_ids)) << name;
      continue;
    }
    const RenderedFrame f = render_dataset_walk_view(5, i, 24, 32, Appearance::standard, 1);
    EXPECT_TRUE(same(mask, f.trans_ids)) << name;
    EXPECT_FALSE(same(f.bgr, render_view(generate_view(5, i, ViewStyle::room, 24, 32), 1).bgr)) << name;
    // a frame of walk kDatasetWalkFirst + i of this seed, as t4t sim walk would render it
    const Walk walk = generate_walk(5, kDatasetWalkFirst + i, kDatasetWalkFrames, 10.0, 24, 32);
    int frame = -1;
    for (int k = 0; k < kDatasetWalkFrames && frame < 0; ++k)
      if (same(f.bgr, render_walk_frame(walk, k, 1).bgr)) frame = k;
    EXPECT_GE(frame, 0) << name << " is no frame of its walk";
    EXPECT_GT(cv::countNonZero(f.general_ids == general_id::floor) + cv::countNonZero(f.general_ids == general_id::wall), 0)
        << name << ": a corridor frame shows floor or walls";
    const RenderedFrame w = render_dataset_walk_view(5, i, 24, 32, Appearance::wide, 1);
    EXPECT_TRUE(same(w.general_ids, f.general_ids)) << name;
    EXPECT_FALSE(same(w.bgr, f.bgr)) << name << ": the wide appearance did not change the look";
  }
  EXPECT_EQ(nlohmann::json::parse(read_file(o.out / "sim_trans10k.json"))["walk_views"], 0.5);
  // the general layout: every image a walk view, read by the ordinary reader
  DatasetOptions g;
  g.format = "stanford2d3d";
  g.out = tmp.path() / "stanford";
  g.train = 5;  // one in each train area
  g.height = 24;
  g.width = 32;
  g.seed = 5;
  g.walk_views = 1.0;
  write_dataset(g);
  auto ds = make_dataset("stanford2d3d", g.out, t4t::DatasetOptions{"train"});
  ASSERT_EQ(ds->size(), 5u);
  const cv::Mat sem = read_image(g.out / "area_1" / "data" / "semantic" / (sim_image_name(5, 0) + "_semantic.png"));
  const cv::Mat expected = StanfordEncoder(shared_dir() / "data" / "stanford2d3d")
                               .encode(render_dataset_walk_view(5, 0, 24, 32, Appearance::standard, 1).general_ids);
  EXPECT_TRUE(same(sem, expected));
  DatasetOptions bad = o;
  bad.walk_views = -0.1;
  try {
    write_dataset(bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--walk-views"), std::string::npos) << e.what();
  }
}

TEST(SimDataset, SelectPreferredKeepsPreferredScenesFirstInSceneOrder) {
  const std::vector<bool> shows = {false, true, false, true, true, false};
  EXPECT_EQ(select_preferred(shows, 4), (std::vector<int>{0, 1, 3, 4}));  // all three preferred, then scene 0
  EXPECT_EQ(select_preferred(shows, 2), (std::vector<int>{1, 3}));        // the first preferred ones only
  EXPECT_EQ(select_preferred(shows, 6), (std::vector<int>{0, 1, 2, 3, 4, 5}));
  EXPECT_TRUE(select_preferred(shows, 0).empty());
}

TEST(SimDataset, PreferredClassesChooseTheTrainScenesThatShowThem) {
  TempDir tmp;
  DatasetOptions o = trans10k_options(tmp.path() / "preferred", 3, 1, 0, 24, 32, 4);
  o.prefer_classes = {trans_id::eyeglass, trans_id::cup};
  o.candidates = 12;
  write_dataset(o);
  // what the selection should be, from the candidates rendered one by one
  std::vector<bool> shows;
  for (uint64_t i = 0; i < 12; ++i) {
    const cv::Mat ids = render_view(generate_view(4, i, ViewStyle::closeup, 24, 32), 1).trans_ids;
    shows.push_back(cv::countNonZero(ids == trans_id::eyeglass) + cv::countNonZero(ids == trans_id::cup) > 0);
  }
  ASSERT_GT(std::count(shows.begin(), shows.end(), true), 0) << "no candidate shows an eyeglass or a cup";
  ASSERT_LT(std::count(shows.begin(), shows.end(), true), 12);
  const std::vector<int> kept = select_preferred(shows, 3);
  EXPECT_EQ(list_files(o.out / "train" / "images", {".jpg"}).size(), 3u);
  EXPECT_EQ(list_files(o.out / "train" / "masks_12", {".png"}).size(), 3u);
  for (int i : kept) {
    const cv::Mat mask = read_label_png(o.out / "train" / "masks_12" / (sim_image_name(4, i) + "_mask.png"));
    EXPECT_TRUE(same(mask, render_view(generate_view(4, i, ViewStyle::closeup, 24, 32), 1).trans_ids)) << "scene " << i;
  }
  EXPECT_EQ(list_files(o.out / "validation" / "images", {".jpg"}).size(), 1u);  // other splits as before
  const auto info = nlohmann::json::parse(read_file(o.out / "sim_trans10k.json"));
  EXPECT_EQ(info["train_selection"]["candidates"], 12);
  EXPECT_EQ(info["train_selection"]["prefer"], (std::vector<std::string>{"eyeglass", "cup"}));
  EXPECT_EQ(info["train_selection"]["kept_showing_preferred"], std::min<long>(3, std::count(shows.begin(), shows.end(), true)));
  DatasetOptions bad = o;
  bad.candidates = 2;  // fewer than --train
  EXPECT_THROW(write_dataset(bad), Error);
  bad.candidates = 12;
  bad.prefer_classes = {0};  // background is not a preferred class
  EXPECT_THROW(write_dataset(bad), Error);
  bad.prefer_classes = {};
  EXPECT_THROW(write_dataset(bad), Error);  // --candidates without --prefer
  bad = o;
  bad.format = "stanford2d3d";
  EXPECT_THROW(write_dataset(bad), Error);
}

TEST(SimDataset, Stanford2d3dColoursDecodeToTheRightClass) {
  TempDir tmp;
  DatasetOptions o;
  o.format = "stanford2d3d";
  o.out = tmp.path() / "stanford";
  o.train = 6;
  o.val = 1;
  o.test = 1;
  o.height = 32;
  o.width = 32;
  o.seed = 5;
  write_dataset(o);
  for (const char* area : {"area_1", "area_2", "area_3", "area_4", "area_6", "area_5a", "area_5b"}) {
    EXPECT_FALSE(list_files(o.out / area / "data" / "rgb", {".png"}).empty()) << area;
    EXPECT_FALSE(list_files(o.out / area / "data" / "semantic", {".png"}).empty()) << area;
  }
  EXPECT_EQ(list_files(o.out / "area_1" / "data" / "rgb", {".png"}).size(), 2u);  // train 0 and 5
  // decode by hand through the shipped JSON maps
  const auto labels = nlohmann::json::parse(read_file(shared_dir() / "data" / "stanford2d3d" / "semantic_labels.json"));
  const auto names = nlohmann::json::parse(read_file(shared_dir() / "data" / "stanford2d3d" / "name2label.json"));
  const uint64_t index = 2 * kSplitIndexStride;
  const std::string name = sim_image_name(5, index);
  const cv::Mat sem = read_image(o.out / "area_5b" / "data" / "semantic" / (name + "_semantic.png"));
  const RenderedFrame f = render_view(generate_view(5, index, ViewStyle::room, 32, 32), 1);
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const cv::Vec3b bgr = sem.at<cv::Vec3b>(y, x);
      ASSERT_EQ(bgr[2], 0);
      const int i = bgr[1] * 256 + bgr[0];
      const std::string entry = labels.at(i).get<std::string>();
      const int cls = names.at(entry.substr(0, entry.find('_'))).get<int>() - 1;
      const int expected = f.general_ids.at<uint8_t>(y, x) == 255 ? -1 : f.general_ids.at<uint8_t>(y, x);
      ASSERT_EQ(cls, expected) << "pixel " << x << "," << y << " entry " << entry;
    }
  // and through the ordinary reader
  auto ds = make_dataset("stanford2d3d", o.out, t4t::DatasetOptions{"train"});
  EXPECT_EQ(ds->size(), 6u);
  auto test = make_dataset("stanford2d3d", o.out, t4t::DatasetOptions{"test"});
  ASSERT_EQ(test->size(), 1u);
  const Sample s = test->get(0);
  int agree = 0, labelled = 0;
  for (int y = 0; y < 32; ++y)
    for (int x = 0; x < 32; ++x) {
      const int g = f.general_ids.at<uint8_t>(y, x);
      if (g == 255) continue;
      ++labelled;
      agree += s.label.at<int32_t>(y, x) == g;
    }
  // the reader also ignores pixels whose colour image is exactly black; none are in a lit room
  EXPECT_EQ(agree, labelled);
}

TEST(SimDataset, RejectsUnknownFormat) {
  TempDir tmp;
  DatasetOptions o;
  o.format = "coco";
  o.out = tmp.path();
  o.train = 1;
  EXPECT_THROW(write_dataset(o), Error);
}

std::vector<std::string> data_lines(const fs::path& p) {
  std::istringstream in(read_file(p));
  std::vector<std::string> out;
  std::string line;
  while (std::getline(in, line))
    if (!line.empty() && line[0] != '#') out.push_back(line);
  return out;
}

TEST(SimWalk, FilesAreConsistent) {
  TempDir tmp;
  WalkOptions o;
  o.out = tmp.path() / "walks";
  o.walks = 1;
  o.frames = 6;
  o.fps = 10;
  o.seed = 2;
  o.height = 24;
  o.width = 32;
  o.threads = 2;
  write_walks(o);
  const fs::path w = o.out / "walk_000";
  const auto rgb = data_lines(w / "rgb.txt"), depth = data_lines(w / "depth.txt"), frames = data_lines(w / "gt" / "frames.txt");
  ASSERT_EQ(rgb.size(), 6u);
  ASSERT_EQ(depth.size(), 6u);
  ASSERT_EQ(frames.size(), 6u);
  double last = -1;
  for (size_t i = 0; i < rgb.size(); ++i) {
    std::istringstream a(rgb[i]), b(frames[i]);
    double t;
    std::string file, idx;
    double seconds;
    a >> t >> file;
    b >> idx >> seconds;
    EXPECT_GT(t, last);
    last = t;
    EXPECT_DOUBLE_EQ(t, seconds);
    EXPECT_TRUE(fs::exists(w / file)) << file;
    char expected_idx[16];
    std::snprintf(expected_idx, sizeof(expected_idx), "%06zu", i);
    EXPECT_EQ(idx, expected_idx);
    const cv::Mat d = read_label_png(w / "depth" / (walk_timestamp(t) + ".png"));
    EXPECT_EQ(d.type(), CV_16UC1);
    EXPECT_EQ(read_label_png(w / "gt" / "t" / (idx + ".png")).size(), cv::Size(32, 24));
    EXPECT_EQ(read_label_png(w / "gt" / "g" / (idx + ".png")).type(), CV_8UC1);
    EXPECT_EQ(read_label_png(w / "gt" / "depth" / (idx + ".png")).type(), CV_16UC1);
  }
  const auto info = nlohmann::json::parse(read_file(w / "walk.json"));
  EXPECT_EQ(info["depth_scale"].get<int>(), 1000);
  EXPECT_EQ(info["frame_list"].size(), 6u);
  EXPECT_TRUE(fs::exists(o.out / "README.md"));
  EXPECT_EQ(data_lines(w / "groundtruth.txt").size(), 6u);
}

TEST(SimWalk, WalkerApproachesTheEndWithinOneMetre) {
  // a walk long enough to reach the corridor's end: the glass (or door) ahead ends within 1 m
  int glass_walks = 0;
  for (uint64_t i = 0; i < 4; ++i) {
    const Walk walk = generate_walk(1, i, 150, 10, 24, 32);
    double min_glass = 1e9, min_obstacle = 1e9;
    for (const auto& f : walk.frames) {
      if (f.glass_distance >= 0) min_glass = std::min(min_glass, f.glass_distance);
      if (f.obstacle_distance >= 0) min_obstacle = std::min(min_obstacle, f.obstacle_distance);
    }
    EXPECT_LT(min_obstacle, 1.0) << "walk " << i;
    if (walk.end_kind != "door") {
      ++glass_walks;
      EXPECT_LT(min_glass, 1.0) << "walk " << i;
    }
  }
  EXPECT_GT(glass_walks, 0);
}

TEST(SimWalk, SameSeedSameWalk) {
  const Walk a = generate_walk(4, 1, 5, 10, 24, 32), b = generate_walk(4, 1, 5, 10, 24, 32);
  ASSERT_EQ(a.frames.size(), b.frames.size());
  EXPECT_TRUE(same(render_walk_frame(a, 3, 1).bgr, render_walk_frame(b, 3, 2).bgr));
  EXPECT_FALSE(same(render_walk_frame(a, 3, 1).sensor_depth, render_walk_frame(a, 2, 1).sensor_depth));
}

}  // namespace
}  // namespace t4t::sim
