#include "genzi/core/error.h"

namespace genzi {

Error::Error(std::string message, ErrorContext context)
    : std::runtime_error(format(message, context)), message_(std::move(message)), context_(std::move(context)) {}

std::string Error::format(const std::string& message, const ErrorContext& context) {
  std::string out;
  if (!context.file.empty()) out += context.file + ": ";
  if (!context.field.empty()) out += "'" + context.field + "': ";
  out += message;
  if (!context.value.empty()) out += " (found " + context.value + ")";
  if (!context.expected.empty()) out += " (expected " + context.expected + ")";
  return out;
}

Error Error::with_file(const std::string& file) const {
  ErrorContext c = context_;
  if (c.file.empty()) c.file = file;
  return Error(message_, c);
}

Error Error::with_field(const std::string& field) const {
  ErrorContext c = context_;
  if (c.field.empty()) c.field = field;
  return Error(message_, c);
}

void require(bool condition, const std::string& message, ErrorContext context) {
  if (!condition) throw Error(message, std::move(context));
}

}  // namespace genzi
