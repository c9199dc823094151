// The dataset readers on small datasets built in each dataset's real on-disk layout.
#include <gtest/gtest.h>
#include <gmock/gmock.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "data_test_util.h"
#include "t4t/core/paths.h"
#include "t4t/data/dataset.h"
#include "t4t/data/label_maps.h"
#include "test_util.h"

using ::testing::HasSubstr;

namespace t4t {
namespace {

using test::error_of;
using test::put_grey;
using test::put_image;
using test::test_image;

// ---------------------------------------------------------------- Trans10K-v2
cv::Mat trans10k_mask(cv::Size size, int first_id) {
  cv::Mat m(size, CV_8UC1);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) m.at<uint8_t>(y, x) = static_cast<uint8_t>((first_id + x / 2) % 12);
  m.at<uint8_t>(0, 0) = 255;  // an ignore pixel
  return m;
}

void make_trans10k(const fs::path& root, const std::string& split_dir, const std::vector<std::string>& names) {
  int k = 0;
  for (const auto& n : names) {
    put_image(root / split_dir / "images" / (n + ".jpg"), test_image({12, 8}, k));
    ensure_directory(root / split_dir / "masks_12");
    write_palette_png(root / split_dir / "masks_12" / (n + "_mask.png"), trans10k_mask({12, 8}, k),
                      class_set("trans10k").palette_rgb);
    ++k;
  }
}

TEST(Trans10kTest, ReadsPaletteMasksAsIdsInSortedOrder) {
  TempDir tmp;
  make_trans10k(tmp.path(), "train", {"b_img", "a_img", "c_img"});
  make_trans10k(tmp.path(), "validation", {"v1"});
  make_trans10k(tmp.path(), "test", {"t1", "t2"});
  DatasetOptions opt;
  auto train = make_dataset("trans10k", tmp.path(), opt);
  ASSERT_EQ(train->size(), 3u);
  EXPECT_EQ(train->num_classes(), 12);
  EXPECT_EQ(train->pairs()[0].image.filename(), "a_img.jpg");
  EXPECT_EQ(train->pairs()[1].image.filename(), "b_img.jpg");
  EXPECT_EQ(train->pairs()[0].label.filename(), "a_img_mask.png");
  // b_img was written with first id 0 (k = 0), a_img with 1
  Sample s = train->get(1);
  ASSERT_EQ(s.label.type(), CV_32SC1);
  ASSERT_EQ(s.label.size(), cv::Size(12, 8));
  EXPECT_EQ(s.image.type(), CV_8UC3);
  EXPECT_EQ(s.label.at<int32_t>(0, 0), -1);  // 255 -> ignore
  EXPECT_EQ(s.label.at<int32_t>(3, 5), 2);
  EXPECT_EQ(s.label.at<int32_t>(7, 11), 5);
  EXPECT_EQ(train->get(0).label.at<int32_t>(3, 5), 3);
  EXPECT_EQ(s.name, "b_img.jpg");
  opt.split = "val";
  EXPECT_EQ(make_dataset("trans10kv2", tmp.path(), opt)->size(), 1u);
  opt.split = "test";
  EXPECT_EQ(make_dataset("transparent11", tmp.path(), opt)->size(), 2u);  // the reference's name
}

TEST(Trans10kTest, ErrorsNameTheFolderOrFile) {
  TempDir tmp;
  DatasetOptions opt;
  EXPECT_THAT(error_of([&] { make_dataset("trans10k", tmp.path() / "nope", opt); }),
              HasSubstr((tmp.path() / "nope").string()));
  EXPECT_THAT(error_of([&] { make_dataset("trans10k", tmp.path(), opt); }),
              HasSubstr((tmp.path() / "train" / "images").string()));
  ensure_directory(tmp.path() / "train" / "images");
  ensure_directory(tmp.path() / "train" / "masks_12");
  EXPECT_THAT(error_of([&] { make_dataset("trans10k", tmp.path(), opt); }), HasSubstr("no images"));
  // an image without its mask
  put_image(tmp.path() / "train" / "images" / "lonely.jpg", test_image({4, 4}));
  const std::string e = error_of([&] { make_dataset("trans10k", tmp.path(), opt); });
  EXPECT_THAT(e, HasSubstr("lonely.jpg"));
  EXPECT_THAT(e, HasSubstr("lonely_mask.png"));
}

TEST(Trans10kTest, IdOutOfRangeAndCorruptImageNameTheFile) {
  TempDir tmp;
  make_trans10k(tmp.path(), "train", {"a", "b"});
  cv::Mat bad(8, 12, CV_8UC1, cv::Scalar(3));
  bad.at<uint8_t>(2, 4) = 12;  // 12 classes: ids 0..11
  write_palette_png(tmp.path() / "train" / "masks_12" / "a_mask.png", bad, class_set("trans10k").palette_rgb);
  std::ofstream(tmp.path() / "train" / "images" / "b.jpg") << "this is not a jpeg";
  auto ds = make_dataset("trans10k", tmp.path());
  const std::string e = error_of([&] { ds->get(0); });
  EXPECT_THAT(e, HasSubstr("a_mask.png"));
  EXPECT_THAT(e, HasSubstr("12"));
  EXPECT_THAT(error_of([&] { ds->get(1); }), HasSubstr("b.jpg"));
}

// ---------------------------------------------------------------- Stanford2D3D
// The first instance index of semantic_labels.json whose class name is `name`.
int index_of_class(const std::string& name) {
  const auto labels = nlohmann::json::parse(read_file(shared_dir() / "data" / "stanford2d3d" / "semantic_labels.json"));
  for (size_t i = 0; i < labels.size(); ++i) {
    const std::string s = labels[i].get<std::string>();
    if (s.substr(0, s.find('_')) == name) return static_cast<int>(i);
  }
  return -1;
}

// A 6x4 semantic PNG: columns = wall, chair, <UNK>, window, R!=0 (unknown), last index + 1.
void make_stanford_pair(const fs::path& root, const std::string& area, const std::string& stem, bool black_pixel) {
  const fs::path data = root / area / "data";
  cv::Mat image = test_image({6, 4});
  if (black_pixel) image.at<cv::Vec3b>(3, 0) = cv::Vec3b(0, 0, 0);
  put_image(data / "rgb" / (stem + "_rgb.png"), image);
  cv::Mat sem(4, 6, CV_8UC3);
  const StanfordLabelMap map(shared_dir() / "data" / "stanford2d3d");
  const int cols[6] = {index_of_class("wall"), index_of_class("chair"), 0, index_of_class("window"), 0,
                       map.num_indices() - 1};
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) sem.at<cv::Vec3b>(y, x) = StanfordLabelMap::colour_of_index(cols[x]);
  for (int y = 0; y < 4; ++y) sem.at<cv::Vec3b>(y, 4) = cv::Vec3b(5, 1, 13);  // R != 0: unknown
  put_image(data / "semantic" / (stem + "_semantic.png"), sem);
}

