#include "genzi/body/torch_checkpoint.h"

#include <caffe2/serialize/inline_container.h>
#include <torch/types.h>

#include <array>
#include <cstring>
#include <fstream>
#include <optional>
#include <set>

#include "genzi/body/torch_pickle.h"
#include "genzi/core/error.h"

namespace genzi::body {
namespace {

namespace fs = std::filesystem;
using Kind = PickleValue::Kind;

std::optional<at::ScalarType> storage_scalar_type(std::string type) {
  // torch 1.x names storages of CUDA tensors torch.cuda.<Type>Storage; the bytes are the same.
  if (type.rfind("torch.cuda.", 0) == 0) type = "torch." + type.substr(11);
  static const std::map<std::string, at::ScalarType> types = {
      {"torch.FloatStorage", at::kFloat}, {"torch.DoubleStorage", at::kDouble}, {"torch.HalfStorage", at::kHalf},
      {"torch.BFloat16Storage", at::kBFloat16}, {"torch.LongStorage", at::kLong}, {"torch.IntStorage", at::kInt},
      {"torch.ShortStorage", at::kShort}, {"torch.CharStorage", at::kChar}, {"torch.ByteStorage", at::kByte},
      {"torch.BoolStorage", at::kBool},
  };
  const auto it = types.find(type);
  if (it == types.end()) return std::nullopt;
  return it->second;
}

// The first bytes tell a zip archive from the legacy torch.save stream (a pickled magic number).
void check_container(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot open checkpoint", {.file = path.string()});
  std::array<char, 4> head{};
  in.read(head.data(), head.size());
  if (in.gcount() == 4 && std::memcmp(head.data(), "PK\x03\x04", 4) == 0) return;
  const bool legacy = in.gcount() >= 3 && static_cast<unsigned char>(head[0]) == 0x80 &&
                      static_cast<unsigned char>(head[2]) == 0x8a;
  throw Error(legacy ? "checkpoint uses the legacy torch.save format of torch < 1.6, which genzi does not read"
                     : "not a torch.save zip archive",
              {.file = path.string(), .field = "format",
               .expected = "a torch >= 1.6 zip checkpoint; re-save it with torch.save, or export its state_dict "
                           "to .npz or .safetensors"});
}

class Materialiser {
 public:
  Materialiser(caffe2::serialize::PyTorchStreamReader& reader, const std::string& origin)
      : reader_(reader), origin_(origin) {}

  at::Tensor tensor(const std::string& name, const PickledTensor& t) {
    const auto type = storage_scalar_type(t.storage_type);
    if (!type) {
      throw Error("unsupported tensor storage type", {.file = origin_, .field = name, .value = t.storage_type,
                                                       .expected = "a float, integer or bool storage"});
    }
    const at::Tensor& storage = this->storage(name, t, *type);
    const int64_t numel = storage.numel();
    bool ok = t.storage_offset >= 0 && t.storage_offset <= numel;
    bool empty = false;
    int64_t last = t.storage_offset;  // the largest element index the view touches
    for (std::size_t d = 0; ok && d < t.sizes.size(); ++d) {
      ok = t.sizes[d] >= 0 && t.strides[d] >= 0;
      if (!ok) break;
      if (t.sizes[d] == 0) {
        empty = true;
        continue;
      }
      int64_t step = 0;
      ok = !__builtin_mul_overflow(t.sizes[d] - 1, t.strides[d], &step) && !__builtin_add_overflow(last, step, &last);
    }
    if (ok && !empty) ok = last < numel;
    if (!ok) {
      throw Error("tensor view reaches outside its storage", {.file = origin_, .field = name,
                                                               .value = "offset " + std::to_string(t.storage_offset),
                                                               .expected = std::to_string(numel) + " elements"});
    }
    return storage.as_strided(t.sizes, t.strides, t.storage_offset).clone(at::MemoryFormat::Contiguous);
  }

