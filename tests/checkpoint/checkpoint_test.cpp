// Reading and writing torch.save checkpoints: the fixtures, round trips, and every kind of bad file.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <caffe2/serialize/inline_container.h>

#include <cmath>
#include <fstream>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/checkpoint/model_config.h"
#include "t4t/core/error.h"
#include "t4t/core/fs.h"
#include "t4t/model/trans4trans.h"
#include "test_util.h"

using namespace t4t;
using namespace std::string_literals;

namespace {
std::string fixture(const std::string& name) { return (reference_dir() / name).string(); }

// Writes a zip archive with the given data.pkl and storages, as torch.save lays it out.
void write_archive(const std::string& path, const std::string& pkl,
                   const std::vector<std::pair<std::string, std::string>>& records = {}) {
  caffe2::serialize::PyTorchStreamWriter writer(path);
  writer.writeRecord("data.pkl", pkl.data(), pkl.size());
  for (const auto& [name, bytes] : records) writer.writeRecord(name, bytes.data(), bytes.size());
  writer.writeEndOfFile();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT a t4t::Error: ") + e.what();
  }
  return "no error";
}
}  // namespace

TEST(Checkpoint, ReadsWrappedAndBareReferenceCheckpoints) {
  auto root = read_torch_file(fixture("pvt_tiny_dual_e64_c12_c13.pth"));
  ASSERT_EQ(root->kind, pickle::Kind::Dict);
  ASSERT_NE(root->get("epoch"), nullptr);
  EXPECT_EQ(root->get("epoch")->i, 100);
  const StateDict sd = state_dict_from(root, "x");
  EXPECT_EQ(sd.size(), 312u);
  EXPECT_EQ(sd.entries.front().first, "encoder.pos_embed1");
  EXPECT_EQ(sd.entries.back().first, "fpt_head_2.pred.bias");
  EXPECT_NE(sd.metadata, nullptr) << "state_dict._metadata is kept";
  const StateDict bare = load_state_dict(fixture("pvtv2_b1_single_e64_c19.pth"));
  EXPECT_EQ(bare.size(), 262u);
  EXPECT_EQ(bare.find("fpt_head.pred.weight")->sizes(), (c10::IntArrayRef{19, 64, 1, 1}));
}

TEST(Checkpoint, RoundTripKeepsKeysOrderDtypesValuesAndViews) {
  TempDir dir;
  torch::manual_seed(3);
  StateDict sd;
  sd.insert("z.first", torch::randn({3, 4}));
  sd.insert("a.half", torch::randn({5}).to(torch::kFloat16));
  sd.insert("m.bf16", torch::randn({2, 3}).to(torch::kBFloat16));
  sd.insert("m.long", torch::arange(7, torch::kInt64));
  sd.insert("m.bool", torch::tensor({true, false, true}));
  sd.insert("m.scalar", torch::tensor(2.5));
  sd.insert("m.empty", torch::empty({0, 3}));
  // views into one storage with an offset and strides, as PyTorch saves slices and transposes
  torch::Tensor base = torch::arange(24, torch::kFloat32).reshape({4, 6});
  sd.insert("v.transposed", base.t());
  sd.insert("v.slice", base.slice(1, 2, 5));
  sd.insert("v.row", base[3]);
  const std::string path = (dir.path() / "rt.pth").string();
  save_state_dict(path, sd, /*wrap=*/true, {{"epoch", pickle::Value::integer(7)}, {"best_miou", pickle::Value::floating(0.5)}});
  auto root = read_torch_file(path);
  EXPECT_EQ(root->get("epoch")->i, 7);
  EXPECT_DOUBLE_EQ(root->get("best_miou")->f, 0.5);
  const StateDict back = state_dict_from(root, path);
  ASSERT_EQ(back.size(), sd.size());
  for (size_t i = 0; i < sd.size(); ++i) {
    EXPECT_EQ(back.entries[i].first, sd.entries[i].first);
    const auto& a = sd.entries[i].second;
    const auto& b = back.entries[i].second;
    EXPECT_EQ(a.scalar_type(), b.scalar_type()) << sd.entries[i].first;
    EXPECT_EQ(a.sizes(), b.sizes()) << sd.entries[i].first;
    EXPECT_EQ(a.strides(), b.strides()) << sd.entries[i].first;
    EXPECT_EQ(a.storage_offset(), b.storage_offset()) << sd.entries[i].first;
    EXPECT_TRUE(a.equal(b)) << sd.entries[i].first;
  }
  // the three views still share one storage
  const auto* t = back.find("v.transposed");
  const auto* s = back.find("v.slice");
  EXPECT_EQ(t->storage().data(), s->storage().data());
  // writing what we read gives the same bytes: nothing is lost or reordered
  const std::string path2 = (dir.path() / "rt2.pth").string();
  write_torch_file(path2, *root);
  EXPECT_EQ(read_file(path), read_file(path2));
}

