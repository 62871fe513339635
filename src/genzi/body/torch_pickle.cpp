#include "genzi/body/torch_pickle.h"

#include <bit>
#include <unordered_map>

#include "genzi/core/error.h"

namespace genzi::body {
namespace {

using Kind = PickleValue::Kind;

PickleRef make(Kind kind) { return std::make_shared<PickleValue>(kind); }

PickleRef make_string(Kind kind, std::string text) {
  PickleRef value = make(kind);
  value->text = std::move(text);
  return value;
}

PickleRef make_integer(int64_t i) {
  PickleRef value = make(Kind::integer);
  value->integer = i;
  return value;
}

std::string hex_byte(std::uint8_t b) {
  static const char* digits = "0123456789abcdef";
  return std::string("0x") + digits[b >> 4] + digits[b & 15];
}

class Machine {
 public:
  Machine(std::span<const std::uint8_t> bytes, const std::string& origin) : bytes_(bytes), origin_(origin) {}

  PickleRef run() {
    while (true) {
      const std::size_t at = pos_;
      const std::uint8_t op = u8();
      if (op == '.') break;  // STOP
      step(op, at);
    }
    if (stack_.size() != 1) fail("pickle stops with " + std::to_string(stack_.size()) + " values on the stack", "1");
    return stack_.back();
  }

 private:
  [[noreturn]] void fail(const std::string& message, const std::string& expected = "") const {
    throw Error(message, {.file = origin_, .field = "data.pkl", .value = "byte " + std::to_string(op_at_),
                          .expected = expected});
  }

  // --- input -------------------------------------------------------------------------------------------
  std::span<const std::uint8_t> take(std::uint64_t n) {
    if (n > bytes_.size() - pos_) fail("pickle is truncated", std::to_string(n) + " more bytes");
    const auto out = bytes_.subspan(pos_, n);
    pos_ += n;
    return out;
  }
  std::uint8_t u8() { return take(1)[0]; }
  std::uint64_t unsigned_le(int n) {
    const auto b = take(n);
    std::uint64_t v = 0;
    for (int i = n - 1; i >= 0; --i) v = (v << 8) | b[i];
    return v;
  }
  std::string text(std::uint64_t n) {
    const auto b = take(n);
    return std::string(reinterpret_cast<const char*>(b.data()), b.size());
  }
  std::string line() {
    const std::size_t start = pos_;
    while (pos_ < bytes_.size() && bytes_[pos_] != '\n') ++pos_;
    if (pos_ == bytes_.size()) fail("pickle is truncated inside a GLOBAL name", "a newline");
    std::string out(reinterpret_cast<const char*>(bytes_.data() + start), pos_ - start);
    ++pos_;
    return out;
  }
  // Python's LONG1/LONG4: little-endian two's complement of any length.
  PickleRef long_integer(std::uint64_t n) {
    const auto b = take(n);
    if (n == 0) return make_integer(0);
    if (n > 8) {
      PickleRef big = make(Kind::big_integer);
      big->text = std::to_string(n) + "-byte integer";
      return big;
    }
    std::uint64_t v = 0;
    for (std::size_t i = n; i-- > 0;) v = (v << 8) | b[i];
    if (n < 8 && (b[n - 1] & 0x80)) v |= ~std::uint64_t{0} << (8 * n);  // sign-extend
    return make_integer(static_cast<int64_t>(v));
  }

  // --- stack -------------------------------------------------------------------------------------------
  PickleRef pop() {
    if (stack_.size() <= floor()) fail("pickle pops from an empty stack");
    PickleRef v = std::move(stack_.back());
    stack_.pop_back();
    return v;
  }
  PickleRef& top() {
    if (stack_.size() <= floor()) fail("pickle reads from an empty stack");
    return stack_.back();
  }
  std::size_t floor() const { return marks_.empty() ? 0 : marks_.back(); }
  std::vector<PickleRef> pop_to_mark() {
    if (marks_.empty()) fail("pickle uses a mark it never set");
    const std::size_t mark = marks_.back();
    marks_.pop_back();
    std::vector<PickleRef> out(std::make_move_iterator(stack_.begin() + static_cast<std::ptrdiff_t>(mark)),
                               std::make_move_iterator(stack_.end()));
    stack_.resize(mark);
    return out;
  }
  void push(PickleRef v) { stack_.push_back(std::move(v)); }