void make_stanford(const fs::path& root) {
  for (const char* area : {"area_1", "area_2", "area_3", "area_4", "area_5a", "area_5b", "area_6"})
    make_stanford_pair(root, area, std::string("camera_x_") + area + "_frame_0_domain", false);
  make_stanford_pair(root, "area_1", "camera_a_office_1_frame_1_domain", true);
}

TEST(Stanford2d3dTest, DecodesColourLabelsWithTheShippedMaps) {
  ASSERT_GT(index_of_class("wall"), 0);
  TempDir tmp;
  make_stanford(tmp.path());
  DatasetOptions opt;
  auto train = make_dataset("stanford2d3d", tmp.path(), opt);
  ASSERT_EQ(train->size(), 6u);  // areas 1 (two), 2, 3, 4, 6
  EXPECT_EQ(train->num_classes(), 13);
  EXPECT_EQ(train->pairs()[0].image.filename(), "camera_a_office_1_frame_1_domain_rgb.png");
  EXPECT_EQ(train->pairs()[0].label.filename(), "camera_a_office_1_frame_1_domain_semantic.png");
  const Sample s = train->get(0);
  const auto& names = class_set("stanford2d3d").class_names;
  ASSERT_EQ(s.label.size(), cv::Size(6, 4));
  EXPECT_EQ(names.at(s.label.at<int32_t>(1, 0)), "wall");
  EXPECT_EQ(s.label.at<int32_t>(1, 0), 11);
  EXPECT_EQ(s.label.at<int32_t>(1, 1), 4);  // chair
  EXPECT_EQ(s.label.at<int32_t>(1, 2), -1);  // <UNK>
  EXPECT_EQ(s.label.at<int32_t>(1, 3), 12);  // window
  EXPECT_EQ(s.label.at<int32_t>(1, 4), -1);  // R != 0
  EXPECT_EQ(s.label.at<int32_t>(3, 0), -1);  // black image pixel
  EXPECT_EQ(train->get(1).label.at<int32_t>(3, 0), 11);  // not black there
  int ignored = 0;
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 6; ++x) ignored += s.label.at<int32_t>(y, x) == -1;
  EXPECT_EQ(ignored, 4 + 4 + 1);
  opt.split = "val";
  auto val = make_dataset("stanford2d3d", tmp.path(), opt);
  ASSERT_EQ(val->size(), 1u);
  EXPECT_THAT(val->pairs()[0].image.string(), HasSubstr("area_5a"));
  opt.split = "test";
  auto test = make_dataset("stanford2d3d", tmp.path(), opt);
  ASSERT_EQ(test->size(), 1u);
  EXPECT_THAT(test->pairs()[0].image.string(), HasSubstr("area_5b"));
  opt.stanford_area5_both = true;
  EXPECT_EQ(make_dataset("stanford2d3d", tmp.path(), opt)->size(), 2u);
}

