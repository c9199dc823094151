// A pickle virtual machine for the opcodes torch.save emits, and a writer that emits the same.
// Reading never calls code: the only callables understood are the few globals torch uses to
// rebuild state dicts; any other global is rejected with its name.
#include "t4t/checkpoint/pickle.h"

#include <ATen/ATen.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <memory>
#include <unordered_map>
#include <vector>

#include "t4t/core/error.h"

namespace t4t::pickle {

// ---------------------------------------------------------------------------------------------
// Value helpers

namespace {
// Moves the children of `v` onto `pending`; should memory run out, a child is released on the spot
// (recursively, the only fallback left).
void take_children(Value& v, std::vector<ValuePtr>& pending) noexcept {
  const auto keep = [&pending](ValuePtr& x) {
    if (!x) return;
    try {
      pending.push_back(std::move(x));
    } catch (...) {
      x.reset();
    }
  };
  for (auto& x : v.items) keep(x);
  v.items.clear();
  for (auto& [k, x] : v.dict) {
    keep(k);
    keep(x);
  }
  v.dict.clear();
  keep(v.attributes);
}
}  // namespace

Value::~Value() {
  if (items.empty() && dict.empty() && !attributes) return;
  // A child whose last reference this is gets emptied before it goes, so its own destructor finds
  // nothing to release: the depth of the tree costs heap, not stack.
  std::vector<ValuePtr> pending;
  take_children(*this, pending);
  while (!pending.empty()) {
    ValuePtr p = std::move(pending.back());
    pending.pop_back();
    if (p.use_count() == 1) take_children(*p, pending);
  }
}

ValuePtr Value::none() { return std::make_shared<Value>(); }
ValuePtr Value::boolean(bool v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Bool;
  p->b = v;
  return p;
}
ValuePtr Value::integer(int64_t v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Int;
  p->i = v;
  return p;
}
ValuePtr Value::floating(double v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Float;
  p->f = v;
  return p;
}
ValuePtr Value::string(std::string v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::String;
  p->s = std::move(v);
  return p;
}
ValuePtr Value::list(std::vector<ValuePtr> v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::List;
  p->items = std::move(v);
  return p;
}
ValuePtr Value::tuple(std::vector<ValuePtr> v) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Tuple;
  p->items = std::move(v);
  return p;
}
ValuePtr Value::dictionary(bool ordered) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Dict;
  p->ordered = ordered;
  return p;
}
ValuePtr Value::from_tensor(at::Tensor t) {
  auto p = std::make_shared<Value>();
  p->kind = Kind::Tensor;
  p->tensor = std::move(t);
  return p;
}

ValuePtr Value::get(const std::string& key) const {
  if (kind != Kind::Dict) return nullptr;
  for (const auto& [k, v] : dict)
    if (k && k->kind == Kind::String && k->s == key) return v;
  return nullptr;
}

void Value::set(const std::string& key, ValuePtr v) {
  for (auto& [k, old] : dict)
    if (k && k->kind == Kind::String && k->s == key) {
      old = std::move(v);
      return;
    }
  dict.emplace_back(string(key), std::move(v));
}

bool Value::is_string_keyed_dict() const {
  if (kind != Kind::Dict) return false;
  for (const auto& kv : dict)
    if (!kv.first || kv.first->kind != Kind::String) return false;
  return true;
}

std::string Value::kind_name() const {
  switch (kind) {
    case Kind::None: return "None";
    case Kind::Bool: return "bool";
    case Kind::Int: return "int";
    case Kind::Float: return "float";
    case Kind::String: return "str";
    case Kind::Bytes: return "bytes";
    case Kind::List: return "list";
    case Kind::Tuple: return "tuple";
    case Kind::Dict: return ordered ? "OrderedDict" : "dict";
    case Kind::Tensor: return "Tensor";
    case Kind::Global: return "global " + s;
    case Kind::Storage: return "storage";
  }
  return "?";
}

// ---------------------------------------------------------------------------------------------
// Storage type names

namespace {
const std::vector<std::pair<std::string, at::ScalarType>>& storage_types() {
  static const std::vector<std::pair<std::string, at::ScalarType>> t = {
      {"FloatStorage", at::kFloat},   {"DoubleStorage", at::kDouble}, {"HalfStorage", at::kHalf},
      {"BFloat16Storage", at::kBFloat16}, {"LongStorage", at::kLong}, {"IntStorage", at::kInt},
      {"ShortStorage", at::kShort},   {"CharStorage", at::kChar},     {"ByteStorage", at::kByte},
      {"BoolStorage", at::kBool}};
  return t;
}
}  // namespace

