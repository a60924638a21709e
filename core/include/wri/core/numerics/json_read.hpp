#pragma once
/// \file json_read.hpp
/// The one reader of wri's JSON inputs (system and model files, optimisation specs, batch cases):
/// parsing with line:column positions, and checked access to values that names the path of every
/// fault.
///
/// Messages (wri::InputError::what(), the contract the CLI tests check byte for byte):
///   SOURCE: at PATH: MESSAGE    a value at PATH (e.g. `isolator.elements[2].k`)
///   SOURCE: MESSAGE             the document itself (PATH empty)
///   SOURCE:LINE:COLUMN: not valid JSON: parse error ...                    (json_parse)
///   SOURCE[:LINE:COLUMN]: not a usable JSON number or value: ...           (e.g. 1e999)
/// SOURCE is what the reader was made with: a file name, or "FILE:LINE" for one line of a JSON
/// Lines file. Paths join with json_join: `a` + `b` = `a.b`, `a` + `[3]` = `a[3]`.
///
/// Numbers (JsonReader::number): "expected a number, got V" for a non-number V (as dumped),
/// "expected a finite number", and with a sign rule "must be > 0, got X" / "must be >= 0, got X".
///
/// Thread safety: a JsonReader holds only its source name; json_parse and json_join are pure.

#include <initializer_list>
#include <string>

#include <nlohmann/json.hpp>

namespace wri::numerics {

/// `where` + `.key`, or `where` + `[i]` when key starts with '['; key alone at the root.
std::string json_join(const std::string& where, const std::string& key);

/// Parses text; throws wri::InputError naming source, line and column on bad JSON or on a number
/// out of double's range.
nlohmann::json json_parse(const std::string& text, const std::string& source);

enum class JsonSign { Any, Positive, NonNegative };

class JsonReader {
 public:
  explicit JsonReader(std::string source) : m_source(std::move(source)) {}
  const std::string& source() const noexcept { return m_source; }

  /// Throws wri::InputError("SOURCE: at PATH: MESSAGE"), or "SOURCE: MESSAGE" when path is empty.
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const;

  /// v as a finite double obeying `sign` (messages above).
  double number(const nlohmann::json& v, const std::string& path, JsonSign sign = JsonSign::Any) const;

  /// obj[key] as number(); a missing key fails at `where` with "missing key 'KEY'" when required,
  /// else gives fallback.
  double number_at(const nlohmann::json& obj, const std::string& where, const char* key, JsonSign sign,
                   bool required = true, double fallback = 0.0) const;

  /// v as a string: "expected a string, got V" otherwise.
  std::string text(const nlohmann::json& v, const std::string& path) const;

  /// Fails at the first key of obj that is not in `allowed` (nor name, description, comment):
  /// "unknown key 'K' (expected one of: A, B, ...)".
  void only_keys(const nlohmann::json& obj, const std::string& where, std::initializer_list<const char*> allowed) const;

 private:
  std::string m_source;
};

}  // namespace wri::numerics