TEST(Stanford2d3dTest, BadIndexMissingAreaAndMissingMapsAreNamed) {
  TempDir tmp;
  make_stanford(tmp.path());
  const StanfordLabelMap map(shared_dir() / "data" / "stanford2d3d");
  // an instance index past the list (+1 is <UNK>, +2 is an error)
  const fs::path sem = tmp.path() / "area_2" / "data" / "semantic" / "camera_x_area_2_frame_0_domain_semantic.png";
  cv::Mat bad(4, 6, CV_8UC3, cv::Scalar::all(0));
  bad.at<cv::Vec3b>(0, 0) = StanfordLabelMap::colour_of_index(map.num_indices() + 1);
  put_image(sem, bad);
  auto train = make_dataset("stanford2d3d", tmp.path());
  const std::string e = error_of([&] { train->get(2); });
  EXPECT_THAT(e, HasSubstr(sem.string()));
  EXPECT_THAT(e, HasSubstr(std::to_string(map.num_indices() + 1)));
  bad.at<cv::Vec3b>(0, 0) = StanfordLabelMap::colour_of_index(map.num_indices());
  put_image(sem, bad);
  EXPECT_EQ(train->get(2).label.at<int32_t>(0, 0), -1);
  // maps folder without the JSON files
  DatasetOptions opt;
  opt.stanford_label_maps_dir = tmp.path() / "maps";
  EXPECT_THAT(error_of([&] { make_dataset("stanford2d3d", tmp.path(), opt); }), HasSubstr("semantic_labels.json"));
  // a missing training area
  fs::remove_all(tmp.path() / "area_6");
  EXPECT_THAT(error_of([&] { make_dataset("stanford2d3d", tmp.path()); }), HasSubstr("area_6"));
  // a missing semantic file
  fs::remove(tmp.path() / "area_5a" / "data" / "semantic" / "camera_x_area_5a_frame_0_domain_semantic.png");
  DatasetOptions val;
  val.split = "val";
  EXPECT_THAT(error_of([&] { make_dataset("stanford2d3d", tmp.path(), val); }),
              HasSubstr("camera_x_area_5a_frame_0_domain_semantic.png"));
}

