// The data-only pickle reader: Python's own pickles at protocols 2-5 (from tests/oracle/vposer_oracle.py),
// torch.save's tensor records and foreign classes, and hostile input.
#include "genzi/body/torch_pickle.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "genzi/core/atomic_file.h"
#include "genzi/core/error.h"
#include "test_paths.h"
#include "vposer_oracle.h"

namespace genzi::body {
namespace {

using namespace std::string_literals;
using Kind = PickleValue::Kind;
using Bytes = std::vector<std::uint8_t>;

std::string hex(const std::string& s) {
  static const char* digits = "0123456789abcdef";
  std::string out;
  for (unsigned char c : s) {
    out += digits[c >> 4];
    out += digits[c & 15];
  }
  return out;
}

// The same canonical text as canon() in the oracle. (Built by appending: GCC 12 misreports
// "literal" + std::string chains with -Wrestrict.)
std::string canon(const PickleValue& v);

std::string joined(const std::vector<PickleRef>& items, const char* open, const char* close) {
  std::string out = open;
  for (std::size_t i = 0; i < items.size(); ++i) {
    if (i) out += ',';
    out += canon(*items[i]);
  }
  out += close;
  return out;
}

std::string canon(const PickleValue& v) {
  std::string out;
  switch (v.kind) {
    case Kind::none: return "None";
    case Kind::boolean: return v.boolean ? "True" : "False";
    case Kind::integer: return std::to_string(v.integer);
    case Kind::big_integer: return "bigint";
    case Kind::floating: {
      char buffer[64];
      std::snprintf(buffer, sizeof buffer, "%.17g", v.floating);
      return buffer;
    }
    case Kind::string:
      out = "s";
      out += hex(v.text);
      return out;
    case Kind::bytes:
      out = "b";
      out += hex(v.text);
      return out;
    case Kind::tuple: return joined(v.items, "(", ")");
    case Kind::list: return joined(v.items, "[", "]");
    case Kind::set: return joined(v.items, "set{", "}");
    case Kind::dict:
      out = "{";
      for (std::size_t i = 0; i < v.entries.size(); ++i) {
        if (i) out += ',';
        out += canon(*v.entries[i].first);
        out += ':';
        out += canon(*v.entries[i].second);
      }
      out += '}';
      return out;
    default:
      out = "<";
      out += pickle_kind_name(v.kind);
      out += ' ';
      out += v.text;
      out += '>';
      return out;
  }
}

PickleRef parse(const Bytes& bytes) { return parse_torch_pickle(bytes, "test.pkl"); }

Bytes bytes_of(const std::string& s) { return Bytes(s.begin(), s.end()); }

TEST(TorchPickle, ReadsPythonPicklesAtEveryProtocol) {
  const auto dir = test::scratch_dir("body_torch_pickle");
  ASSERT_NO_FATAL_FAILURE(test_support::run_vposer_oracle("pickles --out '" + dir.string() + "'", dir));
  std::ifstream expected(dir / "expected.txt");
  std::string line;
  int count = 0;
  while (std::getline(expected, line)) {
    const auto space = line.find(' ');
    const std::string file = line.substr(0, space);
    const std::string text = read_file(dir / file);
    const PickleRef value = parse(bytes_of(text));
    EXPECT_EQ(canon(*value), line.substr(space + 1)) << file;
    ++count;
  }
  EXPECT_EQ(count, 4 * 7 + 3 + 2 * 1);  // 7 cases at every protocol, bytes from 3, sets from 4

  // Shared references stay shared (a memoised list is one object).
  const PickleRef shared = parse(bytes_of(read_file(dir / "p2_shared.pkl")));
  ASSERT_EQ(shared->kind, Kind::dict);
  EXPECT_EQ(shared->find("a"), shared->find("b"));
}

TEST(TorchPickle, TensorsForeignClassesAndStates) {
  // What torch.save writes for {'w': tensor, 'cb': {SomeClass: 1}, 'obj': SomeClass(...)}, by hand:
  // protocol 2, a tensor via _rebuild_tensor_v2 with a persistent storage id, an unknown class as a dict
  // key, and an instance built with NEWOBJ + BUILD.
  std::string p = "\x80\x02}q\x00("s;
  p += "X\x01\x00\x00\x00w"s;
  p += "ctorch._utils\n_rebuild_tensor_v2\nq\x01("s;
  p += "(X\x07\x00\x00\x00storageq\x02" "ctorch\nFloatStorage\nq\x03X\x01\x00\x00\x00" "0X\x03\x00\x00\x00" "cpuK\x0ctq\x04Q"s;
  p += "K\x02K\x02K\x03\x86K\x03K\x01\x86\x89" "ccollections\nOrderedDict\n)Rtq\x05R"s;
  p += "X\x02\x00\x00\x00" "cb}cpytorch_lightning.callbacks\nModelCheckpoint\nK\x01s"s;
  p += "X\x03\x00\x00\x00objcargparse\nNamespace\n)\x81}X\x01\x00\x00\x00" "aK\x05sb"s;
  p += "u."s;
  const PickleRef root = parse(bytes_of(p));
  ASSERT_EQ(root->kind, Kind::dict);
  const PickleValue* w = root->find("w");
  ASSERT_NE(w, nullptr);
  ASSERT_EQ(w->kind, Kind::tensor);
  EXPECT_EQ(w->tensor.storage_key, "0");
  EXPECT_EQ(w->tensor.storage_type, "torch.FloatStorage");
  EXPECT_EQ(w->tensor.storage_numel, 12);
  EXPECT_EQ(w->tensor.storage_offset, 2);
  EXPECT_EQ(w->tensor.sizes, (std::vector<int64_t>{2, 3}));
  EXPECT_EQ(w->tensor.strides, (std::vector<int64_t>{3, 1}));
  const PickleValue* cb = root->find("cb");
  ASSERT_NE(cb, nullptr);
  ASSERT_EQ(cb->entries.size(), 1u);
  EXPECT_EQ(cb->entries[0].first->kind, Kind::global);
  EXPECT_EQ(cb->entries[0].first->text, "pytorch_lightning.callbacks.ModelCheckpoint");
  const PickleValue* obj = root->find("obj");
  ASSERT_NE(obj, nullptr);
  EXPECT_EQ(obj->kind, Kind::object);
  EXPECT_EQ(obj->text, "argparse.Namespace");
  ASSERT_TRUE(obj->state);
  EXPECT_EQ(obj->state->find("a")->integer, 5);
}

TEST(TorchPickle, RejectsMalformedInputAndSurvivesDeepNesting) {
  auto message = [](const std::string& p) {
    try {
      parse(bytes_of(p));
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message("\x80\x02}q\x00(X\x05\x00\x00\x00" "ab"s).find("truncated"), std::string::npos);
  EXPECT_NE(message("\x80\x02I12\n."s).find("unsupported pickle opcode 0x49"), std::string::npos);  // protocol 0 INT
  EXPECT_NE(message("\x80\x09."s).find("protocol"), std::string::npos);
  EXPECT_NE(message("\x80\x02h\x07."s).find("memo entry 7"), std::string::npos);
  EXPECT_NE(message("\x80\x02K\x01K\x02."s).find("2 values"), std::string::npos);
  EXPECT_NE(message("\x80\x02."s).find("0 values"), std::string::npos);
  EXPECT_NE(message("\x80\x02]K\x01K\x02s."s).find("SETITEM"), std::string::npos);
  EXPECT_NE(message("\x80\x02(K\x01\x30\x30."s).find("empty stack"), std::string::npos);  // pops below a mark
  EXPECT_NE(message("\x80\x02K\x01Q."s).find("persistent id"), std::string::npos);
  EXPECT_NE(message("\x80\x02u."s).find("mark"), std::string::npos);
  EXPECT_NE(message(""s).find("truncated"), std::string::npos);

  // Hundreds of thousands of nested lists: parsing and destruction must not recurse.
  constexpr int depth = 300'000;
  std::string deep = "\x80\x02";
  deep.append(depth, ']');
  deep.append(depth - 1, 'a');
  deep += '.';
  PickleRef value = parse(bytes_of(deep));
  int levels = 1;
  for (const PickleValue* v = value.get(); !v->items.empty(); v = v->items[0].get()) ++levels;
  EXPECT_EQ(levels, depth);
  value.reset();
}

}  // namespace
}  // namespace genzi::body
