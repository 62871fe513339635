#include "genzi/core/tensor_io.h"

#include <gtest/gtest.h>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "test_paths.h"

namespace genzi {
namespace {

TEST(TensorIo, ArraysBecomeTensorsOfTheRightTypeAndValues) {
  const std::vector<std::int64_t> values = {0, 1, 2, 3, 4, 5};
  const std::pair<DType, at::ScalarType> cases[] = {
      {DType::f32, at::kFloat}, {DType::f64, at::kDouble}, {DType::f16, at::kHalf}, {DType::bf16, at::kBFloat16},
      {DType::i8, at::kChar},   {DType::i16, at::kShort},  {DType::i32, at::kInt},  {DType::i64, at::kLong},
      {DType::u8, at::kByte},   {DType::u16, at::kInt},    {DType::u32, at::kLong}, {DType::u64, at::kLong}};
  for (const auto& [dtype, scalar] : cases) {
    const at::Tensor t = to_tensor(NdArray::from_ints({2, 3}, values, dtype));
    EXPECT_EQ(t.scalar_type(), scalar) << dtype_name(dtype);
    EXPECT_EQ(t.sizes(), at::IntArrayRef({2, 3}));
    EXPECT_TRUE(at::equal(t.to(at::kLong), at::arange(6, at::kLong).reshape({2, 3}))) << dtype_name(dtype);
  }
  const at::Tensor b = to_tensor(NdArray::from_ints({3}, std::vector<std::int64_t>{1, 0, 1}, DType::boolean));
  EXPECT_EQ(b.scalar_type(), at::kBool);
  EXPECT_EQ(b.sum().item<std::int64_t>(), 2);
  // The SMPL-X kintree sentinel (uint32 max) survives widening to int64.
  const at::Tensor k = to_tensor(NdArray::from_ints({1}, std::vector<std::int64_t>{4294967295}, DType::u32));
  EXPECT_EQ(k.item<std::int64_t>(), 4294967295);
  NdArray too_big{DType::u64, {1}, std::vector<std::uint8_t>(8, 0xff)};
  EXPECT_THROW(to_tensor(too_big), Error);
  EXPECT_EQ(to_tensor(NdArray::from_doubles({}, std::vector<double>{2.5})).item<double>(), 2.5);
}

TEST(TensorIo, TensorsBecomeCOrderArraysIncludingHalfTypes) {
  const at::Tensor base = at::arange(12, at::kFloat).reshape({3, 4}) * 0.5 - 1.0;
  for (const at::ScalarType type : {at::kHalf, at::kBFloat16, at::kLong, at::kFloat}) {
    const at::Tensor transposed = base.to(type).t();  // non-contiguous
    ASSERT_FALSE(transposed.is_contiguous());
    const NdArray a = from_tensor(transposed);
    EXPECT_EQ(a.shape, (std::vector<std::int64_t>{4, 3}));
    const at::Tensor expected = transposed.contiguous().to(at::kDouble).flatten();
    const std::vector<double> got = a.to_doubles();
    for (std::int64_t i = 0; i < 12; ++i) EXPECT_EQ(got[static_cast<std::size_t>(i)], expected[i].item<double>()) << c10::toString(type);
    EXPECT_TRUE(at::equal(to_tensor(a), transposed)) << c10::toString(type);
  }
  EXPECT_EQ(from_tensor(at::ones({2}, at::kHalf)).dtype, DType::f16);
  EXPECT_EQ(from_tensor(at::ones({2}, at::kBFloat16)).dtype, DType::bf16);
  EXPECT_THROW(from_tensor(at::ones({2}, at::kComplexFloat)), Error);
  EXPECT_THROW(from_tensor(at::Tensor()), Error);
}

TEST(TensorIo, SafetensorsRoundTripAndUnalignedLoad) {
  const auto dir = test::scratch_dir("tensor-io");
  std::map<std::string, at::Tensor> tensors = {
      {"unet.w", at::randn({4, 3, 2}, at::kFloat)},
      {"unet.w16", at::randn({5}, at::kFloat).to(at::kHalf)},
      {"unet.bf", at::randn({2, 2}, at::kFloat).to(at::kBFloat16)},
      {"text.position_ids", at::arange(7, at::kLong).unsqueeze(0)},
      {"mask", at::tensor({1, 0, 1}).to(at::kBool)},
      {"scalar", at::scalar_tensor(3.0, at::kDouble)},
  };
  save_safetensors(dir / "m.safetensors", tensors, {{"format", "pt"}});
  const auto back = load_safetensors(dir / "m.safetensors");
  ASSERT_EQ(back.size(), tensors.size());
  for (const auto& [name, t] : tensors) {
    ASSERT_TRUE(back.contains(name)) << name;
    EXPECT_EQ(back.at(name).scalar_type(), t.scalar_type()) << name;
    EXPECT_TRUE(at::equal(back.at(name), t)) << name;
  }

  // An odd header length puts the I64 data at an odd file offset, so it must be copied, not reinterpreted.
  const std::string header = R"({"ids":{"dtype":"I64","shape":[3],"data_offsets":[0,24]},"__metadata__":{}})";
  ASSERT_EQ(header.size() % 2, 1u);
  std::string file;
  for (int i = 0; i < 8; ++i) file += static_cast<char>(std::uint64_t(header.size()) >> (8 * i));
  file += header;
  for (const std::int64_t v : {std::int64_t{-5}, std::int64_t{6}, std::int64_t{1} << 40}) file.append(reinterpret_cast<const char*>(&v), 8);
  write_file_atomically(dir / "odd.safetensors", file);
  const SafetensorsFile odd(dir / "odd.safetensors");
  const at::Tensor ids = load_tensor(odd, "ids");
  EXPECT_EQ(ids.scalar_type(), at::kLong);
  EXPECT_TRUE(at::equal(ids, at::tensor({std::int64_t{-5}, std::int64_t{6}, std::int64_t{1} << 40})));
  try {
    load_tensor(odd, "missing");
    ADD_FAILURE() << "loaded a missing tensor";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().file, (dir / "odd.safetensors").string());
    EXPECT_EQ(e.context().field, "missing");
  }
  try {
    save_safetensors(dir / "bad.safetensors", {{"c", at::ones({1}, at::kComplexFloat)}});
    ADD_FAILURE() << "saved a complex tensor";
  } catch (const Error& e) {
    EXPECT_EQ(e.context().field, "c.dtype");
  }
}

}  // namespace
}  // namespace genzi