std::string storage_type_for(at::ScalarType dtype) {
  for (const auto& [name, t] : storage_types())
    if (t == dtype) return name;
  throw Error(std::string("cannot save tensors of dtype ") + c10::toString(dtype));
}

at::ScalarType dtype_for_storage_type(const std::string& storage_type, const std::string& source) {
  std::string name = storage_type;
  if (name.rfind("torch.", 0) == 0) name = name.substr(6);
  for (const auto& [n, t] : storage_types())
    if (n == name) return t;
  throw Error("'" + source + "': unsupported storage type '" + storage_type +
              "' (supported: float32, float64, float16, bfloat16, int64, int32, int16, int8, uint8, bool)");
}

// ---------------------------------------------------------------------------------------------
// Reader

namespace {

constexpr size_t kMaxStack = 1 << 20;   // values (and marks) on the stack: far beyond any real checkpoint
constexpr size_t kMaxMemo = 1 << 24;    // memo slots
constexpr size_t kMaxDims = 64;

class Reader {
 public:
  Reader(const std::string& bytes, const StorageLoader& loader, const std::string& source)
      : data_(bytes), loader_(loader), source_(source) {}
  Reader(const Reader&) = delete;
  Reader& operator=(const Reader&) = delete;

  // A rejected pickle may have tied its lists and dicts into cycles (DUP, APPEND; memo entries),
  // which reference counting never frees: empty every container it built, so nothing leaks.
  ~Reader() {
    if (accepted_) return;
    for (const auto& weak : containers_)
      if (const ValuePtr v = weak.lock()) {
        const std::vector<ValuePtr> items = std::move(v->items);
        const std::vector<std::pair<ValuePtr, ValuePtr>> dict = std::move(v->dict);
        const ValuePtr attributes = std::move(v->attributes);
        v->items.clear();
        v->dict.clear();
      }
  }

