#include "t4t/checkpoint/checkpoint.h"

#include <caffe2/serialize/inline_container.h>
#include <caffe2/serialize/read_adapter_interface.h>
#include <torch/torch.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <map>

#include "t4t/core/error.h"
#include "t4t/core/fs.h"

namespace t4t {

namespace {

// Keeps the file in memory: checkpoints are read whole anyway, and the zip directory can be
// checked before libtorch allocates anything for a record.
class StringReadAdapter : public caffe2::serialize::ReadAdapterInterface {
 public:
  explicit StringReadAdapter(const std::string& data) : data_(data) {}
  size_t size() const override { return data_.size(); }
  size_t read(uint64_t pos, void* buf, size_t n, const char* what = "") const override {
    if (pos >= data_.size()) return 0;
    const size_t k = std::min<uint64_t>(n, data_.size() - pos);
    std::memcpy(buf, data_.data() + pos, k);
    return k;
  }

 private:
  const std::string& data_;
};

// Little-endian fields; every caller has checked that the bytes lie inside `d`.
uint64_t rd_le(const std::string& d, size_t p, int n) {
  uint64_t v = 0;
  for (int k = 0; k < n; ++k) v |= static_cast<uint64_t>(static_cast<uint8_t>(d[p + k])) << (8 * k);
  return v;
}
uint32_t rd32(const std::string& d, size_t p) { return static_cast<uint32_t>(rd_le(d, p, 4)); }
uint16_t rd16(const std::string& d, size_t p) { return static_cast<uint16_t>(rd_le(d, p, 2)); }
uint64_t rd64(const std::string& d, size_t p) { return rd_le(d, p, 8); }

// Whether [off, off + len) lies inside [0, size): written so that no sum can wrap around, whatever
// a crafted file puts in `off` and `len`.
bool inside(uint64_t off, uint64_t len, uint64_t size) { return off <= size && len <= size - off; }

// Walks the zip central directory: every record must lie inside the file, and no record may claim
// to expand beyond the file (torch.save stores records uncompressed). This rejects truncated files
// and zip bombs with a clear message before any large allocation. Offsets and sizes come from the
// file, so all arithmetic on them goes through inside().
void check_zip_directory(const std::string& d, const std::string& source) {
  const auto fail = [&](const std::string& what) {
    throw Error("'" + source + "' is not a valid checkpoint: " + what);
  };
  const uint64_t size = d.size();
  const auto bytes = [](uint64_t n) { return std::to_string(n) + " bytes"; };
  if (size < 22) fail("the file is too short to be a zip archive (" + bytes(size) + ")");
  // End of central directory: within the last 64 KiB + 22 bytes
  size_t eocd = std::string::npos;
  const size_t lo = d.size() > 65557 ? d.size() - 65557 : 0;
  for (size_t p = d.size() - 22 + 1; p-- > lo;)
    if (rd32(d, p) == 0x06054b50) {
      eocd = p;
      break;
    }
  if (eocd == std::string::npos) fail("no zip directory found (truncated, or not a torch.save zip file)");
  uint64_t entries = rd16(d, eocd + 10);
  uint64_t cd_size = rd32(d, eocd + 12), cd_offset = rd32(d, eocd + 16);
  // zip64: torch writes it for large files. The locator (20 bytes) sits just before the end record
  // and points at the zip64 end record (56 bytes), which must lie before the locator.
  if (cd_offset == 0xffffffffu || entries == 0xffff || cd_size == 0xffffffffu) {
    if (eocd < 20 || rd32(d, eocd - 20) != 0x07064b50) fail("malformed zip64 locator");
    const uint64_t z64 = rd64(d, eocd - 20 + 8);
    if (!inside(z64, 56, eocd - 20))
      fail("the zip64 locator points at offset " + std::to_string(z64) + ", outside the " + bytes(eocd - 20) +
           " before it (expected the zip64 directory record there)");
    if (rd32(d, static_cast<size_t>(z64)) != 0x06064b50)
      fail("malformed zip64 directory: no zip64 record at offset " + std::to_string(z64));
    entries = rd64(d, z64 + 32);
    cd_size = rd64(d, z64 + 40);
    cd_offset = rd64(d, z64 + 48);
  }
  if (!inside(cd_offset, cd_size, size))
    fail("the zip directory (" + bytes(cd_size) + " at offset " + std::to_string(cd_offset) +
         ") lies outside the file of " + bytes(size) + " (truncated?)");
  constexpr uint64_t kEntryBytes = 46;  // the fixed part of a central directory entry
  if (entries > cd_size / kEntryBytes)
    fail("the zip directory claims " + std::to_string(entries) + " records, more than its " + bytes(cd_size) +
         " can hold (at most " + std::to_string(cd_size / kEntryBytes) + ")");
  size_t p = static_cast<size_t>(cd_offset);
  const size_t end = static_cast<size_t>(cd_offset + cd_size);
  for (uint64_t e = 0; e < entries; ++e) {
    if (!inside(p, kEntryBytes, end) || rd32(d, p) != 0x02014b50)
      fail("corrupt zip directory entry " + std::to_string(e) + " at offset " + std::to_string(p));
    uint64_t comp = rd32(d, p + 20), uncomp = rd32(d, p + 24);
    const uint16_t name_len = rd16(d, p + 28), extra_len = rd16(d, p + 30), comment_len = rd16(d, p + 32);
    uint64_t local = rd32(d, p + 42);
    const size_t x_begin = p + kEntryBytes + name_len;  // p + 46 <= end: no wrap-around
    if (!inside(p + kEntryBytes, uint64_t(name_len) + extra_len + comment_len, end))
      fail("zip directory entry " + std::to_string(e) + " runs past the end of the directory");
    // zip64 extra field carries the real sizes and offset
    size_t x = x_begin;
    const size_t x_end = x_begin + extra_len;
    while (x_end - x >= 4) {
      const uint16_t id = rd16(d, x), len = rd16(d, x + 2);
      if (len > x_end - x - 4) break;
      if (id == 0x0001) {
        size_t q = x + 4;
        const size_t field_end = x + 4 + len;
        auto take = [&](uint64_t& field) {
          if (field == 0xffffffffu && field_end - q >= 8) {
            field = rd64(d, q);
            q += 8;
          }
        };
        take(uncomp);
        take(comp);
        take(local);
      }
      x += 4 + len;
    }
    // the record's local header (30 bytes, its own name and extra field), then its data
    if (!inside(local, 30, size) || rd32(d, static_cast<size_t>(local)) != 0x04034b50)
      fail("zip record " + std::to_string(e) + " has no local header at offset " + std::to_string(local) +
           " (the file has " + bytes(size) + "; truncated?)");
    const uint64_t data = local + 30 + rd16(d, static_cast<size_t>(local) + 26) + rd16(d, static_cast<size_t>(local) + 28);
    if (!inside(data, comp, size))
      fail("a record of " + bytes(comp) + " at offset " + std::to_string(data) + " runs past the end of the file of " +
           bytes(size) + " (truncated?)");
    if (uncomp > size)
      fail("a record claims " + bytes(uncomp) + " of data, more than the file's " + bytes(size));
    p += kEntryBytes + name_len + extra_len + comment_len;
  }
}

std::string first_line(const std::string& s) {
  const auto nl = s.find('\n');
  return nl == std::string::npos ? s : s.substr(0, nl);
}

}  // namespace

pickle::ValuePtr read_torch_bytes(const std::string& bytes, const std::string& source) {
  if (bytes.empty()) throw Error("'" + source + "' is empty, expected a checkpoint written by torch.save");
  if (static_cast<uint8_t>(bytes[0]) == 0x80 && bytes.size() > 2)
    throw Error("'" + source + "' is in the legacy (non-zip) torch.save format of PyTorch < 1.6; load it in "
                "PyTorch and save it again with a current version (torch.save(torch.load(f), g))");
  if (bytes.size() < 4 || rd32(bytes, 0) != 0x04034b50)
    throw Error("'" + source + "' is not a checkpoint: expected the zip archive that torch.save writes");
  check_zip_directory(bytes, source);
  auto adapter = std::make_shared<StringReadAdapter>(bytes);
  std::unique_ptr<caffe2::serialize::PyTorchStreamReader> reader;
  try {
    reader = std::make_unique<caffe2::serialize::PyTorchStreamReader>(adapter);
  } catch (const c10::Error& e) {
    throw Error("'" + source + "' is not a valid checkpoint: " + first_line(e.what_without_backtrace()));
  }
  try {
    if (!reader->hasRecord("data.pkl")) {
      if (reader->hasRecord("constants.pkl") || reader->hasRecord("code/__torch__.py"))
        throw Error("'" + source + "' is a TorchScript archive (torch.jit.save), not a torch.save checkpoint");
      throw Error("'" + source + "' has no data.pkl record: not a torch.save checkpoint");
    }
    if (reader->hasRecord("byteorder")) {
      auto [ptr, n] = reader->getRecord("byteorder");
      const std::string order(static_cast<const char*>(ptr.get()), n);
      if (order.rfind("little", 0) != 0) throw Error("'" + source + "' was written on a big-endian machine");
    }
    auto [pkl_ptr, pkl_size] = reader->getRecord("data.pkl");
    const std::string pkl(static_cast<const char*>(pkl_ptr.get()), pkl_size);
    pickle::StorageLoader loader = [&](const std::string& key, const std::string& type, int64_t numel) {
      const at::ScalarType dtype = pickle::dtype_for_storage_type(type, source);
      const std::string record = "data/" + key;
      if (key.empty() || key.find('/') != std::string::npos || !reader->hasRecord(record))
        throw Error("'" + source + "': storage record '" + record + "' is missing (truncated or corrupt checkpoint)");
      auto [ptr, size] = reader->getRecord(record);
      const size_t elem = c10::elementSize(dtype);
      if (numel < 0 || static_cast<uint64_t>(numel) > size / elem)
        throw Error("'" + source + "': storage '" + record + "' holds " + std::to_string(size) + " bytes, fewer than the " +
                    std::to_string(numel) + " elements of " + type + " it should have");
      at::Tensor t = at::empty({numel}, at::TensorOptions().dtype(dtype));
      if (numel > 0) std::memcpy(t.data_ptr(), ptr.get(), static_cast<size_t>(numel) * elem);
      return t;
    };
    return pickle::read(pkl, loader, source);
  } catch (const c10::Error& e) {
    throw Error("'" + source + "' is not a valid checkpoint: " + first_line(e.what_without_backtrace()));
  } catch (const std::bad_alloc&) {
    throw Error("'" + source + "': out of memory while reading (corrupt sizes?)");
  }
}

pickle::ValuePtr read_torch_file(const std::string& path) {
  return read_torch_bytes(read_file(path), path);
}

void write_torch_file(const std::string& path, const pickle::Value& root) {
  std::vector<pickle::StorageRecord> storages;
  const std::string pkl = pickle::write(root, &storages);
  write_atomically(path, [&](const fs::path& tmp) {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error("cannot open '" + tmp.string() + "' for writing");
    bool write_failed = false;
    {
      // archive name "archive", as torch.save names in-memory archives; torch.load ignores it
      caffe2::serialize::PyTorchStreamWriter writer([&](const void* buf, size_t n) -> size_t {
        out.write(static_cast<const char*>(buf), static_cast<std::streamsize>(n));
        if (!out) write_failed = true;
        return out ? n : 0;
      });
      try {
        writer.writeRecord("data.pkl", pkl.data(), pkl.size());
        for (const auto& s : storages)
          writer.writeRecord("data/" + s.key, s.storage.data_ptr(), s.storage.nbytes());
        writer.writeEndOfFile();
      } catch (const c10::Error& e) {
        throw Error("cannot write checkpoint '" + path + "': " + first_line(e.what_without_backtrace()));
      }
    }
    out.close();
    if (write_failed || !out) throw Error("cannot write checkpoint '" + path + "' (disk full?)");
  });
}

// ---------------------------------------------------------------------------------------------

const at::Tensor* StateDict::find(const std::string& key) const {
  for (const auto& [k, t] : entries)
    if (k == key) return &t;
  return nullptr;
}

StateDict average_state_dicts(const std::vector<StateDict>& dicts, const std::vector<std::string>& sources,
                              const std::vector<double>& weights) {
  if (dicts.empty()) throw Error("average_state_dicts: no state dicts to average");
  if (sources.size() != dicts.size()) throw Error("average_state_dicts: one source name per state dict is needed");
  if (!weights.empty() && weights.size() != dicts.size())
    throw Error("averaging weights: " + std::to_string(weights.size()) + " given for " +
                std::to_string(dicts.size()) + " checkpoints, expected one per checkpoint");
  const std::vector<double> w = weights.empty() ? std::vector<double>(dicts.size(), 1.0) : weights;
  double total = 0;
  for (size_t i = 0; i < w.size(); ++i) {
    if (!std::isfinite(w[i]))
      throw Error("averaging weight " + c10::str(w[i]) + " for '" + sources[i] + "' is not a finite number");
    total += w[i];
  }
  // negative weights extrapolate (w = 1.5, -0.5: half a step beyond the first, away from the second);
  // only a sum near zero has no meaning as a mean
  if (!(total > 1e-9)) throw Error("averaging weights sum to " + c10::str(total) + ", expected a positive sum");
  const StateDict& first = dicts.front();
  for (size_t i = 1; i < dicts.size(); ++i) {
    const StateDict& other = dicts[i];
    for (const auto& [k, t] : other.entries)
      if (!first.find(k))
        throw Error("'" + sources[i] + "' has tensor '" + k + "', which '" + sources[0] +
                    "' has not: only checkpoints of one model can be averaged");
    for (const auto& [k, t] : first.entries) {
      const at::Tensor* o = other.find(k);
      if (!o)
        throw Error("'" + sources[i] + "' lacks tensor '" + k + "' of '" + sources[0] +
                    "': only checkpoints of one model can be averaged");
      if (o->sizes() != t.sizes())
        throw Error("tensor '" + k + "' is " + c10::str(o->sizes()) + " in '" + sources[i] + "' but " +
                    c10::str(t.sizes()) + " in '" + sources[0] + "'");
    }
  }
  StateDict mean;
  mean.metadata = first.metadata;
  for (const auto& [k, t] : first.entries) {
    if (!t.is_floating_point()) {
      mean.entries.emplace_back(k, t.clone());
      continue;
    }
    at::Tensor sum = t.to(at::kDouble) * w[0];
    for (size_t i = 1; i < dicts.size(); ++i) sum = sum + dicts[i].find(k)->to(at::kDouble) * w[i];
    mean.entries.emplace_back(k, (sum / total).to(t.scalar_type()).contiguous());
  }
  return mean;
}

void StateDict::insert(const std::string& key, at::Tensor t) {
  for (auto& [k, old] : entries)
    if (k == key) {
      old = std::move(t);
      return;
    }
  entries.emplace_back(key, std::move(t));
}

namespace {
bool is_tensor_dict(const pickle::ValuePtr& v) {
  if (!v || !v->is_string_keyed_dict() || v->dict.empty()) return false;
  for (const auto& [k, x] : v->dict)
    if (x->kind != pickle::Kind::Tensor) return false;
  return true;
}
}  // namespace

namespace {
const char* const kStateDictKeys[] = {"state_dict", "model", "model_state_dict", "net"};
}  // namespace

std::string state_dict_location(const pickle::ValuePtr& root, const std::string& source) {
  if (is_tensor_dict(root)) return "";
  if (root && root->kind == pickle::Kind::Dict)
    for (const char* key : kStateDictKeys)
      if (is_tensor_dict(root->get(key))) return key;
  std::string keys;
  if (root && root->kind == pickle::Kind::Dict)
    for (const auto& [k, v] : root->dict)
      if (k->kind == pickle::Kind::String) keys += (keys.empty() ? "" : ", ") + k->s + " (" + v->kind_name() + ")";
  throw Error("'" + source + "' holds no state dict: expected a dict of tensors, or one under 'state_dict' or "
              "'model'; found " + (root ? root->kind_name() : std::string("nothing")) +
              (keys.empty() ? "" : " with keys " + keys));
}

StateDict state_dict_from(const pickle::ValuePtr& root, const std::string& source) {
  const std::string where = state_dict_location(root, source);
  const pickle::ValuePtr sd = where.empty() ? root : root->get(where);
  StateDict out;
  for (const auto& [k, v] : sd->dict) out.entries.emplace_back(k->s, v->tensor);
  if (sd->attributes) out.metadata = sd->attributes;
  return out;
}

pickle::ValuePtr state_dict_value(const StateDict& sd) {
  auto dict = pickle::Value::dictionary(true);
  for (const auto& [k, t] : sd.entries) dict->dict.emplace_back(pickle::Value::string(k), pickle::Value::from_tensor(t));
  dict->attributes = sd.metadata;
  return dict;
}

void save_state_dict_in_place(const std::string& path, const pickle::ValuePtr& root, const StateDict& sd,
                              bool state_dict_only, const std::string& source) {
  const pickle::ValuePtr dict = state_dict_value(sd);
  const std::string holder = state_dict_location(root, source);
  if (state_dict_only || holder.empty()) {
    write_torch_file(path, *dict);
    return;
  }
  root->set(holder, dict);
  write_torch_file(path, *root);
}

StateDict load_state_dict(const std::string& path) { return state_dict_from(read_torch_file(path), path); }

void save_state_dict(const std::string& path, const StateDict& sd, bool wrap,
                     const std::vector<std::pair<std::string, pickle::ValuePtr>>& extra) {
  const pickle::ValuePtr dict = state_dict_value(sd);
  if (!wrap) {
    write_torch_file(path, *dict);
    return;
  }
  auto root = pickle::Value::dictionary(false);
  root->set("state_dict", dict);
  for (const auto& [k, v] : extra) root->set(k, v);
  write_torch_file(path, *root);
}

StateDict module_state_dict(const torch::nn::Module& module, const std::string& prefix) {
  StateDict out;
  // named_parameters/buffers walk submodules depth first in registration order, like PyTorch's
  // state_dict; PyTorch interleaves per module (params then buffers of each module), which we
  // reproduce by walking modules ourselves.
  for (const auto& item : module.named_modules(prefix.empty() ? "" : prefix.substr(0, prefix.size() - 1), true)) {
    const std::string base = item.key().empty() ? "" : item.key() + ".";
    for (const auto& p : item.value()->named_parameters(false)) out.entries.emplace_back(base + p.key(), p.value());
    for (const auto& b : item.value()->named_buffers(false)) out.entries.emplace_back(base + b.key(), b.value());
  }
  return out;
}

std::string LoadReport::summary() const {
  std::string s;
  for (const auto& k : missing) s += "missing in checkpoint: " + k + "\n";
  for (const auto& k : unexpected) s += "not in model: " + k + "\n";
  for (const auto& k : mismatched) s += "shape mismatch: " + k + "\n";
  if (s.empty()) s = "all " + std::to_string(loaded) + " tensors loaded\n";
  return s;
}

LoadReport load_into(torch::nn::Module& module, const StateDict& sd, bool strict, const std::string& source) {
  LoadReport report;
  const StateDict own = module_state_dict(module);
  std::map<std::string, const at::Tensor*> file;
  for (const auto& [k, t] : sd.entries) file[k] = &t;
  std::map<std::string, bool> seen;
  std::vector<std::pair<at::Tensor, const at::Tensor*>> copies;
  for (const auto& [k, target] : own.entries) {
    auto it = file.find(k);
    if (it == file.end()) {
      report.missing.push_back(k);
      continue;
    }
    seen[k] = true;
    if (it->second->sizes() != target.sizes()) {
      report.mismatched.push_back(k + ": checkpoint " + c10::str(it->second->sizes()) + " vs model " +
                                  c10::str(target.sizes()));
      continue;
    }
    copies.emplace_back(target, it->second);
  }
  for (const auto& [k, t] : sd.entries)
    if (!seen.count(k)) report.unexpected.push_back(k);
  if (strict && !report.ok()) {
    std::string msg = "'" + source + "' does not match the model (" + std::to_string(report.missing.size()) +
                      " missing, " + std::to_string(report.unexpected.size()) + " unexpected, " +
                      std::to_string(report.mismatched.size()) + " of another shape):";
    size_t shown = 0;
    for (const auto* list : {&report.missing, &report.unexpected, &report.mismatched})
      for (const auto& k : *list)
        if (shown++ < 12) msg += (list == &report.missing ? " missing " : list == &report.unexpected ? " unexpected " : " shape ") + k + ";";
    if (shown > 12) msg += " ...";
    throw Error(msg);
  }
  torch::NoGradGuard no_grad;
  for (auto& [target, src] : copies) {
    const_cast<at::Tensor&>(target).copy_(*src);
    ++report.loaded;
  }
  return report;
}

}  // namespace t4t