  PickleRef tuple(std::vector<PickleRef> items) {
    PickleRef t = make(Kind::tuple);
    t->items = std::move(items);
    return t;
  }
  void set_items(PickleValue& dict, std::vector<PickleRef>& flat) {
    // An object here is a dict subclass (NEWOBJ, then its items); it keeps them in `entries` too.
    if (dict.kind != Kind::dict && dict.kind != Kind::object) {
      fail(std::string("SETITEM(S) on a ") + pickle_kind_name(dict.kind), "a dict");
    }
    if (flat.size() % 2 != 0) fail("SETITEMS with an odd number of values");
    // Entries stay as pickled (a hostile file may repeat a key); readers that need unique keys check.
    for (std::size_t i = 0; i < flat.size(); i += 2) dict.entries.emplace_back(flat[i], flat[i + 1]);
  }
  void append_items(PickleValue& container, std::vector<PickleRef>& items) {
    if (container.kind != Kind::list && container.kind != Kind::set && container.kind != Kind::object) {
      fail(std::string("APPEND(S) on a ") + pickle_kind_name(container.kind), "a list");
    }
    // An object here is a list subclass; its items are kept after its constructor arguments.
    for (auto& item : items) container.items.push_back(std::move(item));
  }
  void memo_put(std::uint64_t index) { memo_[index] = top(); }
  void memo_get(std::uint64_t index) {
    const auto it = memo_.find(index);
    if (it == memo_.end()) fail("pickle refers to memo entry " + std::to_string(index) + " it never stored");
    push(it->second);
  }

  // --- calls -------------------------------------------------------------------------------------------
  static int64_t int_of(const PickleRef& v, bool* ok) {
    if (v->kind == Kind::integer) return v->integer;
    if (v->kind == Kind::boolean) return v->boolean ? 1 : 0;
    *ok = false;
    return 0;
  }
  std::vector<int64_t> ints_of(const PickleRef& v, bool* ok) {
    std::vector<int64_t> out;
    if (v->kind != Kind::tuple && v->kind != Kind::list) {
      *ok = false;
      return out;
    }
    for (const auto& item : v->items) out.push_back(int_of(item, ok));
    return out;
  }

  PickleRef rebuild_tensor(const std::vector<PickleRef>& args) {
    // _rebuild_tensor_v2(storage, storage_offset, size, stride, requires_grad, backward_hooks[, metadata])
    if (args.size() < 4 || args[0]->kind != Kind::storage) {
      fail("unexpected arguments to torch._utils._rebuild_tensor_v2", "(storage, offset, size, stride, ...)");
    }
    bool ok = true;
    PickleRef t = make(Kind::tensor);
    t->tensor.storage_key = args[0]->tensor.storage_key;
    t->tensor.storage_type = args[0]->tensor.storage_type;
    t->tensor.storage_numel = args[0]->tensor.storage_numel;
    t->tensor.storage_offset = int_of(args[1], &ok);
    t->tensor.sizes = ints_of(args[2], &ok);
    t->tensor.strides = ints_of(args[3], &ok);
    if (!ok || t->tensor.sizes.size() != t->tensor.strides.size()) {
      fail("malformed tensor offset, size or stride in torch._utils._rebuild_tensor_v2");
    }
    return t;
  }

  PickleRef call(const PickleRef& callable, std::vector<PickleRef> args) {
    const std::string name = callable->kind == Kind::global ? callable->text : std::string("<call>");
    if (name == "torch._utils._rebuild_tensor_v2" || name == "torch._utils._rebuild_tensor") return rebuild_tensor(args);
    if ((name == "torch._utils._rebuild_parameter" || name == "torch._utils._rebuild_parameter_with_state") &&
        !args.empty() && args[0]->kind == Kind::tensor) {
      return args[0];  // a Parameter's data is all a reader needs
    }
    if (name == "collections.OrderedDict") return make(Kind::dict);  // its items follow as SETITEMS
    PickleRef object = make(Kind::object);
    object->text = name;
    object->items = std::move(args);
    return object;
  }