  ValuePtr run() {
    while (true) {
      const uint8_t op = u8();
      switch (op) {
        case 0x80: {  // PROTO
          const uint8_t proto = u8();
          if (proto > 5) fail("unsupported pickle protocol " + std::to_string(proto));
          break;
        }
        case 0x95: skip(8); break;  // FRAME: a length hint only
        case '.': {                 // STOP
          if (stack_.size() != 1 || !marks_.empty()) fail("pickle ended with a malformed stack");
          check_shape(stack_.back());
          accepted_ = true;
          return stack_.back();
        }
        case '(': {  // MARK
          if (marks_.size() >= kMaxStack) fail("pickle has more than " + std::to_string(kMaxStack) + " open MARKs");
          marks_.push_back(stack_.size());
          break;
        }
        case '}': push(track(Value::dictionary(false))); break;  // EMPTY_DICT
        case ']': push(track(Value::list())); break;             // EMPTY_LIST
        case ')': push(Value::tuple()); break;                   // EMPTY_TUPLE
        case 0x8f: push(track(Value::list())); break;            // EMPTY_SET (kept as a list)
        case 't': push(Value::tuple(pop_mark())); break;    // TUPLE
        case 0x85: {                                        // TUPLE1
          auto a = pop();
          push(Value::tuple({a}));
          break;
        }
        case 0x86: {  // TUPLE2
          auto b = pop(), a = pop();
          push(Value::tuple({a, b}));
          break;
        }
        case 0x87: {  // TUPLE3
          auto c = pop(), b = pop(), a = pop();
          push(Value::tuple({a, b, c}));
          break;
        }
        case 'l': push(track(Value::list(pop_mark()))); break;  // LIST
        case 'd': {                                             // DICT
          auto items = pop_mark();
          auto d = track(Value::dictionary(false));
          set_items(*d, items);
          push(d);
          break;
        }
        case 'a': {  // APPEND
          auto v = pop();
          append_to(top(), {v});
          break;
        }
        case 'e': {  // APPENDS
          auto items = pop_mark();
          append_to(top(), items);
          break;
        }
        case 0x90: {  // ADDITEMS (set)
          auto items = pop_mark();
          append_to(top(), items);
          break;
        }
        case 's': {  // SETITEM
          auto v = pop(), k = pop();
          auto d = top();
          if (d->kind != Kind::Dict) fail("SETITEM on a " + d->kind_name());
          set_items(*d, {k, v});
          break;
        }
        case 'u': {  // SETITEMS
          auto items = pop_mark();
          auto d = top();
          if (d->kind != Kind::Dict) fail("SETITEMS on a " + d->kind_name());
          set_items(*d, items);
          break;
        }
        case 'J': push(Value::integer(static_cast<int32_t>(le<uint32_t>()))); break;  // BININT
        case 'K': push(Value::integer(u8())); break;                                  // BININT1
        case 'M': push(Value::integer(le<uint16_t>())); break;                        // BININT2
        case 0x8a: push(Value::integer(long_bytes(u8()))); break;                     // LONG1
        case 0x8b: {                                                                  // LONG4
          const int32_t n = static_cast<int32_t>(le<uint32_t>());
          if (n < 0 || n > 8) fail("integer too large");
          push(Value::integer(long_bytes(static_cast<size_t>(n))));
          break;
        }
        case 'I': push(text_int()); break;  // INT (protocol 0)
        case 'G': {                         // BINFLOAT: big-endian double
          uint64_t bits = 0;
          for (int k = 0; k < 8; ++k) bits = (bits << 8) | u8();
          double v;
          std::memcpy(&v, &bits, 8);
          push(Value::floating(v));
          break;
        }
        case 'N': push(Value::none()); break;
        case 0x88: push(Value::boolean(true)); break;
        case 0x89: push(Value::boolean(false)); break;
        case 'X': push(Value::string(bytes(le<uint32_t>()))); break;  // BINUNICODE
        case 0x8c: push(Value::string(bytes(u8()))); break;           // SHORT_BINUNICODE
        case 0x8d: push(Value::string(bytes(le<uint64_t>()))); break; // BINUNICODE8
        case 'T': push(Value::string(bytes(le<uint32_t>()))); break;  // BINSTRING
        case 'U': push(Value::string(bytes(u8()))); break;            // SHORT_BINSTRING
        case 'B': push(bytes_value(bytes(le<uint32_t>()))); break;    // BINBYTES
        case 'C': push(bytes_value(bytes(u8()))); break;              // SHORT_BINBYTES
        case 0x8e: push(bytes_value(bytes(le<uint64_t>()))); break;   // BINBYTES8
        case 'c': {                                                   // GLOBAL "module\nname\n"
          const std::string module = line(), name = line();
          push(global(module, name));
          break;
        }
        case 0x93: {  // STACK_GLOBAL
          auto name = pop(), module = pop();
          if (module->kind != Kind::String || name->kind != Kind::String) fail("STACK_GLOBAL needs two strings");
          push(global(module->s, name->s));
          break;
        }
        case 'q': memo_put(u8()); break;             // BINPUT
        case 'r': memo_put(le<uint32_t>()); break;   // LONG_BINPUT
        case 0x94: memo_put(memo_next_); break;      // MEMOIZE
        case 'h': push(memo_get(u8())); break;       // BINGET
        case 'j': push(memo_get(le<uint32_t>())); break;  // LONG_BINGET
        case '0': pop(); break;                      // POP
        case '1': pop_mark(); break;                 // POP_MARK
        case '2': push(top()); break;                // DUP
        case 'R': {                                  // REDUCE
          auto args = pop(), fn = pop();
          push(reduce(fn, args));
          break;
        }
        case 0x81: {  // NEWOBJ cls(*args)
          auto args = pop(), cls = pop();
          push(reduce(cls, args));
          break;
        }
        case 'b': {  // BUILD
          auto state = pop();
          build(top(), state);
          break;
        }
        case 'Q': {  // BINPERSID
          auto pid = pop();
          push(persistent_load(pid));
          break;
        }
        default: {
          char buf[64];
          std::snprintf(buf, sizeof buf, "unsupported pickle opcode 0x%02x at byte %zu", op, pos_ - 1);
          fail(buf);
        }
      }
    }
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw Error("'" + source_ + "': " + what + " (not a checkpoint written by torch.save, or a corrupt one)");
  }

