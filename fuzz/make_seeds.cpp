// Writes the fuzzer's starting corpus: small, valid checkpoints (a bare state dict, a wrapped one
// with extras, views into a shared storage, several dtypes, a zip64 directory), and the crafted
// files of issue 38 that the reader must refuse with an error (deep nesting, cycles, zip64 offsets
// near 2^64, huge counts), so that the fuzzer starts next to each of those checks. Each seed is
// under the 64 KiB that `make fuzz` passes as -max_len.
#include <caffe2/serialize/inline_container.h>
#include <torch/torch.h>

#include <iostream>

#include "t4t/checkpoint/checkpoint.h"
#include "t4t/core/fs.h"

using namespace std::string_literals;

namespace {
std::string repeat(const std::string& s, size_t n) {
  std::string out;
  for (size_t k = 0; k < n; ++k) out += s;
  return out;
}
std::string le(uint64_t v, int n) {
  std::string out;
  for (int k = 0; k < n; ++k) out += static_cast<char>((v >> (8 * k)) & 0xff);
  return out;
}
// An archive as torch.save lays it out, around the given data.pkl and records.
std::string archive(const std::string& pkl, const std::vector<std::pair<std::string, std::string>>& records = {}) {
  std::string out;
  {
    caffe2::serialize::PyTorchStreamWriter writer([&](const void* buf, size_t n) -> size_t {
      out.append(static_cast<const char*>(buf), n);
      return n;
    });
    writer.writeRecord("data.pkl", pkl.data(), pkl.size());
    for (const auto& [name, bytes] : records) writer.writeRecord(name, bytes.data(), bytes.size());
    writer.writeEndOfFile();
  }
  return out;
}
// A state dict {"w": tensor} whose storage holds `numel` floats (in a record of 16 bytes), viewed with
// the given size and stride tuples (pickle opcodes).
std::string tensor_archive(const std::string& numel, const std::string& size, const std::string& stride) {
  const std::string pkl = "\x80\x02}(X\x01\x00\x00\x00w"s + "ctorch._utils\n_rebuild_tensor_v2\n("s +
                          "(X\x07\x00\x00\x00storagectorch\nFloatStorage\nX\x01\x00\x00\x00"s + "0"s +
                          "X\x03\x00\x00\x00"s + "cpu"s + numel + "tQK\x00"s + size + stride + "\x89)tRu."s;
  return archive(pkl, {{"data/0", std::string(16, '\0')}});
}
// A zip ending in a zip64 locator that points at `z64`, with an end record that sends readers there.
std::string zip64_locator_file(uint64_t z64) {
  return "PK\x03\x04"s + std::string(26, '\0') + le(0x07064b50, 4) + le(0, 4) + le(z64, 8) + le(1, 4) +
         le(0x06054b50, 4) + le(0, 4) + le(0xffff, 2) + le(0xffff, 2) + le(0xffffffff, 4) + le(0xffffffff, 4) + le(0, 2);
}
// `bytes` (an archive torch wrote, which carries a zip64 end record) with its plain end record's
// counts set to "see zip64", so that readers take the zip64 path; and with the zip64 record's entry
// count replaced by `entries` when given. Empty when the writer wrote no zip64 record.
std::string via_zip64(std::string bytes, uint64_t entries = 0) {
  const size_t eocd = bytes.rfind("PK\x05\x06"s);
  const size_t z64 = bytes.rfind("PK\x06\x06"s);
  if (eocd == std::string::npos || z64 == std::string::npos) return "";  // no zip64 record: no seed
  bytes.replace(eocd + 8, 12, le(0xffff, 2) + le(0xffff, 2) + le(0xffffffff, 4) + le(0xffffffff, 4));
  if (entries) bytes.replace(z64 + 24, 16, le(entries, 8) + le(entries, 8));
  return bytes;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: make_seeds DIR\n";
    return 2;
  }
  const std::string dir = argv[1];
  t4t::StateDict a;
  a.insert("w", torch::arange(6, torch::kFloat32).reshape({2, 3}));
  a.insert("b", torch::ones({3}, torch::kFloat16));
  t4t::save_state_dict(dir + "/bare.pth", a, false);
  t4t::StateDict b;
  torch::Tensor base = torch::arange(12, torch::kFloat32).reshape({3, 4});
  b.insert("t", base.t());
  b.insert("s", base.slice(1, 1, 3));
  b.insert("i", torch::arange(4, torch::kInt64));
  b.insert("h", torch::zeros({2}, torch::kBFloat16));
  t4t::save_state_dict(dir + "/wrapped.pth", b, true,
                       {{"epoch", t4t::pickle::Value::integer(3)}, {"lr", t4t::pickle::Value::floating(1e-4)},
                        {"name", t4t::pickle::Value::string("x")},
                        {"list", t4t::pickle::Value::list({t4t::pickle::Value::integer(1), t4t::pickle::Value::none()})}});
  const auto seed = [&](const std::string& name, const std::string& bytes) {
    if (!bytes.empty()) t4t::write_file_atomically(dir + "/" + name, bytes);
  };
  const std::string bare = t4t::read_file(dir + "/bare.pth");
  seed("zip64.pth", via_zip64(bare));
  // nesting beyond the limit of 1000 levels: tuples (60000 levels, which overflowed the stack of the
  // reader before issue 38 when freed), lists grown after they were nested (memo), APPENDS
  seed("deep_tuples.pth", archive("\x80\x02)"s + repeat("\x85", 60000) + "."));
  seed("deep_lists.pth", archive("\x80\x02]q\x00"s + repeat("]q\x01" "a0h\x01", 1500) + "0h\x00."s));
  seed("deep_appends.pth", archive("\x80\x02]"s + repeat("(]", 1500) + repeat("e", 1500) + "."));
  seed("deep_1000.pth", archive("\x80\x02N"s + repeat("\x85", 999) + "."));  // at the limit: read
  seed("cycle.pth", archive("\x80\x02]2a."s));
  seed("laughs.pth", archive("\x80\x02N"s + repeat("2\x86", 100) + "."));
  // zip64 offsets near 2^64, and directories claiming 2^62 entries
  seed("zip64_wrap.pth", zip64_locator_file(~uint64_t(0) - 55));
  seed("zip64_top.pth", zip64_locator_file(~uint64_t(0)));
  seed("zip64_entries.pth", via_zip64(bare, uint64_t(1) << 62));
  // huge counts in the pickle: a 2^63-byte string, memo slot 2^32 - 1, a storage of 2^62 floats,
  // a view whose (size - 1) * stride wraps around to 0
  seed("huge_string.pth", archive("\x80\x04\x8d"s + le(uint64_t(1) << 63, 8) + "abc."));
  seed("huge_memo.pth", archive("\x80\x02Nr\xff\xff\xff\xff."s));
  seed("huge_storage.pth", tensor_archive("\x8a\x08"s + le(uint64_t(1) << 62, 8), "K\x04\x85"s, "K\x01\x85"s));
  seed("wrapped_view.pth", tensor_archive("K\x04"s, "\x8a\x05"s + le((uint64_t(1) << 32) + 1, 5) + "\x85",
                                          "\x8a\x05"s + le(uint64_t(1) << 32, 5) + "\x85"));
  return 0;
}