TEST(Checkpoint, RewritingTheReferenceCheckpointIsLossless) {
  TempDir dir;
  auto root = read_torch_file(fixture("pvt_tiny_dual_e64_c12_c13.pth"));
  const std::string out = (dir.path() / "again.pth").string();
  write_torch_file(out, *root);
  const StateDict a = load_state_dict(fixture("pvt_tiny_dual_e64_c12_c13.pth"));
  const StateDict b = load_state_dict(out);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.entries[i].first, b.entries[i].first);
    EXPECT_TRUE(a.entries[i].second.equal(b.entries[i].second));
  }
  // our pickle has the structure torch.save gives: one storage record per tensor and data.pkl first
  caffe2::serialize::PyTorchStreamReader reader(out);
  EXPECT_TRUE(reader.hasRecord("data.pkl"));
  EXPECT_TRUE(reader.hasRecord("data/0"));
  EXPECT_TRUE(reader.hasRecord("data/311"));
  EXPECT_FALSE(reader.hasRecord("data/312"));
}

TEST(Checkpoint, StrictAndNonStrictLoadingReportProblems) {
  ModelConfig config;
  config.encoder = "pvtv2_b1";
  config.classes = {19};
  Trans4Trans model(config);
  StateDict sd = load_state_dict(fixture("pvtv2_b1_single_e64_c19.pth"));
  StateDict broken;
  for (const auto& [k, t] : sd.entries)
    if (k != "encoder.norm4.bias") broken.insert(k, t);
  broken.insert("extra.weight", torch::zeros({2}));
  broken.insert("fpt_head.pred.bias", torch::zeros({5}));
  const auto before = model->heads[0]->pred->bias.clone();
  const std::string msg = error_of([&] { load_into(*model, broken, true, "broken.pth"); });
  EXPECT_NE(msg.find("broken.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("encoder.norm4.bias"), std::string::npos) << msg;
  EXPECT_NE(msg.find("extra.weight"), std::string::npos) << msg;
  EXPECT_NE(msg.find("fpt_head.pred.bias"), std::string::npos) << msg;
  EXPECT_TRUE(model->heads[0]->pred->bias.equal(before)) << "a failed strict load changes nothing";
  const LoadReport r = load_into(*model, broken, false, "broken.pth");
  EXPECT_EQ(r.missing, std::vector<std::string>{"encoder.norm4.bias"});
  EXPECT_EQ(r.unexpected, std::vector<std::string>{"extra.weight"});
  ASSERT_EQ(r.mismatched.size(), 1u);
  EXPECT_EQ(r.loaded, sd.size() - 2);
  EXPECT_TRUE(model->encoder->norm[0]->weight.equal(*sd.find("encoder.norm1.weight")));
}

TEST(Checkpoint, HalfPrecisionCheckpointsLoadAsFloat32) {
  TempDir dir;
  StateDict sd = load_state_dict(fixture("pvtv2_b1_single_e64_c19.pth"));
  for (auto& [k, t] : sd.entries) t = t.to(torch::kFloat16);
  const std::string path = (dir.path() / "half.pth").string();
  save_state_dict(path, sd, false);
  ModelConfig config;
  config.encoder = "pvtv2_b1";
  config.classes = {19};
  Trans4Trans model(config);
  load_into(*model, load_state_dict(path), true, path);
  EXPECT_EQ(model->heads[0]->pred->weight.scalar_type(), torch::kFloat32);
  EXPECT_TRUE(model->heads[0]->pred->weight.equal(sd.find("fpt_head.pred.weight")->to(torch::kFloat32)));
}

TEST(Checkpoint, AveragingIsTheElementwiseMeanAndKeepsOrderDtypesAndCounters) {
  StateDict a, b, c;
  a.insert("w", torch::tensor({1.0f, 2.0f}));
  a.insert("h", torch::tensor({1.0, 3.0}).to(torch::kFloat16));
  a.insert("bn.num_batches_tracked", torch::tensor(int64_t{10}));
  b.insert("bn.num_batches_tracked", torch::tensor(int64_t{20}));  // another order: keys, not positions
  b.insert("w", torch::tensor({3.0f, 6.0f}));
  b.insert("h", torch::tensor({2.0, 5.0}).to(torch::kFloat16));
  c.insert("w", torch::tensor({5.0f, 1.0f}));
  c.insert("h", torch::tensor({3.0, 4.0}).to(torch::kFloat16));
  c.insert("bn.num_batches_tracked", torch::tensor(int64_t{30}));
  const StateDict m = average_state_dicts({a, b, c}, {"a.pth", "b.pth", "c.pth"});
  ASSERT_EQ(m.size(), 3u);
  EXPECT_EQ(m.entries[0].first, "w");
  EXPECT_EQ(m.entries[2].first, "bn.num_batches_tracked");
  EXPECT_TRUE(m.find("w")->equal(torch::tensor({3.0f, 3.0f})));
  EXPECT_EQ(m.find("h")->scalar_type(), torch::kFloat16);
  EXPECT_TRUE(m.find("h")->equal(torch::tensor({2.0, 4.0}).to(torch::kFloat16)));
  EXPECT_EQ(m.find("bn.num_batches_tracked")->item<int64_t>(), 10) << "integer tensors come from the first";
  // one state dict averages to itself
  EXPECT_TRUE(average_state_dicts({a}, {"a.pth"}).find("w")->equal(*a.find("w")));
}

TEST(Checkpoint, WeightedAveragingCountsEachDictByItsWeight) {
  StateDict a, b;
  a.insert("w", torch::tensor({1.0f, 2.0f}));
  a.insert("n", torch::tensor(int64_t{7}));
  b.insert("w", torch::tensor({5.0f, 10.0f}));
  b.insert("n", torch::tensor(int64_t{9}));
  // a counts three times: (3 * a + b) / 4, the same as listing a three times
  const StateDict m = average_state_dicts({a, b}, {"a.pth", "b.pth"}, {3.0, 1.0});
  EXPECT_TRUE(m.find("w")->equal(torch::tensor({2.0f, 4.0f})));
  EXPECT_TRUE(m.find("w")->equal(*average_state_dicts({a, a, a, b}, {"a", "a", "a", "b"}).find("w")));
  EXPECT_EQ(m.find("n")->item<int64_t>(), 7);
  // only the ratio matters
  EXPECT_TRUE(average_state_dicts({a, b}, {"a.pth", "b.pth"}, {0.75, 0.25}).find("w")->equal(*m.find("w")));
  std::string msg = error_of([&] { average_state_dicts({a, b}, {"a.pth", "b.pth"}, {1.0}); });
  EXPECT_NE(msg.find("1 given for 2 checkpoints"), std::string::npos) << msg;
  // a negative weight extrapolates: 1.5 a - 0.5 b, half a step beyond a, away from b
  EXPECT_TRUE(average_state_dicts({a, b}, {"a.pth", "b.pth"}, {1.5, -0.5}).find("w")->equal(torch::tensor({-1.0f, -2.0f})));
  // a zero weight leaves that dict out
  EXPECT_TRUE(average_state_dicts({a, b}, {"a.pth", "b.pth"}, {1.0, 0.0}).find("w")->equal(*a.find("w")));
  // weights summing to zero or less have no mean
  msg = error_of([&] { average_state_dicts({a, b}, {"a.pth", "b.pth"}, {-1.0, 1.0}); });
  EXPECT_NE(msg.find("sum to 0"), std::string::npos) << msg;
  EXPECT_NE(msg.find("positive sum"), std::string::npos) << msg;
  msg = error_of([&] { average_state_dicts({a, b}, {"a.pth", "b.pth"}, {-2.0, 1.0}); });
  EXPECT_NE(msg.find("sum to -1"), std::string::npos) << msg;
  msg = error_of([&] { average_state_dicts({a, b}, {"a.pth", "b.pth"}, {NAN, 1.0}); });
  EXPECT_NE(msg.find("'a.pth'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a finite number"), std::string::npos) << msg;
}

TEST(CheckpointErrors, AveragingCheckpointsOfDifferentModels) {
  StateDict a, b, c;
  a.insert("w", torch::zeros({2, 3}));
  b.insert("w", torch::zeros({3, 2}));
  c.insert("w", torch::zeros({2, 3}));
  c.insert("extra", torch::zeros({1}));
  std::string msg = error_of([&] { average_state_dicts({a, b}, {"a.pth", "b.pth"}); });
  EXPECT_NE(msg.find("'w'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("b.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[3, 2]"), std::string::npos) << msg;
  msg = error_of([&] { average_state_dicts({a, c}, {"a.pth", "c.pth"}); });
  EXPECT_NE(msg.find("'extra'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("c.pth"), std::string::npos) << msg;
  msg = error_of([&] { average_state_dicts({c, a}, {"c.pth", "a.pth"}); });
  EXPECT_NE(msg.find("lacks tensor 'extra'"), std::string::npos) << msg;
  msg = error_of([&] { average_state_dicts({}, {}); });
  EXPECT_NE(msg.find("no state dicts"), std::string::npos) << msg;
}

TEST(CheckpointErrors, TruncatedFile) {
  TempDir dir;
  const std::string bytes = read_file(fixture("pvtv2_b1_single_io_256x256.pth"));
  for (size_t cut : {size_t(10), bytes.size() / 2, bytes.size() - 30}) {
    const std::string path = (dir.path() / "cut.pth").string();
    write_file_atomically(path, bytes.substr(0, cut));
    const std::string msg = error_of([&] { read_torch_file(path); });
    EXPECT_NE(msg.find("cut.pth"), std::string::npos) << cut << ": " << msg;
    EXPECT_EQ(msg.find("NOT a t4t::Error"), std::string::npos) << msg;
  }
}

TEST(CheckpointErrors, NotACheckpointLegacyAndEmpty) {
  TempDir dir;
  write_file_atomically(dir.path() / "text.pth", "this is not a checkpoint at all");
  EXPECT_NE(error_of([&] { read_torch_file((dir.path() / "text.pth").string()); }).find("not a checkpoint"), std::string::npos);
  // torch.save(_use_new_zipfile_serialization=False): a bare pickle starting with PROTO 2
  write_file_atomically(dir.path() / "legacy.pth", "\x80\x02\x8a\x0a"s + "lmagic"s + "\x19."s);
  EXPECT_NE(error_of([&] { read_torch_file((dir.path() / "legacy.pth").string()); }).find("legacy"), std::string::npos);
  write_file_atomically(dir.path() / "empty.pth", "");
  EXPECT_NE(error_of([&] { read_torch_file((dir.path() / "empty.pth").string()); }).find("empty"), std::string::npos);
  EXPECT_NE(error_of([&] { read_torch_file((dir.path() / "missing.pth").string()); }).find("not found"), std::string::npos);
}

TEST(CheckpointErrors, PickleNamingUnsupportedCode) {
  TempDir dir;
  const std::string path = (dir.path() / "evil.pth").string();
  // cos\nsystem\n(S'echo hi'\ntR.  -- what a malicious pickle looks like
  write_archive(path, "\x80\x02"s + "cos\nsystem\nX\x07\x00\x00\x00"s + "echo hi"s + "\x85R."s);
  const std::string msg = error_of([&] { read_torch_file(path); });
  EXPECT_NE(msg.find("os.system"), std::string::npos) << msg;
  EXPECT_NE(msg.find("evil.pth"), std::string::npos) << msg;
}

TEST(CheckpointErrors, StorageProblems) {
  TempDir dir;
  // a tensor whose view reaches past its storage must be rejected, not read out of bounds
  const std::string pkl = "\x80\x02}(X\x01\x00\x00\x00w"s + "ctorch._utils\n_rebuild_tensor_v2\n("s +
                          "(X\x07\x00\x00\x00storagectorch\nFloatStorage\nX\x01\x00\x00\x00"s + "0"s +
                          "X\x03\x00\x00\x00"s + "cpuK\x04tQK\x00K\x03K\x03\x86K\x03K\x01\x86\x89)tRu."s;
  const std::string path = (dir.path() / "oob.pth").string();
  write_archive(path, pkl, {{"data/0", std::string(16, '\0')}});
  std::string msg = error_of([&] { read_torch_file(path); });
  EXPECT_NE(msg.find("storage"), std::string::npos) << msg;
  // the storage record is missing
  const std::string path2 = (dir.path() / "norecord.pth").string();
  write_archive(path2, pkl);
  msg = error_of([&] { read_torch_file(path2); });
  EXPECT_NE(msg.find("data/0"), std::string::npos) << msg;
  // the record is shorter than the storage says
  const std::string path3 = (dir.path() / "short.pth").string();
  write_archive(path3, pkl, {{"data/0", std::string(7, '\0')}});
  msg = error_of([&] { read_torch_file(path3); });
  EXPECT_NE(msg.find("fewer"), std::string::npos) << msg;
}

TEST(CheckpointErrors, NoStateDictInside) {
  TempDir dir;
  auto root = pickle::Value::dictionary(false);
  root->set("epoch", pickle::Value::integer(3));
  const std::string path = (dir.path() / "nosd.pth").string();
  write_torch_file(path, *root);
  const std::string msg = error_of([&] { load_state_dict(path); });
  EXPECT_NE(msg.find("no state dict"), std::string::npos) << msg;
  EXPECT_NE(msg.find("epoch"), std::string::npos) << msg;
}

TEST(CheckpointErrors, CorruptedBytesNeverCrash) {
  // a cheap in-test fuzz: flip bytes all over a real checkpoint; every outcome is a value or a t4t::Error
  const std::string bytes = read_file(fixture("pvt_tiny_dual_io_224x224.pth"));
  std::mt19937 rng(1);
  for (int trial = 0; trial < 200; ++trial) {
    std::string b = bytes;
    const int flips = 1 + static_cast<int>(rng() % 8);
    for (int f = 0; f < flips; ++f) {
      // corrupt mostly the pickle and the zip structures, which sit at the start and the end
      size_t pos = rng() % 2 ? rng() % 2000 : b.size() - 1 - rng() % 2000;
      b[pos] = static_cast<char>(rng());
    }
    try {
      read_torch_bytes(b, "fuzz");
    } catch (const Error&) {
    }
  }
  SUCCEED();
}

TEST(CheckpointModel, TheModelIsReadFromKeysAndShapes) {
  // the reference's files: PVT v1 with two heads, PVT v2 with one
  const ModelConfig dual = model_config_of(load_state_dict(fixture("pvt_tiny_dual_e64_c12_c13.pth")), "dual");
  EXPECT_EQ(dual.encoder, "pvt_tiny");
  EXPECT_EQ(dual.classes, (std::vector<int>{12, 13}));
  EXPECT_EQ(dual.emb, 64);
  const ModelConfig single = model_config_of(load_state_dict(fixture("pvtv2_b1_single_e64_c19.pth")), "single");
  EXPECT_EQ(single.encoder, "pvtv2_b1");
  EXPECT_EQ(single.classes, (std::vector<int>{19}));
  EXPECT_EQ(single.emb, 64);
  // every encoder of the zoo, other widths and head counts: what was built is what is read back
  const std::vector<std::pair<std::vector<int>, int>> heads = {{{12, 13}, 64}, {{19}, 128}, {{2, 7, 11}, 32}};
  size_t k = 0;
  for (const std::string& name : encoder_names()) {
    ModelConfig c;
    c.encoder = name;
    c.classes = heads[k % heads.size()].first;
    c.emb = heads[k % heads.size()].second;
    ++k;
    Trans4Trans model(c);
    const ModelConfig read = model_config_of(module_state_dict(*model), name);
    EXPECT_EQ(read.encoder, name);
    EXPECT_EQ(read.classes, c.classes) << name;
    EXPECT_EQ(read.emb, c.emb) << name;
  }
}

TEST(CheckpointModel, WhatIsNoKnownModelIsNamed) {
  StateDict sd = load_state_dict(fixture("pvtv2_b1_single_e64_c19.pth"));
  // no head
  StateDict no_head;
  for (const auto& [k, t] : sd.entries)
    if (k.rfind("fpt_head", 0) != 0) no_head.insert(k, t);
  EXPECT_NE(error_of([&] { model_config_of(no_head, "enc.pth"); }).find("'enc.pth' is no Trans4Trans state dict"), std::string::npos);
  // an encoder with a block taken out of its first stage matches none of the zoo
  StateDict shallow;
  for (const auto& [k, t] : sd.entries)
    if (k.rfind("encoder.block1.1.", 0) != 0) shallow.insert(k, t);
  const std::string e = error_of([&] { model_config_of(shallow, "cut.pth"); });
  EXPECT_NE(e.find("'cut.pth'"), std::string::npos) << e;
  EXPECT_NE(e.find("blocks 1,2,2,2"), std::string::npos) << e;
  EXPECT_NE(e.find("pvtv2_b1"), std::string::npos) << e;  // the known ones are listed
  // numbered heads with a gap
  StateDict gap = sd;
  gap.insert("fpt_head_3.pred.weight", torch::zeros({5, 64, 1, 1}));
  EXPECT_NE(error_of([&] { model_config_of(gap, "gap.pth"); }).find("gap.pth"), std::string::npos);
}

TEST(CheckpointModel, TheInputSizeBesideACheckpoint) {
  TempDir dir;
  const std::string ck = (dir.path() / "model.pth").string();
  EXPECT_FALSE(input_size_beside(ck).has_value());
  write_file_atomically(dir.path() / "size.txt", "192x256\n");
  const auto size = input_size_beside(ck);
  ASSERT_TRUE(size.has_value());
  EXPECT_EQ(size->first, 192);
  EXPECT_EQ(size->second, 256);
  write_file_atomically(dir.path() / "size.txt", "big\n");
  const std::string e = error_of([&] { input_size_beside(ck); });
  EXPECT_NE(e.find("size.txt"), std::string::npos) << e;
  EXPECT_NE(e.find("'big'"), std::string::npos) << e;
}