  uint8_t u8() {
    if (pos_ >= data_.size()) fail("pickle data ends early");
    return static_cast<uint8_t>(data_[pos_++]);
  }
  template <typename T>
  T le() {
    if (pos_ > data_.size() || data_.size() - pos_ < sizeof(T)) fail("pickle data ends early");
    T v = 0;
    for (size_t k = 0; k < sizeof(T); ++k) v |= static_cast<T>(static_cast<uint8_t>(data_[pos_ + k])) << (8 * k);
    pos_ += sizeof(T);
    return v;
  }
  void skip(size_t n) {
    if (pos_ > data_.size() || data_.size() - pos_ < n) fail("pickle data ends early");
    pos_ += n;
  }
  std::string bytes(uint64_t n) {
    if (pos_ > data_.size() || n > data_.size() - pos_)
      fail("pickle string of " + std::to_string(n) + " bytes runs past the end of the data (" +
           std::to_string(data_.size() - std::min(pos_, data_.size())) + " bytes left)");
    std::string s = data_.substr(pos_, static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }
  std::string line() {
    const size_t end = data_.find('\n', pos_);
    if (end == std::string::npos || end - pos_ > 4096) fail("malformed GLOBAL");
    std::string s = data_.substr(pos_, end - pos_);
    pos_ = end + 1;
    return s;
  }
  int64_t long_bytes(size_t n) {
    if (n > 8) fail("integer too large");
    if (n == 0) return 0;
    uint64_t v = 0;
    for (size_t k = 0; k < n; ++k) v |= static_cast<uint64_t>(u8()) << (8 * k);
    if (n < 8 && (v >> (8 * n - 1)) & 1) v |= ~uint64_t(0) << (8 * n);  // sign-extend
    return static_cast<int64_t>(v);
  }
  ValuePtr text_int() {
    std::string s = line();
    if (s == "01") return Value::boolean(true);
    if (s == "00") return Value::boolean(false);
    try {
      size_t used = 0;
      const long long v = std::stoll(s, &used);
      if (used != s.size()) fail("malformed INT");
      return Value::integer(v);
    } catch (const std::exception&) {
      fail("malformed INT");
    }
  }
  static ValuePtr bytes_value(std::string s) {
    auto p = std::make_shared<Value>();
    p->kind = Kind::Bytes;
    p->s = std::move(s);
    return p;
  }

  void push(ValuePtr v) {
    if (stack_.size() >= kMaxStack) fail("pickle stack holds more than " + std::to_string(kMaxStack) + " values");
    stack_.push_back(std::move(v));
  }
  ValuePtr pop() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() <= marks_.back())) fail("pickle stack underflow");
    auto v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  const ValuePtr& top() {
    if (stack_.empty() || (!marks_.empty() && stack_.size() <= marks_.back())) fail("pickle stack underflow");
    return stack_.back();
  }
  std::vector<ValuePtr> pop_mark() {
    if (marks_.empty()) fail("pickle MARK missing");
    const size_t m = marks_.back();
    marks_.pop_back();
    std::vector<ValuePtr> items(std::make_move_iterator(stack_.begin() + static_cast<std::ptrdiff_t>(m)),
                                std::make_move_iterator(stack_.end()));
    stack_.resize(m);
    return items;
  }

  void memo_put(uint64_t index) {
    if (stack_.empty()) fail("pickle memo store on an empty stack");
    if (index >= kMaxMemo)
      fail("pickle memo index " + std::to_string(index) + " is beyond the limit of " + std::to_string(kMaxMemo));
    memo_[index] = stack_.back();
    memo_next_ = std::max<uint64_t>(memo_next_, index + 1);
  }
  ValuePtr memo_get(uint64_t index) {
    auto it = memo_.find(index);
    if (it == memo_.end()) fail("pickle refers to a memo entry that was never stored");
    return it->second;
  }

  // Lists and dicts can be changed after they are made, so only they can close a cycle; the
  // destructor empties them when the pickle is rejected.
  ValuePtr track(ValuePtr v) {
    containers_.push_back(v);
    return v;
  }