  PickleRef persistent(const PickleRef& pid) {
    // torch.save: ('storage', storage_type, key, location, numel)
    const auto& f = pid->items;
    if (pid->kind != Kind::tuple || f.size() < 5 || !f[0]->is_string() || f[0]->text != "storage" ||
        f[1]->kind != Kind::global || f[2]->kind != Kind::string || f[4]->kind != Kind::integer) {
      fail("unsupported persistent id", "('storage', type, key, location, numel)");
    }
    PickleRef s = make(Kind::storage);
    s->tensor.storage_type = f[1]->text;
    s->tensor.storage_key = f[2]->text;
    s->tensor.storage_numel = f[4]->integer;
    return s;
  }

  // --- one opcode --------------------------------------------------------------------------------------
  void step(std::uint8_t op, std::size_t at) {
    op_at_ = at;
    switch (op) {
      case 0x80: {  // PROTO
        const std::uint8_t version = u8();
        if (version > 5) fail("unsupported pickle protocol " + std::to_string(version), "2 to 5");
        return;
      }
      case 0x95: take(8); return;  // FRAME: a length hint only
      case '(': marks_.push_back(stack_.size()); return;
      case '0': pop(); return;
      case '1': pop_to_mark(); return;
      case '2': push(top()); return;
      case 'N': push(make(Kind::none)); return;
      case 0x88:
      case 0x89: {
        PickleRef b = make(Kind::boolean);
        b->boolean = op == 0x88;
        push(b);
        return;
      }
      case 'K': push(make_integer(u8())); return;
      case 'M': push(make_integer(static_cast<int64_t>(unsigned_le(2)))); return;
      case 'J': push(make_integer(static_cast<int32_t>(static_cast<std::uint32_t>(unsigned_le(4))))); return;
      case 0x8a: push(long_integer(u8())); return;
      case 0x8b: push(long_integer(unsigned_le(4))); return;
      case 'G': {
        std::uint64_t bits = 0;
        for (std::uint8_t b : take(8)) bits = (bits << 8) | b;  // big-endian
        PickleRef f = make(Kind::floating);
        f->floating = std::bit_cast<double>(bits);
        push(f);
        return;
      }
      case 'X': push(make_string(Kind::string, text(unsigned_le(4)))); return;
      case 0x8c: push(make_string(Kind::string, text(u8()))); return;
      case 0x8d: push(make_string(Kind::string, text(unsigned_le(8)))); return;
      case 'T': push(make_string(Kind::string, text(unsigned_le(4)))); return;  // Python 2 str
      case 'U': push(make_string(Kind::string, text(u8()))); return;
      case 'B': push(make_string(Kind::bytes, text(unsigned_le(4)))); return;
      case 'C': push(make_string(Kind::bytes, text(u8()))); return;
      case 0x8e:
      case 0x96: push(make_string(Kind::bytes, text(unsigned_le(8)))); return;
      case ')': push(make(Kind::tuple)); return;
      case 't': push(tuple(pop_to_mark())); return;
      case 0x85:
      case 0x86:
      case 0x87: {
        std::vector<PickleRef> items(op - 0x84);
        for (std::size_t i = items.size(); i-- > 0;) items[i] = pop();
        push(tuple(std::move(items)));
        return;
      }
      case ']': push(make(Kind::list)); return;
      case 'l': {
        PickleRef list = make(Kind::list);
        list->items = pop_to_mark();
        push(list);
        return;
      }
      case 'a': {
        std::vector<PickleRef> one{pop()};
        append_items(*top(), one);
        return;
      }
      case 'e': {
        std::vector<PickleRef> items = pop_to_mark();
        append_items(*top(), items);
        return;
      }
      case '}': push(make(Kind::dict)); return;
      case 'd': {
        std::vector<PickleRef> flat = pop_to_mark();
        PickleRef dict = make(Kind::dict);
        set_items(*dict, flat);
        push(dict);
        return;
      }
      case 's': {
        std::vector<PickleRef> pair(2);
        pair[1] = pop();
        pair[0] = pop();
        set_items(*top(), pair);
        return;
      }
      case 'u': {
        std::vector<PickleRef> flat = pop_to_mark();
        set_items(*top(), flat);
        return;
      }
      case 0x8f: push(make(Kind::set)); return;
      case 0x90: {
        std::vector<PickleRef> items = pop_to_mark();
        append_items(*top(), items);
        return;
      }
      case 0x91: {
        PickleRef set = make(Kind::set);
        set->items = pop_to_mark();
        push(set);
        return;
      }
      case 'c': {
        std::string module = line();
        push(make_string(Kind::global, module + "." + line()));
        return;
      }
      case 0x93: {  // STACK_GLOBAL
        PickleRef name = pop();
        PickleRef module = pop();
        if (!name->is_string() || !module->is_string()) fail("STACK_GLOBAL needs two strings");
        push(make_string(Kind::global, module->text + "." + name->text));
        return;
      }
      case 'R': {
        PickleRef args = pop();
        PickleRef callable = pop();
        if (args->kind != Kind::tuple) fail("REDUCE arguments are not a tuple");
        push(call(callable, args->items));
        return;
      }
      case 0x81: {  // NEWOBJ: cls.__new__(cls, *args)
        PickleRef args = pop();
        PickleRef cls = pop();
        if (args->kind != Kind::tuple) fail("NEWOBJ arguments are not a tuple");
        push(call(cls, args->items));
        return;
      }
      case 0x92: {  // NEWOBJ_EX: keyword arguments are kept as a last argument
        PickleRef kwargs = pop();
        PickleRef args = pop();
        PickleRef cls = pop();
        if (args->kind != Kind::tuple) fail("NEWOBJ_EX arguments are not a tuple");
        std::vector<PickleRef> all = args->items;
        all.push_back(kwargs);
        push(call(cls, std::move(all)));
        return;
      }
      case 'o': {  // OBJ: mark, cls, args...
        std::vector<PickleRef> items = pop_to_mark();
        if (items.empty()) fail("OBJ without a class");
        PickleRef cls = items.front();
        items.erase(items.begin());
        push(call(cls, std::move(items)));
        return;
      }
      case 'b': {  // BUILD: state for the object below; dicts (OrderedDict attributes) ignore it
        PickleRef state = pop();
        PickleValue& target = *top();
        if (target.kind == Kind::object) target.state = std::move(state);
        return;
      }
      case 'Q': push(persistent(pop())); return;
      case 'q': memo_put(u8()); return;
      case 'r': memo_put(unsigned_le(4)); return;
      case 0x94: memo_put(memo_.size()); return;
      case 'h': memo_get(u8()); return;
      case 'j': memo_get(unsigned_le(4)); return;
      default:
        break;
    }
    fail("unsupported pickle opcode " + hex_byte(op), "protocol 2-5 opcodes as torch.save writes them");
  }

