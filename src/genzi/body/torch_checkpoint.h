#pragma once
// Tensors out of a torch.save zip archive (the format of torch >= 1.6), e.g. a PyTorch-Lightning .ckpt:
// libtorch's zip reader (caffe2::serialize::PyTorchStreamReader) for the records and genzi's data-only
// pickle reader (torch_pickle.h) for data.pkl. A torch-side header: include it only from TORCH_SOURCES.
#include <ATen/core/Tensor.h>

#include <filesystem>
#include <map>
#include <string>

namespace genzi::body {

// The tensors held by the dict under `entry` in the archive's top-level dict ("state_dict" in a Lightning
// checkpoint), or by the top-level dict itself when `entry` is empty (torch.save(module.state_dict())).
// Values of that dict that are not tensors are skipped. Everything else in the file (optimizer states,
// callbacks, hyper-parameters, instances of foreign classes) is parsed as inert data and never materialised.
// Tensors come back as contiguous CPU copies in their stored dtype; CUDA-saved storages load on the CPU.
// Throws genzi::Error for: a file that is no zip (with a pointer to the conversion for the legacy pre-1.6
// format), a missing data.pkl or entry, keys that are not strings or repeat, a storage record that is
// missing or of the wrong size, a view reaching outside its storage, and unsupported storage types.
std::map<std::string, at::Tensor> read_torch_checkpoint_tensors(const std::filesystem::path& path,
                                                               const std::string& entry = "state_dict");

}  // namespace genzi::body