  // The result must be a tree (shared values allowed) that code may walk recursively: no cycle, at
  // most kMaxNesting levels, at most kMaxValueCount values when written out. One pass, no recursion.
  void check_shape(const ValuePtr& root) const {
    struct Done {
      bool open;       // on the current path: meeting it again is a cycle
      size_t height;   // values on the longest path down from it, itself included
      size_t count;    // values below it, itself included, a shared one counted at each use
    };
    struct Frame {
      const Value* v;
      size_t next;  // the next child to visit
      size_t height;
      size_t count;
    };
    const auto child_count = [](const Value& v) { return v.items.size() + 2 * v.dict.size() + (v.attributes ? 1 : 0); };
    const auto child = [](const Value& v, size_t i) -> const Value* {
      if (i < v.items.size()) return v.items[i].get();
      i -= v.items.size();
      if (i < 2 * v.dict.size()) return (i % 2 == 0 ? v.dict[i / 2].first : v.dict[i / 2].second).get();
      return v.attributes.get();
    };
    const auto too_deep = [&]() {
      fail("the pickle nests lists, tuples or dicts more than " + std::to_string(kMaxNesting) +
           " levels deep (the limit of t4t; a state dict nests a few)");
    };
    const auto add = [&](Frame& parent, size_t height, size_t count) {
      parent.height = std::max(parent.height, height + 1);
      parent.count += count;
      if (parent.count > kMaxValueCount)
        fail("the pickle's value holds more than " + std::to_string(kMaxValueCount) +
             " values when its shared parts are counted at each use (a limit of t4t)");
    };
    std::unordered_map<const Value*, Done> seen;
    std::vector<Frame> path{{root.get(), 0, 1, 1}};
    seen[root.get()] = {true, 0, 0};
    while (!path.empty()) {
      Frame& f = path.back();
      if (f.next == child_count(*f.v)) {
        const Frame done = f;
        path.pop_back();
        seen[done.v] = {false, done.height, done.count};
        if (!path.empty()) add(path.back(), done.height, done.count);
        continue;
      }
      const Value* c = child(*f.v, f.next++);
      if (!c) continue;
      const auto it = seen.find(c);
      if (it != seen.end()) {
        if (it->second.open)
          fail("the pickle's value contains itself (a " + c->kind_name() +
               " inside its own items), which no checkpoint holds");
        if (path.size() + it->second.height > kMaxNesting) too_deep();
        add(f, it->second.height, it->second.count);
        continue;
      }
      if (path.size() >= kMaxNesting) too_deep();
      seen[c] = {true, 0, 0};
      path.push_back({c, 0, 1, 1});
    }
  }

  void append_to(const ValuePtr& target, const std::vector<ValuePtr>& items) {
    if (target->kind != Kind::List) fail("APPEND to a " + target->kind_name());
    target->items.insert(target->items.end(), items.begin(), items.end());
  }
  void set_items(Value& d, const std::vector<ValuePtr>& items) {
    if (items.size() % 2 != 0) fail("odd number of dict items");
    for (size_t k = 0; k < items.size(); k += 2) {
      const ValuePtr& key = items[k];
      bool replaced = false;
      if (key->kind == Kind::String || key->kind == Kind::Int) {
        for (auto& kv : d.dict)
          if (kv.first->kind == key->kind && kv.first->s == key->s && kv.first->i == key->i) {
            kv.second = items[k + 1];
            replaced = true;
            break;
          }
      }
      if (!replaced) d.dict.emplace_back(key, items[k + 1]);
    }
  }

  ValuePtr global(const std::string& module, const std::string& name) {
    const std::string full = module + "." + name;
    static const char* known[] = {"collections.OrderedDict", "torch._utils._rebuild_tensor_v2",
                                  "torch._utils._rebuild_parameter", "torch._utils._rebuild_tensor",
                                  "builtins.dict", "builtins.list", "builtins.set", "builtins.tuple",
                                  "__builtin__.set", "torch.device"};
    bool ok = false;
    for (const char* k : known) ok = ok || full == k;
    if (!ok && module == "torch" && name.size() > 7 && name.compare(name.size() - 7, 7, "Storage") == 0) {
      dtype_for_storage_type(name, source_);  // throws with the supported list when unknown
      ok = true;
    }
    if (!ok)
      throw Error("'" + source_ + "': the pickle names '" + full +
                  "', which t4t does not support (only state dicts of tensors, numbers, strings, lists "
                  "and dicts can be read; re-save the checkpoint with just the state_dict)");
    auto g = std::make_shared<Value>();
    g->kind = Kind::Global;
    g->s = full;
    return g;
  }