 private:
  const at::Tensor& storage(const std::string& name, const PickledTensor& t, at::ScalarType type) {
    const auto cached = storages_.find(t.storage_key);
    if (cached != storages_.end()) {
      if (cached->second.scalar_type() != type) {
        throw Error("storage is used with two dtypes", {.file = origin_, .field = name, .value = t.storage_type});
      }
      return cached->second;
    }
    const std::string record = "data/" + t.storage_key;
    at::DataPtr data;
    std::size_t size = 0;
    try {
      if (!reader_.hasRecord(record)) throw Error("checkpoint lacks a tensor's storage record", {.file = origin_, .field = name, .value = record});
      std::tie(data, size) = reader_.getRecord(record);
    } catch (const c10::Error& e) {
      throw Error("cannot read storage record", {.file = origin_, .field = record, .value = e.what_without_backtrace()});
    }
    const std::size_t element = c10::elementSize(type);
    if (t.storage_numel < 0 || size % element != 0 || size / element != static_cast<std::size_t>(t.storage_numel)) {
      throw Error("storage record size does not match its element count",
                  {.file = origin_, .field = record, .value = std::to_string(size) + " bytes",
                   .expected = std::to_string(t.storage_numel) + " x " + std::to_string(element) + " bytes"});
    }
    at::Tensor storage = at::empty({t.storage_numel}, at::TensorOptions().dtype(type));
    if (size > 0) std::memcpy(storage.data_ptr(), data.get(), size);
    return storages_.emplace(t.storage_key, std::move(storage)).first->second;
  }

  caffe2::serialize::PyTorchStreamReader& reader_;
  const std::string& origin_;
  std::map<std::string, at::Tensor> storages_;
};

}  // namespace

std::map<std::string, at::Tensor> read_torch_checkpoint_tensors(const fs::path& path, const std::string& entry) {
  const std::string origin = path.string();
  check_container(path);
  std::unique_ptr<caffe2::serialize::PyTorchStreamReader> reader;
  PickleRef root;
  try {
    reader = std::make_unique<caffe2::serialize::PyTorchStreamReader>(origin);
    if (!reader->hasRecord("data.pkl")) {
      throw Error("archive has no data.pkl; it is not a torch.save checkpoint (a TorchScript file?)",
                  {.file = origin, .field = "data.pkl"});
    }
    auto [data, size] = reader->getRecord("data.pkl");
    root = parse_torch_pickle({static_cast<const std::uint8_t*>(data.get()), size}, origin);
  } catch (const c10::Error& e) {
    throw Error("cannot read torch.save archive", {.file = origin, .field = "zip", .value = e.what_without_backtrace()});
  }

  const PickleValue* dict = root.get();
  if (!entry.empty()) {
    dict = root->find(entry);
    if (dict == nullptr) {
      std::string keys;
      if (root->kind == Kind::dict) {
        for (const auto& [k, v] : root->entries) {
          if (k->is_string()) keys += (keys.empty() ? "" : ", ") + k->text;
        }
      }
      throw Error("checkpoint has no '" + entry + "' entry", {.file = origin, .field = entry,
                                                              .value = root->kind == Kind::dict ? "keys: " + keys
                                                                                               : pickle_kind_name(root->kind),
                                                              .expected = "a dict with '" + entry + "'"});
    }
  }
  if (dict->kind != Kind::dict) {
    throw Error("checkpoint entry is not a dict", {.file = origin, .field = entry.empty() ? "<top level>" : entry,
                                                   .value = pickle_kind_name(dict->kind)});
  }

  Materialiser materialiser(*reader, origin);
  std::map<std::string, at::Tensor> tensors;
  std::set<std::string> seen;
  for (const auto& [key, value] : dict->entries) {
    if (!key->is_string()) {
      throw Error("state dict key is not a string", {.file = origin, .field = entry, .value = pickle_kind_name(key->kind)});
    }
    if (!seen.insert(key->text).second) throw Error("state dict repeats a key", {.file = origin, .field = key->text});
    if (value->kind != Kind::tensor) continue;
    try {
      tensors.emplace(key->text, materialiser.tensor(key->text, value->tensor));
    } catch (const c10::Error& e) {
      throw Error("cannot read tensor", {.file = origin, .field = key->text, .value = e.what_without_backtrace()});
    }
  }
  return tensors;
}

}  // namespace genzi::body
