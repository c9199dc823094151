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

// ---------------------------------------------------------------------------------------------
// Crafted files (issue 38): whatever a file holds, reading it ends in a value or a t4t::Error.

namespace {
std::string repeat(const std::string& s, size_t n) {
  std::string out;
  out.reserve(s.size() * n);
  for (size_t k = 0; k < n; ++k) out += s;
  return out;
}
std::string le(uint64_t v, int n) {
  std::string out;
  for (int k = 0; k < n; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}
// Writes `pkl` as the data.pkl of an archive in `dir` and returns the reader's error for it.
std::string pickle_error(const TempDir& dir, const std::string& name, const std::string& pkl,
                         const std::vector<std::pair<std::string, std::string>>& records = {}) {
  const std::string path = (dir.path() / name).string();
  write_archive(path, pkl, records);
  return error_of([&] { read_torch_file(path); });
}
// A zip that ends in a zip64 locator pointing at `z64`, after `body` (which starts at byte 30, behind a
// local header), and an end record whose 0xffff/0xffffffff fields send the reader to zip64.
std::string zip64_file(uint64_t z64, const std::string& body = "") {
  std::string d = "PK\x03\x04"s + std::string(26, '\0') + body;
  d += le(0x07064b50, 4) + le(0, 4) + le(z64, 8) + le(1, 4);                              // locator
  d += le(0x06054b50, 4) + le(0, 4) + le(0xffff, 2) + le(0xffff, 2) + le(0xffffffff, 4) +  // end record
       le(0xffffffff, 4) + le(0, 2);
  return d;
}
// A zip64 end record (56 bytes) with the given directory fields.
std::string zip64_record(uint64_t entries, uint64_t cd_size, uint64_t cd_offset) {
  return le(0x06064b50, 4) + le(44, 8) + le(45, 2) + le(45, 2) + le(0, 4) + le(0, 4) + le(entries, 8) +
         le(entries, 8) + le(cd_size, 8) + le(cd_offset, 8);
}
}  // namespace

TEST(CheckpointErrors, DeeplyNestedPicklesAreRefusedNotACrash) {
  TempDir dir;
  const size_t million = 1000000;
  // each builds a million levels with a stack of constant size (the ones with memo entries build a
  // list and then grow it, so its depth is not known when it is made), or a growing one (APPENDS)
  const std::vector<std::pair<std::string, std::string>> deep = {
      {"tuples.pth", "\x80\x02)"s + repeat("\x85", million) + "."},
      {"lists.pth", "\x80\x02]q\x00"s + repeat("]q\x01" "a0h\x01", million) + "0h\x00."s},
      {"dicts.pth", "\x80\x02}q\x00"s + repeat("K\x00}q\x01s0h\x01"s, million) + "0h\x00."s},
      {"appends.pth", "\x80\x02]"s + repeat("(]", million) + repeat("e", million) + "."},
  };
  for (const auto& [name, pkl] : deep) {
    const std::string msg = pickle_error(dir, name, pkl);
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find("more than 1000 levels deep"), std::string::npos) << name << ": " << msg;
  }
  // rejected before STOP, and dropped by a POP: the deep value is freed without recursion
  std::string msg = pickle_error(dir, "unfinished.pth", "\x80\x02)"s + repeat("\x85", million));
  EXPECT_NE(msg.find("ends early"), std::string::npos) << msg;
  const std::string popped = (dir.path() / "popped.pth").string();
  write_archive(popped, "\x80\x02)"s + repeat("\x85", million) + "0N.");
  EXPECT_EQ(read_torch_file(popped)->kind, pickle::Kind::None);
  // the limit is 1000 values on a path from the root: 1000 are read (and written back), 1001 are not
  const std::string ok = (dir.path() / "deep1000.pth").string();
  write_archive(ok, "\x80\x02N"s + repeat("\x85", 999) + ".");
  const auto root = read_torch_file(ok);
  EXPECT_EQ(root->kind, pickle::Kind::Tuple);
  write_torch_file((dir.path() / "again.pth").string(), *root);
  EXPECT_EQ(read_torch_file((dir.path() / "again.pth").string())->kind, pickle::Kind::Tuple);
  msg = pickle_error(dir, "deep1001.pth", "\x80\x02N"s + repeat("\x85", 1000) + ".");
  EXPECT_NE(msg.find("more than 1000 levels deep"), std::string::npos) << msg;
  // what `t4t info --checkpoint` says about such a file: an error naming the file and the limit
  std::string out;
  const std::string cmd = (build_dir() / "t4t").string() + " info --checkpoint " + (dir.path() / "lists.pth").string();
  EXPECT_EQ(run_command(cmd, &out), 1) << out;
  EXPECT_NE(out.find("lists.pth"), std::string::npos) << out;
  EXPECT_NE(out.find("1000 levels"), std::string::npos) << out;
}

