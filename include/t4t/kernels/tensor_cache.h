#pragma once
// A tensor derived from another once and kept while the source lives: weights permuted or converted
// for a kernel, which cost more to make than the product that uses them. An entry is remade when the
// source changes in place (its version) or its memory, or when what else it was made from changes
// (`other`, a tensor held by the entry, and its version; `value`); entries only the cache still
// refers to (a destroyed model's) are dropped. One cache per kind of derived tensor; thread-safe.
#include <ATen/ATen.h>

#include <mutex>
#include <unordered_map>

namespace t4t::kernels {

// A tensor's version counter (bumped by every in-place change); 0 for an inference tensor, which
// keeps none (one made under InferenceMode: a weight derived there, which nothing changes).
inline int64_t tensor_version(const at::Tensor& t) { return t.is_inference() ? 0 : t._version(); }

class DerivedTensorCache {
 public:
  explicit DerivedTensorCache(size_t max_entries = 1024) : max_entries_(max_entries) {}

  // make(source), made once per source tensor (and version), and per `other` (and version) and
  // `value` when the derived tensor depends on them too
  template <class Make>
  at::Tensor get(const at::Tensor& source, Make make, const at::Tensor& other = at::Tensor(), double value = 0) {
    std::lock_guard<std::mutex> lock(mutex_);
    const int64_t other_version = other.defined() ? tensor_version(other) : 0;
    const auto it = entries_.find(source.unsafeGetTensorImpl());
    if (it != entries_.end() && it->second.version == tensor_version(source) &&
        it->second.source.data_ptr() == source.data_ptr() &&
        it->second.other.unsafeGetTensorImpl() == other.unsafeGetTensorImpl() &&
        it->second.other_version == other_version && it->second.value == value)
      return it->second.derived;
    for (auto e = entries_.begin(); e != entries_.end();) e = e->second.source.use_count() == 1 ? entries_.erase(e) : std::next(e);
    if (entries_.size() >= max_entries_) entries_.clear();
    at::Tensor derived = make(source);
    entries_[source.unsafeGetTensorImpl()] = Entry{source, tensor_version(source), other, other_version, value, derived};
    return derived;
  }

 private:
  struct Entry {
    at::Tensor source;
    int64_t version;
    at::Tensor other;  // held, so that its address is not reused while the entry lives
    int64_t other_version;
    double value;
    at::Tensor derived;
  };
  size_t max_entries_;
  std::mutex mutex_;
  std::unordered_map<const c10::TensorImpl*, Entry> entries_;
};

}  // namespace t4t::kernels
