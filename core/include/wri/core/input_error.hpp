#pragma once
/// \file input_error.hpp
/// The one exception type for bad input files and values. what() reads
/// "FILE:LINE:COLUMN: message" for CSV and "FILE: at JSON.path: message" for JSON, so a person can
/// go straight to the fault.

#include <stdexcept>
#include <string>

namespace wri {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace wri
