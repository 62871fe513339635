#pragma once
// genzi::Error: the one exception type. It carries where the bad input came from (file, field),
// what was found and what was expected, so the CLI can print one clear line and exit.
#include <stdexcept>
#include <string>

namespace genzi {

struct ErrorContext {
  // Default member initialisers let callers name only the fields they know ({.file = f}) without
  // GCC's -Wmissing-field-initializers firing on designated initialisers.
  std::string file{};      // path of the offending input, if any
  std::string field{};     // key, array name, flag or record inside it
  std::string value{};     // what was found
  std::string expected{};  // what was expected instead
};

class Error : public std::runtime_error {
 public:
  explicit Error(std::string message, ErrorContext context = {});

  const ErrorContext& context() const { return context_; }
  const std::string& message() const { return message_; }

  // A copy with more context filled in where it is still empty (callers higher up know the file).
  Error with_file(const std::string& file) const;
  Error with_field(const std::string& field) const;

 private:
  static std::string format(const std::string& message, const ErrorContext& context);
  std::string message_;
  ErrorContext context_;
};

// Throws genzi::Error unless `condition` holds.
void require(bool condition, const std::string& message, ErrorContext context = {});

}  // namespace genzi