TEST(CheckpointErrors, CyclicAndExplodingPicklesAreRefused) {
  TempDir dir;
  // a list appended to itself (DUP, APPEND), a dict that is its own BUILD state
  for (const auto& [name, pkl] : std::vector<std::pair<std::string, std::string>>{
           {"cycle_list.pth", "\x80\x02]2a."s}, {"cycle_dict.pth", "\x80\x02}2b."s},
           {"cycle_memo.pth", "\x80\x02]q\x00K\x01h\x00\x86" "a."s}}) {
    const std::string msg = pickle_error(dir, name, pkl);
    EXPECT_NE(msg.find(name), std::string::npos) << msg;
    EXPECT_NE(msg.find("contains itself"), std::string::npos) << name << ": " << msg;
  }
  // 100 levels of pairs of one shared value: 2^100 values written out ("billion laughs")
  const std::string msg = pickle_error(dir, "laughs.pth", "\x80\x02N"s + repeat("2\x86", 100) + ".");
  EXPECT_NE(msg.find("laughs.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("more than 16777216 values"), std::string::npos) << msg;
}

TEST(CheckpointErrors, Zip64OffsetsNearTwoToThe64AreRefused) {
  TempDir dir;
  const auto error_for = [&](const std::string& bytes) {
    const std::string path = (dir.path() / "z64.pth").string();
    write_file_atomically(path, bytes);
    return error_of([&] { read_torch_file(path); });
  };
  // the locator's offset is where z64 + 56 wraps around to a small number, or just below 2^64
  for (uint64_t z64 : {~uint64_t(0) - 55, ~uint64_t(0) - 19, ~uint64_t(0), uint64_t(1) << 63}) {
    const std::string msg = error_for(zip64_file(z64));
    EXPECT_NE(msg.find("z64.pth"), std::string::npos) << msg;
    EXPECT_NE(msg.find("zip64 locator points at offset " + std::to_string(z64)), std::string::npos) << msg;
  }
  // a zip64 record at byte 30 whose directory offset plus size wraps around
  std::string msg = error_for(zip64_file(30, zip64_record(1, 64, ~uint64_t(0) - 15)));
  EXPECT_NE(msg.find("lies outside the file"), std::string::npos) << msg;
  msg = error_for(zip64_file(30, zip64_record(1, ~uint64_t(0), 30)));
  EXPECT_NE(msg.find("lies outside the file"), std::string::npos) << msg;
  // billions of directory entries claimed in an empty directory
  msg = error_for(zip64_file(30, zip64_record(uint64_t(1) << 62, 0, 30)));
  EXPECT_NE(msg.find("claims 4611686018427387904 records"), std::string::npos) << msg;
  // a real archive (PyTorch writes a zip64 end record too) read through its zip64 record; then
  // with 2^62 entries there, and with 65534 in its plain end record, in a directory of eight
  const std::string real = read_file(fixture("pvtv2_b1_single_io_256x256.pth"));
  const size_t eocd = real.rfind("PK\x05\x06"s), z64 = real.rfind("PK\x06\x06"s);
  ASSERT_NE(eocd, std::string::npos);
  ASSERT_NE(z64, std::string::npos);
  std::string via64 = real;
  via64.replace(eocd + 8, 12, "\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff\xff"s);
  EXPECT_EQ(state_dict_from(read_torch_bytes(via64, "via64"), "via64").size(),
            state_dict_from(read_torch_bytes(real, "real"), "real").size());
  via64.replace(z64 + 24, 16, le(uint64_t(1) << 62, 8) + le(uint64_t(1) << 62, 8));
  msg = error_for(via64);
  EXPECT_NE(msg.find("claims 4611686018427387904 records"), std::string::npos) << msg;
  std::string many = real;
  many.replace(eocd + 8, 4, "\xfe\xff\xfe\xff"s);
  msg = error_for(many);
  EXPECT_NE(msg.find("claims 65534 records, more than"), std::string::npos) << msg;
}

TEST(CheckpointErrors, HugeCountsInThePickleAreRefusedBeforeAllocating) {
  TempDir dir;
  // strings and bytes claiming 2^63 and 2^64 - 1 bytes
  std::string msg = pickle_error(dir, "str8.pth", "\x80\x04\x8d"s + le(uint64_t(1) << 63, 8) + "abc.");
  EXPECT_NE(msg.find("str8.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("string of 9223372036854775808 bytes runs past the end"), std::string::npos) << msg;
  msg = pickle_error(dir, "bytes8.pth", "\x80\x04\x8e"s + le(~uint64_t(0), 8) + "abc.");
  EXPECT_NE(msg.find("runs past the end"), std::string::npos) << msg;
  msg = pickle_error(dir, "str4.pth", "\x80\x02X\xff\xff\xff\xff"s + "abc.");
  EXPECT_NE(msg.find("string of 4294967295 bytes"), std::string::npos) << msg;
  // a memo slot 4 billion
  msg = pickle_error(dir, "memo.pth", "\x80\x02Nr\xff\xff\xff\xff."s);
  EXPECT_NE(msg.find("memo index 4294967295 is beyond the limit"), std::string::npos) << msg;
  // more values or MARKs than the stack may hold
  msg = pickle_error(dir, "stack.pth", "\x80\x02"s + repeat("N", (1 << 20) + 1) + ".");
  EXPECT_NE(msg.find("more than 1048576 values"), std::string::npos) << msg;
  msg = pickle_error(dir, "marks.pth", "\x80\x02"s + repeat("(", (1 << 20) + 1) + ".");
  EXPECT_NE(msg.find("more than 1048576 open MARKs"), std::string::npos) << msg;
  // a storage of 2^62 floats in a record of 16 bytes
  const auto tensor_pickle = [](const std::string& numel, const std::string& size, const std::string& stride) {
    return "\x80\x02}(X\x01\x00\x00\x00w"s + "ctorch._utils\n_rebuild_tensor_v2\n("s +
           "(X\x07\x00\x00\x00storagectorch\nFloatStorage\nX\x01\x00\x00\x00"s + "0"s + "X\x03\x00\x00\x00"s +
           "cpu"s + numel + "tQK\x00"s + size + stride + "\x89)tRu."s;
  };
  msg = pickle_error(dir, "numel.pth", tensor_pickle("\x8a\x08"s + le(uint64_t(1) << 62, 8), "K\x04\x85", "K\x01\x85"),
                     {{"data/0", std::string(16, '\0')}});
  EXPECT_NE(msg.find("fewer than the 4611686018427387904 elements"), std::string::npos) << msg;
  // a view whose (size - 1) * stride is 2^64, which wraps around to 0: element 0 of the storage
  // would pass an unchecked bound
  const std::string two32 = "\x8a\x05"s + le(uint64_t(1) << 32, 5), two32_plus1 = "\x8a\x05"s + le((uint64_t(1) << 32) + 1, 5);
  msg = pickle_error(dir, "wrap.pth", tensor_pickle("K\x04", two32_plus1 + "\x85", two32 + "\x85"),
                     {{"data/0", std::string(16, '\0')}});
  EXPECT_NE(msg.find("wrap.pth"), std::string::npos) << msg;
  EXPECT_NE(msg.find("reaches beyond element 2^63 of a storage of 4 elements"), std::string::npos) << msg;
  // a view of 2^60 elements (stride 0, inside the storage) is more than any checkpoint holds
  msg = pickle_error(dir, "numel_view.pth",
                     tensor_pickle("K\x04", "\x8a\x08"s + le(uint64_t(1) << 30, 8) + "\x8a\x08"s + le(uint64_t(1) << 30, 8) + "\x86",
                                   "K\x00K\x00\x86"s),
                     {{"data/0", std::string(16, '\0')}});
  EXPECT_NE(msg.find("more than 2^40 elements"), std::string::npos) << msg;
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