  std::span<const std::uint8_t> bytes_;
  const std::string& origin_;
  std::size_t pos_ = 0;
  std::size_t op_at_ = 0;
  std::vector<PickleRef> stack_;
  std::vector<std::size_t> marks_;
  std::unordered_map<std::uint64_t, PickleRef> memo_;
};

}  // namespace

PickleValue::~PickleValue() {
  std::vector<PickleRef> pending;
  auto release = [&pending](PickleValue& v) {
    for (auto& item : v.items) pending.push_back(std::move(item));
    v.items.clear();
    for (auto& [key, value] : v.entries) {
      pending.push_back(std::move(key));
      pending.push_back(std::move(value));
    }
    v.entries.clear();
    if (v.state) pending.push_back(std::move(v.state));
  };
  release(*this);
  while (!pending.empty()) {
    PickleRef next = std::move(pending.back());
    pending.pop_back();
    // The last owner empties the value before it dies, so its own destructor finds nothing to recurse into.
    if (next && next.use_count() == 1) release(*next);
  }
}

const PickleValue* PickleValue::find(std::string_view key) const {
  if (kind != Kind::dict && kind != Kind::object) return nullptr;
  for (const auto& [k, v] : entries) {
    if (k->is_string() && k->text == key) return v.get();
  }
  return nullptr;
}

const char* pickle_kind_name(PickleValue::Kind kind) {
  switch (kind) {
    case Kind::none: return "None";
    case Kind::boolean: return "bool";
    case Kind::integer: return "int";
    case Kind::big_integer: return "big int";
    case Kind::floating: return "float";
    case Kind::string: return "str";
    case Kind::bytes: return "bytes";
    case Kind::list: return "list";
    case Kind::tuple: return "tuple";
    case Kind::dict: return "dict";
    case Kind::set: return "set";
    case Kind::global: return "global";
    case Kind::object: return "object";
    case Kind::storage: return "storage";
    case Kind::tensor: return "tensor";
  }
  return "?";
}

PickleRef parse_torch_pickle(std::span<const std::uint8_t> bytes, const std::string& origin) {
  return Machine(bytes, origin).run();
}

}  // namespace genzi::body