// ---------------------------------------------------------------- Cityscapes, ACDC, DADA-seg
// Label ids across the columns: 7 road->0, 26 car->13, 0 unlabeled->ignore, 33 bicycle->18,
// 11 building->2, 255 -> ignore.
cv::Mat cityscapes_ids() {
  cv::Mat ids(3, 6, CV_8UC1);
  const uint8_t cols[6] = {7, 26, 0, 33, 11, 255};
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 6; ++x) ids.at<uint8_t>(y, x) = cols[x];
  return ids;
}
void expect_cityscapes_train_ids(const cv::Mat& label) {
  ASSERT_EQ(label.size(), cv::Size(6, 3));
  const int expected[6] = {0, 13, -1, 18, 2, -1};
  for (int x = 0; x < 6; ++x) EXPECT_EQ(label.at<int32_t>(1, x), expected[x]) << "column " << x;
}

void make_cityscapes(const fs::path& root, const std::string& split, const std::string& city, int n) {
  for (int i = 0; i < n; ++i) {
    const std::string stem = city + "_00000" + std::to_string(i) + "_000019";
    put_image(root / "leftImg8bit" / split / city / (stem + "_leftImg8bit.png"), test_image({6, 3}, i));
    put_grey(root / "gtFine" / split / city / (stem + "_gtFine_labelIds.png"), cityscapes_ids());
  }
}

TEST(CityscapesTest, MapsLabelIdsToTrainIds) {
  EXPECT_EQ(cityscapes_train_id(7), 0);
  EXPECT_EQ(cityscapes_train_id(8), 1);
  EXPECT_EQ(cityscapes_train_id(24), 11);
  EXPECT_EQ(cityscapes_train_id(33), 18);
  EXPECT_EQ(cityscapes_train_id(6), -1);
  EXPECT_EQ(cityscapes_train_id(34), -1);
  int valid = 0;
  for (int id = 0; id < 34; ++id) valid += cityscapes_train_id(id) >= 0;
  EXPECT_EQ(valid, 19);
  TempDir tmp;
  make_cityscapes(tmp.path(), "train", "zurich", 2);
  make_cityscapes(tmp.path(), "train", "aachen", 1);
  make_cityscapes(tmp.path(), "val", "lindau", 2);
  auto train = make_dataset("cityscapes", tmp.path());
  ASSERT_EQ(train->size(), 3u);
  EXPECT_EQ(train->num_classes(), 19);
  EXPECT_EQ(train->pairs()[0].image.filename(), "aachen_000000_000019_leftImg8bit.png");
  EXPECT_EQ(train->pairs()[0].label.filename(), "aachen_000000_000019_gtFine_labelIds.png");
  expect_cityscapes_train_ids(train->get(2).label);
  DatasetOptions opt;
  opt.split = "val";
  EXPECT_EQ(make_dataset("cityscape", tmp.path(), opt)->size(), 2u);
  opt.split = "test";  // no public test labels: val
  EXPECT_EQ(make_dataset("cityscapes", tmp.path(), opt)->size(), 2u);
}

TEST(CityscapesTest, LabelIdOutOfRangeAndMissingLabelAreNamed) {
  TempDir tmp;
  make_cityscapes(tmp.path(), "train", "bonn", 2);
  cv::Mat ids = cityscapes_ids();
  ids.at<uint8_t>(1, 1) = 40;
  const fs::path label = tmp.path() / "gtFine/train/bonn/bonn_000001_000019_gtFine_labelIds.png";
  put_grey(label, ids);
  auto ds = make_dataset("cityscapes", tmp.path());
  const std::string e = error_of([&] { ds->get(1); });
  EXPECT_THAT(e, HasSubstr(label.string()));
  EXPECT_THAT(e, HasSubstr("40"));
  fs::remove(label);
  EXPECT_THAT(error_of([&] { make_dataset("cityscapes", tmp.path()); }), HasSubstr("bonn_000001_000019_gtFine_labelIds.png"));
}

void make_acdc(const fs::path& root, const std::string& cond, const std::string& split, int n) {
  for (int i = 0; i < n; ++i) {
    const std::string seq = "GOPR0" + std::to_string(400 + i % 2);
    const std::string stem = seq + "_frame_00004" + std::to_string(i);
    put_image(root / "rgb_anon" / cond / split / seq / (stem + "_rgb_anon.png"), test_image({6, 3}, i));
    put_grey(root / "gt" / cond / split / seq / (stem + "_gt_labelIds.png"), cityscapes_ids());
  }
}

