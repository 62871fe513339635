#pragma once
// A data-only reader for the pickle inside a torch.save zip archive (its data.pkl), torch-free so it can be
// fuzzed alone. libtorch's own unpickler (torch::pickle_load) cannot read what Python's torch.save writes for
// ordinary dicts (it lacks the SETITEM opcode) and rejects any class it does not know, and a PyTorch-Lightning
// checkpoint holds both. This reader executes nothing: every class reference becomes an opaque `object` that
// records its name and arguments, except the few torch and collections callables it interprets (tensor
// rebuilding, parameters, OrderedDict), so foreign objects beside the tensors do no harm.
//
// Pickle protocols 2 to 5 as Python writes them (torch.save uses 2) are read; the text opcodes of protocol 0
// and out-of-band buffers are rejected with a genzi::Error.
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace genzi::body {

struct PickleValue;
using PickleRef = std::shared_ptr<PickleValue>;

// A tensor as torch.save pickles it: a view into a storage that the archive keeps in record data/<key>.
struct PickledTensor {
  std::string storage_key;
  std::string storage_type;  // the storage class, e.g. "torch.FloatStorage"
  int64_t storage_numel = 0;
  int64_t storage_offset = 0;  // in elements
  std::vector<int64_t> sizes;
  std::vector<int64_t> strides;  // in elements
};

struct PickleValue {
  enum class Kind {
    none, boolean, integer, big_integer, floating, string, bytes, list, tuple, dict, set,
    global,   // a class or function reference: `text` is "module.name"
    object,   // the result of calling a global: `text` names it, `items` are the arguments, `state` is BUILD's
    storage,  // a persistent storage reference (only ever an argument of a tensor)
    tensor,
  };
  Kind kind = Kind::none;
  bool boolean = false;
  int64_t integer = 0;
  double floating = 0.0;
  std::string text;                                    // string, bytes, global and object names
  std::vector<PickleRef> items;    // list, tuple, set; object: its arguments, then items of a list subclass
  std::vector<std::pair<PickleRef, PickleRef>> entries;  // dict and dict subclass, as pickled (keys may repeat)
  PickleRef state;                                     // object: what BUILD gave it (may be null)
  PickledTensor tensor;                                // tensor; storage uses its storage_* fields

  PickleValue() = default;
  explicit PickleValue(Kind k) : kind(k) {}
  PickleValue(const PickleValue&) = delete;
  PickleValue& operator=(const PickleValue&) = delete;
  // Releases children iteratively: a hostile pickle can nest millions deep, and recursive destruction
  // would overflow the stack.
  ~PickleValue();

  bool is_string() const { return kind == Kind::string; }
  // The value of the first entry with this string key (in a dict or a dict subclass), or null.
  const PickleValue* find(std::string_view key) const;
};

const char* pickle_kind_name(PickleValue::Kind kind);  // "dict", "tensor", ...

// Parses one pickle (up to its STOP opcode) and returns the value it builds. `origin` names the input in
// errors. Throws genzi::Error for malformed or truncated input and for unsupported opcodes.
PickleRef parse_torch_pickle(std::span<const std::uint8_t> bytes, const std::string& origin);

}  // namespace genzi::body