  static int64_t as_int(const ValuePtr& v, const Reader& r, const char* what) {
    if (v->kind == Kind::Int) return v->i;
    if (v->kind == Kind::Bool) return v->b ? 1 : 0;
    r.fail(std::string(what) + " must be an integer, got " + v->kind_name());
  }
  std::vector<int64_t> int_tuple(const ValuePtr& v, const char* what) const {
    if (v->kind != Kind::Tuple && v->kind != Kind::List) fail(std::string(what) + " must be a tuple");
    if (v->items.size() > kMaxDims) fail(std::string(what) + " has too many dimensions");
    std::vector<int64_t> out;
    for (const auto& x : v->items) out.push_back(as_int(x, *this, what));
    return out;
  }

  ValuePtr reduce(const ValuePtr& fn, const ValuePtr& args) {
    if (fn->kind != Kind::Global) fail("REDUCE on a " + fn->kind_name() + ", expected a known global");
    if (args->kind != Kind::Tuple) fail("REDUCE arguments must be a tuple");
    const auto& a = args->items;
    const std::string& name = fn->s;
    if (name == "collections.OrderedDict" || name == "builtins.dict") {
      auto d = track(Value::dictionary(name == "collections.OrderedDict"));
      if (!a.empty()) {
        // OrderedDict([(k, v), ...])
        if (a[0]->kind != Kind::List && a[0]->kind != Kind::Tuple) fail("OrderedDict(...) with a " + a[0]->kind_name());
        for (const auto& pair : a[0]->items) {
          if ((pair->kind != Kind::Tuple && pair->kind != Kind::List) || pair->items.size() != 2)
            fail("OrderedDict items must be pairs");
          set_items(*d, {pair->items[0], pair->items[1]});
        }
      }
      return d;
    }
    if (name == "builtins.list" || name == "builtins.set" || name == "__builtin__.set" || name == "builtins.tuple") {
      auto l = name == "builtins.tuple" ? Value::tuple() : track(Value::list());
      if (!a.empty()) {
        if (a[0]->kind != Kind::List && a[0]->kind != Kind::Tuple) fail(name + "(...) with a " + a[0]->kind_name());
        l->items = a[0]->items;
      }
      return l;
    }
    if (name == "torch.device") {
      if (a.empty() || a[0]->kind != Kind::String) fail("torch.device(...) needs a string");
      return Value::string(a[0]->s);
    }
    if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") {
      if (a.size() < 4) fail("_rebuild_tensor_v2 needs at least 4 arguments");
      return rebuild_tensor(a[0], a[1], a[2], a[3]);
    }
    if (name == "torch._utils._rebuild_parameter") {
      if (a.empty() || a[0]->kind != Kind::Tensor) fail("_rebuild_parameter needs a tensor");
      return a[0];
    }
    fail("cannot call " + name);
  }

  ValuePtr rebuild_tensor(const ValuePtr& storage, const ValuePtr& offset_v, const ValuePtr& size_v,
                          const ValuePtr& stride_v) {
    if (storage->kind != Kind::Storage) fail("_rebuild_tensor_v2 needs a storage, got " + storage->kind_name());
    const int64_t offset = as_int(offset_v, *this, "storage offset");
    const std::vector<int64_t> sizes = int_tuple(size_v, "tensor size");
    const std::vector<int64_t> strides = int_tuple(stride_v, "tensor stride");
    if (sizes.size() != strides.size()) fail("tensor size and stride differ in length");
    const int64_t storage_numel = storage->tensor.numel();
    if (offset < 0) fail("negative storage offset");
    // The view must stay inside its storage: otherwise as_strided would read out of bounds. Crafted
    // sizes and strides can make (size - 1) * stride overflow into a small number, so every product
    // and sum is checked.
    constexpr int64_t kMaxElements = int64_t(1) << 40;
    int64_t numel = 1, nonzero_numel = 1, last = offset;
    bool wrapped = false;
    for (size_t k = 0; k < sizes.size(); ++k) {
      if (sizes[k] < 0 || strides[k] < 0) fail("negative tensor size or stride");
      if (sizes[k] == 0) {
        numel = 0;
        continue;
      }
      if (__builtin_mul_overflow(nonzero_numel, sizes[k], &nonzero_numel) || nonzero_numel > kMaxElements)
        fail("tensor of size " + c10::str(c10::IntArrayRef(sizes)) + " has more than 2^40 elements");
      int64_t step = 0;
      wrapped = wrapped || __builtin_mul_overflow(sizes[k] - 1, strides[k], &step) ||
                __builtin_add_overflow(last, step, &last);
    }
    if (numel != 0) numel = nonzero_numel;
    if (numel > 0 && (wrapped || last >= storage_numel))
      fail("tensor of size " + c10::str(c10::IntArrayRef(sizes)) + " and stride " +
           c10::str(c10::IntArrayRef(strides)) + " at offset " + std::to_string(offset) + " reaches " +
           (wrapped ? std::string("beyond element 2^63") : "element " + std::to_string(last)) +
           " of a storage of " + std::to_string(storage_numel) + " elements");
    at::Tensor t = numel == 0 ? at::empty(sizes, storage->tensor.options())
                              : storage->tensor.as_strided(sizes, strides, offset);
    return Value::from_tensor(t);
  }

  ValuePtr persistent_load(const ValuePtr& pid) {
    // ('storage', storage_type, key, location, numel)
    if (pid->kind != Kind::Tuple || pid->items.size() < 5 || pid->items[0]->kind != Kind::String ||
        pid->items[0]->s != "storage")
      fail("unsupported persistent id (expected a torch storage)");
    const auto& type = pid->items[1];
    const auto& key = pid->items[2];
    if (type->kind != Kind::Global || key->kind != Kind::String) fail("malformed storage id");
    const int64_t numel = as_int(pid->items[4], *this, "storage size");
    if (numel < 0) fail("negative storage size");
    auto it = storages_.find(key->s);
    if (it != storages_.end()) return it->second;  // shared storage: one tensor, many views
    std::string type_name = type->s;
    if (type_name.rfind("torch.", 0) == 0) type_name = type_name.substr(6);
    auto v = std::make_shared<Value>();
    v->kind = Kind::Storage;
    v->storage_key = key->s;
    v->tensor = loader_(key->s, type_name, numel);
    storages_[key->s] = v;
    return v;
  }

  void build(const ValuePtr& target, const ValuePtr& state) {
    if (target->kind == Kind::Dict) {
      // OrderedDict.__reduce__ passes its __dict__ (state_dict's _metadata) as the BUILD state
      target->attributes = state;
      return;
    }
    if (target->kind == Kind::Tensor) return;  // tensor state (e.g. a Parameter's __dict__): not needed
    fail("BUILD on a " + target->kind_name());
  }

  const std::string& data_;
  const StorageLoader& loader_;
  const std::string& source_;
  size_t pos_ = 0;
  std::vector<ValuePtr> stack_;
  std::vector<size_t> marks_;
  std::unordered_map<uint64_t, ValuePtr> memo_;
  uint64_t memo_next_ = 0;
  std::map<std::string, ValuePtr> storages_;
  std::vector<std::weak_ptr<Value>> containers_;  // every list and dict made, see track()
  bool accepted_ = false;                         // STOP reached and the result checked
};

}  // namespace