TEST(AcdcTest, PerConditionAndAll) {
  TempDir tmp;
  make_acdc(tmp.path(), "fog", "train", 2);
  make_acdc(tmp.path(), "night", "train", 3);
  make_acdc(tmp.path(), "rain", "train", 1);
  make_acdc(tmp.path(), "snow", "train", 1);
  make_acdc(tmp.path(), "snow", "val", 2);
  auto all = make_dataset("acdc", tmp.path());
  ASSERT_EQ(all->size(), 7u);
  EXPECT_THAT(all->pairs()[0].image.string(), HasSubstr("/fog/"));
  EXPECT_THAT(all->pairs()[6].image.string(), HasSubstr("/snow/"));
  EXPECT_THAT(all->pairs()[0].label.string(), HasSubstr("_gt_labelIds.png"));
  expect_cityscapes_train_ids(all->get(3).label);
  EXPECT_EQ(make_dataset("acdc_night", tmp.path())->size(), 3u);
  DatasetOptions opt;
  opt.acdc_condition = "fog";
  EXPECT_EQ(make_dataset("acdc", tmp.path(), opt)->size(), 2u);
  opt.acdc_condition = "all";
  opt.split = "test";  // test labels are withheld: val
  EXPECT_EQ(make_dataset("acdc", tmp.path(), opt)->size(), 2u);
  opt.split = "val";
  // a named condition without a val folder is an error naming the folder
  EXPECT_THAT(error_of([&] { make_dataset("acdc_fog", tmp.path(), opt); }),
              HasSubstr((tmp.path() / "rgb_anon" / "fog" / "val").string()));
}

TEST(JointTest, CityscapesPlusAcdcIsTheUnion) {
  TempDir tmp;
  make_cityscapes(tmp.path() / "cityscapes", "train", "ulm", 2);
  make_acdc(tmp.path() / "acdc", "rain", "train", 3);
  auto joint = make_dataset("cityscapes+acdc", tmp.path());
  ASSERT_EQ(joint->size(), 5u);
  EXPECT_EQ(joint->num_classes(), 19);
  expect_cityscapes_train_ids(joint->get(1).label);
  expect_cityscapes_train_ids(joint->get(4).label);
  EXPECT_THAT(joint->pairs()[4].image.string(), HasSubstr("rgb_anon"));
  DatasetOptions opt;
  opt.second_root = tmp.path() / "acdc";
  EXPECT_EQ(make_dataset("joint_cs_acdc", tmp.path() / "cityscapes", opt)->size(), 5u);
}

TEST(DadaSegTest, CityscapesLikeLayoutWithLabelIdsOrTrainIds) {
  TempDir tmp;
  const fs::path img = tmp.path() / "leftImg8bit" / "val";
  const fs::path gt = tmp.path() / "gtFine" / "val";
  put_image(img / "10" / "001" / "0012.png", test_image({6, 3}));
  put_grey(gt / "10" / "001" / "0012_labelIds.png", cityscapes_ids());
  put_image(img / "10" / "002" / "0040_leftImg8bit.jpg", test_image({6, 3}));
  cv::Mat train_ids(3, 6, CV_8UC1, cv::Scalar(255));
  train_ids.at<uint8_t>(1, 0) = 5;
  put_grey(gt / "10" / "002" / "0040_labelTrainIds.png", train_ids);
  DatasetOptions opt;
  opt.split = "test";
  auto ds = make_dataset("dadaseg", tmp.path(), opt);
  ASSERT_EQ(ds->size(), 2u);
  expect_cityscapes_train_ids(ds->get(0).label);
  const cv::Mat l = ds->get(1).label;
  EXPECT_EQ(l.at<int32_t>(1, 0), 5);
  EXPECT_EQ(l.at<int32_t>(1, 1), -1);
  opt.split = "train";
  EXPECT_THAT(error_of([&] { make_dataset("dada", tmp.path(), opt); }), HasSubstr("test set"));
  fs::remove(gt / "10" / "002" / "0040_labelTrainIds.png");
  opt.split = "val";
  EXPECT_THAT(error_of([&] { make_dataset("dadaseg", tmp.path(), opt); }), HasSubstr("0040_leftImg8bit.jpg"));
}

