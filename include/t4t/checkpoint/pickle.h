#pragma once
// The subset of Python's pickle that torch.save writes (protocol 2, and the common opcodes of 3-5),
// read into a small value tree, and written back so that torch.load reads it. Tensors are
// rebuilt from the storages of a torch zip archive (see archive.h); only the globals torch.save
// uses for state dicts are understood; anything else is a clear t4t::Error, never code execution.
#include <ATen/core/Tensor.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace t4t::pickle {

struct Value;
using ValuePtr = std::shared_ptr<Value>;

enum class Kind { None, Bool, Int, Float, String, Bytes, List, Tuple, Dict, Tensor, Global, Storage };

struct Value {
  Kind kind = Kind::None;
  bool b = false;
  int64_t i = 0;
  double f = 0.0;
  std::string s;                                    // String, Bytes; Global: "module.name"
  std::vector<ValuePtr> items;                      // List, Tuple
  std::vector<std::pair<ValuePtr, ValuePtr>> dict;  // Dict, in insertion order
  bool ordered = false;                             // Dict: collections.OrderedDict
  ValuePtr attributes;                              // Dict: BUILD state (e.g. state_dict._metadata), or null
  at::Tensor tensor;                                // Tensor; Storage: 1-D tensor holding the storage
  std::string storage_key;                          // Storage: the archive record key

  Value() = default;
  Value(const Value&) = default;
  Value(Value&&) = default;
  Value& operator=(const Value&) = default;
  Value& operator=(Value&&) = default;
  // Releases the children without recursion: a value nested a million levels deep (a crafted
  // pickle) must not overflow the stack when its last reference goes.
  ~Value();

  static ValuePtr none();
  static ValuePtr boolean(bool v);
  static ValuePtr integer(int64_t v);
  static ValuePtr floating(double v);
  static ValuePtr string(std::string v);
  static ValuePtr list(std::vector<ValuePtr> v = {});
  static ValuePtr tuple(std::vector<ValuePtr> v = {});
  static ValuePtr dictionary(bool ordered);
  static ValuePtr from_tensor(at::Tensor t);

  // Dict lookup by string key; null when absent or not a dict.
  ValuePtr get(const std::string& key) const;
  void set(const std::string& key, ValuePtr v);
  bool is_string_keyed_dict() const;
  std::string kind_name() const;
};

// Loads the storage with the given record key and dtype ("torch.FloatStorage", ...) and element count.
using StorageLoader = std::function<at::Tensor(const std::string& key, const std::string& storage_type, int64_t numel)>;

// Limits on what a pickle may build. A state dict nests a few levels and holds thousands of values;
// deeper or larger values come only from crafted files and are refused with a t4t::Error.
constexpr size_t kMaxNesting = 1000;        // values on a path from the root: containers inside containers
constexpr size_t kMaxValueCount = 1 << 24;  // values of the result, a shared one counted at each use

// Parses a pickle stream. `source` names the file in error messages. The result is acyclic, nested
// at most kMaxNesting levels and, written out in full, at most kMaxValueCount values, so code
// walking it recursively (the writer) stays within bounds.
ValuePtr read(const std::string& bytes, const StorageLoader& load_storage, const std::string& source);

// A storage that the writer must put into the archive as record data/<key>.
struct StorageRecord {
  std::string key;
  at::Tensor storage;  // 1-D contiguous CPU tensor holding the whole storage
};

// Serialises `root` as torch.save does (protocol 2). Tensors become persistent storage ids;
// tensors sharing a storage share one record, with their offsets and strides kept.
std::string write(const Value& root, std::vector<StorageRecord>* storages);

// torch storage class name for a dtype ("FloatStorage"), and back; throws t4t::Error when unsupported.
std::string storage_type_for(at::ScalarType dtype);
at::ScalarType dtype_for_storage_type(const std::string& storage_type, const std::string& source);

}  // namespace t4t::pickle