ValuePtr read(const std::string& bytes, const StorageLoader& load_storage, const std::string& source) {
  Reader reader(bytes, load_storage, source);
  return reader.run();
}

// ---------------------------------------------------------------------------------------------
// Writer (protocol 2, the opcodes torch.save uses)

namespace {

class Writer {
 public:
  explicit Writer(std::vector<StorageRecord>* storages) : storages_(storages) {}

  std::string run(const Value& root) {
    out_ += '\x80';
    out_ += '\x02';
    value(root);
    out_ += '.';
    return out_;
  }

 private:
  void op(char c) { out_ += c; }
  template <typename T>
  void le(T v) {
    for (size_t k = 0; k < sizeof(T); ++k) out_ += static_cast<char>((static_cast<uint64_t>(v) >> (8 * k)) & 0xff);
  }
  void integer(int64_t v) {
    if (v >= 0 && v < 256) {
      op('K');
      le<uint8_t>(static_cast<uint8_t>(v));
    } else if (v >= 0 && v < 65536) {
      op('M');
      le<uint16_t>(static_cast<uint16_t>(v));
    } else if (v >= INT32_MIN && v <= INT32_MAX) {
      op('J');
      le<uint32_t>(static_cast<uint32_t>(static_cast<int32_t>(v)));
    } else {
      op('\x8a');
      le<uint8_t>(8);
      le<uint64_t>(static_cast<uint64_t>(v));
    }
  }
  void string(const std::string& s) {
    op('X');
    le<uint32_t>(static_cast<uint32_t>(s.size()));
    out_ += s;
  }
  void global(const char* module, const char* name) {
    op('c');
    out_ += module;
    out_ += '\n';
    out_ += name;
    out_ += '\n';
  }
  void ordered_dict_empty() {
    global("collections", "OrderedDict");
    op(')');
    op('R');
  }
  void int_tuple(c10::IntArrayRef v) {
    op('(');
    for (int64_t x : v) integer(x);
    op('t');
  }