// ---------------------------------------------------------------- plain folder
TEST(FolderTest, ImagesAndMasksWithTheSameStem) {
  TempDir tmp;
  for (int i = 0; i < 3; ++i) {
    put_image(tmp.path() / "images" / ("s" + std::to_string(i) + ".jpg"), test_image({5, 4}, i));
    cv::Mat m(4, 5, CV_8UC1, cv::Scalar(i));
    m.at<uint8_t>(0, 0) = 255;
    put_grey(tmp.path() / "masks" / ("s" + std::to_string(i) + ".png"), m);
  }
  DatasetOptions opt;
  EXPECT_THAT(error_of([&] { make_dataset("folder", tmp.path(), opt); }), HasSubstr("number of classes"));
  opt.num_classes = 3;
  auto ds = make_dataset("folder", tmp.path(), opt);
  ASSERT_EQ(ds->size(), 3u);
  EXPECT_EQ(ds->num_classes(), 3);
  EXPECT_EQ(ds->get(2).label.at<int32_t>(2, 2), 2);
  EXPECT_EQ(ds->get(2).label.at<int32_t>(0, 0), -1);
  opt.num_classes = 2;  // id 2 is out of range now
  auto small = make_dataset("folder", tmp.path(), opt);
  const std::string e = error_of([&] { small->get(2); });
  EXPECT_THAT(e, HasSubstr("s2.png"));
  EXPECT_THAT(e, HasSubstr("value 2"));
  // a size mismatch between image and mask is named
  put_grey(tmp.path() / "masks" / "s1.png", cv::Mat(3, 3, CV_8UC1, cv::Scalar(0)));
  EXPECT_THAT(error_of([&] { small->get(1); }), HasSubstr("s1.png"));
  put_image(tmp.path() / "images" / "s9.png", test_image({5, 4}));
  EXPECT_THAT(error_of([&] { make_dataset("folder", tmp.path(), opt); }), HasSubstr("s9.png"));
}

// ---------------------------------------------------------------- data roots
// --data-root may be the dataset's own folder or the folder that holds it under the name SegmenTron
// uses (its `root`: the folder holding Trans10K_cls12/; its datasets/ folder for the others).
TEST(DataRootTest, TheFolderThatHoldsTheDatasetIsAcceptedToo) {
  TempDir tmp;
  make_trans10k(tmp.path() / "seg" / "Trans10K_cls12", "train", {"a", "b"});
  make_trans10k(tmp.path() / "datasets" / "transparent" / "Trans10K_cls12", "train", {"c"});
  make_stanford(tmp.path() / "datasets" / "stanford2d3d");
  make_cityscapes(tmp.path() / "datasets" / "cityscapes", "train", "ulm", 2);
  make_acdc(tmp.path() / "datasets" / "acdc", "fog", "train", 3);
  put_image(tmp.path() / "dada" / "DADA_seg" / "leftImg8bit" / "val" / "1" / "001" / "0001.png", test_image({6, 3}));
  put_grey(tmp.path() / "dada" / "DADA_seg" / "gtFine" / "val" / "1" / "001" / "0001_labelIds.png", cityscapes_ids());

  auto t10k = make_dataset("trans10k", tmp.path() / "seg");
  ASSERT_EQ(t10k->size(), 2u);
  EXPECT_EQ(t10k->pairs()[0].image, tmp.path() / "seg" / "Trans10K_cls12" / "train" / "images" / "a.jpg");
  EXPECT_EQ(make_dataset("trans10k", tmp.path() / "seg" / "Trans10K_cls12")->size(), 2u);  // the folder itself
  EXPECT_EQ(make_dataset("trans10k", tmp.path() / "datasets")->size(), 1u);  // SegmenTron's datasets/
  const fs::path d = tmp.path() / "datasets";
  EXPECT_EQ(make_dataset("stanford2d3d", d)->size(), 6u);
  EXPECT_EQ(make_dataset("stanford2d3d", d / "stanford2d3d")->size(), 6u);
  EXPECT_EQ(make_dataset("cityscapes", d)->size(), 2u);
  EXPECT_EQ(make_dataset("acdc", d)->size(), 3u);
  EXPECT_EQ(make_dataset("acdc_fog", d / "acdc")->size(), 3u);
  EXPECT_EQ(make_dataset("cityscapes+acdc", d)->size(), 5u);
  DatasetOptions test;
  test.split = "test";
  auto dada = make_dataset("dadaseg", tmp.path() / "dada", test);
  ASSERT_EQ(dada->size(), 1u);
  expect_cityscapes_train_ids(dada->get(0).label);
}

