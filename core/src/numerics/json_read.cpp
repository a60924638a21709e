#include "wri/core/numerics/json_read.hpp"

#include <cmath>

#include <fmt/core.h>

#include "wri/core/input_error.hpp"

namespace wri::numerics {
namespace {

std::string position_of(const std::string& text, std::size_t byte) {
  int line = 1, col = 1;
  for (std::size_t i = 0; i < text.size() && i + 1 < byte; ++i) {
    if (text[i] == '\n') {
      ++line;
      col = 1;
    } else {
      ++col;
    }
  }
  return fmt::format("{}:{}", line, col);
}

}  // namespace

std::string json_join(const std::string& where, const std::string& key) {
  if (where.empty()) return key;
  if (!key.empty() && key.front() == '[') return where + key;
  return where + "." + key;
}

nlohmann::json json_parse(const std::string& text, const std::string& path) {
  using json = nlohmann::json;
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    const auto p = what.find("parse error");
    throw InputError(fmt::format("{}:{}: not valid JSON: {}", path, position_of(text, e.byte),
                                 p == std::string::npos ? what : what.substr(p)));
  } catch (const json::exception& e) {  // e.g. out_of_range 406: "number overflow parsing '1e999'"
    std::string what = e.what();
    const auto close = what.rfind('\'');
    const auto open = close == std::string::npos || close == 0 ? std::string::npos : what.rfind('\'', close - 1);
    std::string where;
    if (open != std::string::npos) {
      const std::size_t at = text.find(what.substr(open + 1, close - open - 1));
      if (at != std::string::npos) where = ":" + position_of(text, at + 1);
    }
    const auto b = what.find("] ");
    throw InputError(fmt::format("{}{}: not a usable JSON number or value: {}", path, where,
                                 b == std::string::npos ? what : what.substr(b + 2)));
  }
}

void JsonReader::fail(const std::string& path, const std::string& msg) const {
  if (path.empty()) throw InputError(fmt::format("{}: {}", m_source, msg));
  throw InputError(fmt::format("{}: at {}: {}", m_source, path, msg));
}

double JsonReader::number(const nlohmann::json& v, const std::string& path, JsonSign sign) const {
  if (!v.is_number()) fail(path, fmt::format("expected a number, got {}", v.dump()));
  const double x = v.get<double>();
  if (!std::isfinite(x)) fail(path, "expected a finite number");
  if (sign == JsonSign::Positive && !(x > 0.0)) fail(path, fmt::format("must be > 0, got {}", x));
  if (sign == JsonSign::NonNegative && !(x >= 0.0)) fail(path, fmt::format("must be >= 0, got {}", x));
  return x;
}

double JsonReader::number_at(const nlohmann::json& obj, const std::string& where, const char* key, JsonSign sign,
                             bool required, double fallback) const {
  if (!obj.contains(key)) {
    if (required) fail(where, fmt::format("missing key '{}'", key));
    return fallback;
  }
  return number(obj.at(key), json_join(where, key), sign);
}

std::string JsonReader::text(const nlohmann::json& v, const std::string& path) const {
  if (!v.is_string()) fail(path, fmt::format("expected a string, got {}", v.dump()));
  return v.get<std::string>();
}

void JsonReader::only_keys(const nlohmann::json& obj, const std::string& where,
                           std::initializer_list<const char*> allowed) const {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = it.key() == "name" || it.key() == "description" || it.key() == "comment";
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(json_join(where, it.key()), fmt::format("unknown key '{}' (expected one of: {})", it.key(), list));
    }
  }
}

}  // namespace wri::numerics