  void value(const Value& v) {
    switch (v.kind) {
      case Kind::None: op('N'); break;
      case Kind::Bool: op(v.b ? '\x88' : '\x89'); break;
      case Kind::Int: integer(v.i); break;
      case Kind::Float: {
        op('G');
        uint64_t bits;
        std::memcpy(&bits, &v.f, 8);
        for (int k = 7; k >= 0; --k) out_ += static_cast<char>((bits >> (8 * k)) & 0xff);
        break;
      }
      case Kind::String: string(v.s); break;
      case Kind::Bytes: {
        // protocol 2 has no bytes opcode: Python 3 writes _codecs.encode(latin1 text, 'latin1')
        global("_codecs", "encode");
        std::string utf8;
        for (unsigned char c : v.s) {
          if (c < 0x80) utf8 += static_cast<char>(c);
          else {
            utf8 += static_cast<char>(0xc0 | (c >> 6));
            utf8 += static_cast<char>(0x80 | (c & 0x3f));
          }
        }
        string(utf8);
        string("latin1");
        op('\x86');
        op('R');
        break;
      }
      case Kind::List:
        op(']');
        if (!v.items.empty()) {
          op('(');
          for (const auto& x : v.items) value(*x);
          op('e');
        }
        break;
      case Kind::Tuple:
        op('(');
        for (const auto& x : v.items) value(*x);
        op('t');
        break;
      case Kind::Dict:
        if (v.ordered) ordered_dict_empty();
        else op('}');
        if (!v.dict.empty()) {
          op('(');
          for (const auto& [k, x] : v.dict) {
            value(*k);
            value(*x);
          }
          op('u');
        }
        if (v.attributes) {
          value(*v.attributes);
          op('b');
        }
        break;
      case Kind::Tensor: tensor(v.tensor); break;
      case Kind::Global: throw Error("cannot save a Python global (" + v.s + ")");
      case Kind::Storage: throw Error("cannot save a bare storage");
    }
  }

  void tensor(const at::Tensor& t_in) {
    if (!t_in.defined()) {
      op('N');
      return;
    }
    at::Tensor t = t_in.detach();
    if (!t.device().is_cpu()) t = t.cpu();
    if (t.is_sparse() || t.is_quantized()) throw Error("cannot save sparse or quantized tensors");
    const std::string storage_type = storage_type_for(t.scalar_type());
    // one record per storage: views into the same storage share it, keeping offsets and strides
    const void* base = t.storage().data();
    std::string key;
    auto it = keys_.find(base);
    if (it != keys_.end() && t.storage().nbytes() == storage_bytes_[base]) {
      key = it->second;
    } else {
      key = std::to_string(storages_->size());
      keys_[base] = key;
      storage_bytes_[base] = t.storage().nbytes();
      const int64_t numel = static_cast<int64_t>(t.storage().nbytes() / t.element_size());
      at::Tensor whole = at::empty({numel}, t.options());
      if (numel > 0) std::memcpy(whole.data_ptr(), t.storage().data(), t.storage().nbytes());
      storages_->push_back({key, whole});
    }
    const int64_t storage_numel = static_cast<int64_t>(t.storage().nbytes() / t.element_size());
    global("torch._utils", "_rebuild_tensor_v2");
    op('(');
    // persistent id ('storage', torch.FloatStorage, key, 'cpu', numel)
    op('(');
    string("storage");
    global("torch", storage_type.c_str());
    string(key);
    string("cpu");
    integer(storage_numel);
    op('t');
    op('Q');
    integer(t.storage_offset());
    int_tuple(t.sizes());
    int_tuple(t.strides());
    op('\x89');  // requires_grad False
    ordered_dict_empty();  // backward hooks
    op('t');
    op('R');
  }

  std::string out_;
  std::vector<StorageRecord>* storages_;
  std::map<const void*, std::string> keys_;
  std::map<const void*, size_t> storage_bytes_;
};

}  // namespace

std::string write(const Value& root, std::vector<StorageRecord>* storages) {
  Writer w(storages);
  return w.run(root);
}

}  // namespace t4t::pickle