TEST(DataRootTest, ANeitherFolderErrorNamesBothPathsTried) {
  TempDir tmp;
  ensure_directory(tmp.path() / "empty");
  const fs::path r = tmp.path() / "empty";
  std::string e = error_of([&] { make_dataset("trans10k", r); });
  EXPECT_THAT(e, HasSubstr("'" + r.string() + "'"));
  EXPECT_THAT(e, HasSubstr((r / "train" / "images").string()));
  EXPECT_THAT(e, HasSubstr("'" + (r / "Trans10K_cls12").string() + "'"));
  EXPECT_THAT(e, HasSubstr((r / "Trans10K_cls12" / "train" / "images").string()));
  // a Trans10K_cls12 folder without the split asked for is not taken for the dataset either
  make_trans10k(r / "Trans10K_cls12", "train", {"a"});
  DatasetOptions val;
  val.split = "val";
  e = error_of([&] { make_dataset("trans10k", r, val); });
  EXPECT_THAT(e, HasSubstr((r / "validation" / "images").string()));
  EXPECT_THAT(e, HasSubstr((r / "Trans10K_cls12" / "validation" / "images").string()));
  e = error_of([&] { make_dataset("stanford2d3d", r); });
  EXPECT_THAT(e, HasSubstr((r / "area_1").string()));
  EXPECT_THAT(e, HasSubstr((r / "stanford2d3d" / "area_1").string()));
  e = error_of([&] { make_dataset("cityscapes", r); });
  EXPECT_THAT(e, HasSubstr((r / "leftImg8bit").string()));
  EXPECT_THAT(e, HasSubstr((r / "cityscapes" / "leftImg8bit").string()));
  e = error_of([&] { make_dataset("acdc", r); });
  EXPECT_THAT(e, HasSubstr((r / "rgb_anon").string()));
  EXPECT_THAT(e, HasSubstr((r / "acdc" / "rgb_anon").string()));
  DatasetOptions test;
  test.split = "test";
  e = error_of([&] { make_dataset("dadaseg", r, test); });
  EXPECT_THAT(e, HasSubstr((r / "leftImg8bit").string()));
  EXPECT_THAT(e, HasSubstr((r / "DADA_seg" / "leftImg8bit").string()));
  // the dataset's own folder wins when both would do
  make_trans10k(r, "train", {"own1", "own2", "own3"});
  EXPECT_EQ(make_dataset("trans10k", r)->size(), 3u);
}

TEST(RegistryTest, NamesAndAliases) {
  EXPECT_EQ(canonical_dataset_name("transparent11"), "trans10k");
  EXPECT_EQ(canonical_dataset_name("Cityscape"), "cityscapes");
  EXPECT_EQ(canonical_dataset_name("DADA"), "dadaseg");
  EXPECT_EQ(dataset_classes("acdc_snow").num_classes(), 19);
  EXPECT_EQ(dataset_classes("stanford2d3d").num_classes(), 13);
  EXPECT_EQ(dataset_classes("folder", 5).num_classes(), 5);
  const std::string e = error_of([] { canonical_dataset_name("densepass"); });
  EXPECT_THAT(e, HasSubstr("densepass"));
  EXPECT_THAT(e, HasSubstr("trans10k"));
  EXPECT_EQ(dataset_names().size(), 11u);
}

}  // namespace
}  // namespace t4t
