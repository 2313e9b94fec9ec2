#include "host/app/robot_config.hpp"

#include "host/app/camera_file.hpp"
#include "host/core/did_you_mean.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <concepts>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <span>
#include <sstream>
#include <type_traits>

// Generated at configure time from host/app/robots/demo.yaml (see host/app/CMakeLists.txt).
#include "host/app/demo_robot_yaml.hpp"

namespace ge::app {
namespace {

// The schema is written once, as visit functions (at the end of the anonymous namespace):
// each names the keys of one YAML mapping with a rule, whether it is required, and a line of
// documentation. Three visitors walk it: KeyLister (the allowed keys of a mapping, for the
// unknown-key check), Loader (reads and validates) and Describer (describe_schema()). So the
// loader, its error messages and the documentation cannot disagree. Defaults are the member
// initialisers in robot_config.hpp.

// --- Rules --------------------------------------------------------------------------------

enum class Presence : std::uint8_t {
  kRequired,
  kOptional,  // default: the struct's member initialiser
  kDerived,   // default computed from other keys after loading (the doc line says how)
};

// A whole number in [min, max], optionally even or a power of two.
struct Whole {
  enum Extra : std::uint8_t { kAny, kEven, kPowerOfTwo };
  std::int64_t min;
  std::int64_t max;
  Extra extra = kAny;
  std::string_view note = {};  // meaning of special values, e.g. "-1: no pinning"
};

// A finite number in [min, max], or (min, max] when min_open.
struct Real {
  double min;
  double max;
  bool min_open = false;
};

// One name from a fixed list (driver names, enum values in enum order).
struct OneOf {
  std::span<const std::string_view> names;
};

struct Identifier {};  // a name usable in logs and file names
struct Text {};        // any text
struct Flag {};        // true or false

// A list of exactly N numbers, each within `each` (the distortion coefficients).
struct RealList {
  std::size_t count;
  Real each;
  std::string_view labels;  // "[k1, k2, p1, p2, k3]"
};

constexpr std::size_t kMaxIdentifierLength = 64;

template <class T>
concept Enumeration = std::is_enum_v<T>;

std::string format_number(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.10g", value);
  return buffer;
}

std::string describe(const Whole& rule) {
  std::string text;
  switch (rule.extra) {
    case Whole::kAny: text = "a whole number"; break;
    case Whole::kEven: text = "an even number"; break;
    case Whole::kPowerOfTwo: text = "a power of two"; break;
  }
  text += " from " + std::to_string(rule.min) + " to " + std::to_string(rule.max);
  if (!rule.note.empty()) text += " (" + std::string(rule.note) + ")";
  return text;
}

std::string describe(const Real& rule) {
  if (rule.min_open) {
    return "a number greater than " + format_number(rule.min) + " and at most " +
           format_number(rule.max);
  }
  return "a number from " + format_number(rule.min) + " to " + format_number(rule.max);
}

std::string join(std::span<const std::string_view> names) {
  std::string text;
  for (std::string_view name : names) {
    if (!text.empty()) text += ", ";
    text += name;
  }
  return text;
}

std::string describe(const OneOf& rule) {
  return "one of: " + join(rule.names);
}

std::string describe(Identifier) {
  return "a name of 1 to " + std::to_string(kMaxIdentifierLength) + " letters, digits, '_' or '-'";
}

std::string describe(Text) {
  return "text";
}
std::string describe(Flag) {
  return "true or false";
}

std::string describe(const RealList& rule) {
  return "a list of " + std::to_string(rule.count) + " numbers " + std::string(rule.labels) +
         ", each " + describe(rule.each);
}

bool allows(const Whole& rule, std::int64_t value) {
  if (value < rule.min || value > rule.max) return false;
  switch (rule.extra) {
    case Whole::kAny: return true;
    case Whole::kEven: return value % 2 == 0;
    case Whole::kPowerOfTwo: return value > 0 && (value & (value - 1)) == 0;
  }
  return false;
}

bool allows(const Real& rule, double value) {
  if (!std::isfinite(value)) return false;
  if (rule.min_open ? value <= rule.min : value < rule.min) return false;
  return value <= rule.max;
}

bool is_identifier(std::string_view text) {
  if (text.empty() || text.size() > kMaxIdentifierLength) return false;
  return std::all_of(text.begin(), text.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_' || c == '-';
  });
}

using core::did_you_mean;

// --- Errors and where they are ----------------------------------------------------------

// Per-load state: the source name for messages, and where each key given in the file was
// (for cross-field messages, which are raised after the tree walk).
class Context {
 public:
  explicit Context(std::string_view source) : source_(source) {}

  [[noreturn]] void fail(const YAML::Mark& mark, std::string_view message) const {
    std::string text = source_;
    if (!mark.is_null()) {
      text += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
    }
    text += ": ";
    text += message;
    throw ConfigError(text);
  }

  // Fails at the place `path` was given in the file (no line when it took its default).
  [[noreturn]] void fail_at(const std::string& path, std::string_view message) const {
    const auto it = marks_.find(path);
    fail(it == marks_.end() ? YAML::Mark::null_mark() : it->second, message);
  }

  void record(const std::string& path, const YAML::Mark& mark) { marks_[path] = mark; }
  [[nodiscard]] bool given(const std::string& path) const { return marks_.contains(path); }

 private:
  std::string source_;
  std::map<std::string, YAML::Mark, std::less<>> marks_;
};

std::string kind_of(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Sequence: return "a list";
    case YAML::NodeType::Map: return "a mapping";
    case YAML::NodeType::Scalar: return "the value '" + node.Scalar() + "'";
    default: return "nothing";
  }
}

// --- Visitor 1: the keys a mapping allows ----------------------------------------------------

class KeyLister {
 public:
  template <class T, class Rule>
  void field(std::string_view key, T&, const Rule&, Presence, std::string_view) {
    keys.push_back(key);
  }
  template <class S, class Visit>
  void section(std::string_view key, S&, Visit, std::string_view) {
    keys.push_back(key);
  }
  template <class S, class Visit>
  void optional_section(std::string_view key, std::optional<S>&, Visit, std::string_view) {
    keys.push_back(key);
  }
  template <class S, class Visit>
  void list(std::string_view key, std::vector<S>&, std::size_t, Visit, std::string_view) {
    keys.push_back(key);
  }

  std::vector<std::string_view> keys;
};

template <class S, class Visit>
std::vector<std::string_view> keys_of(Visit visit, S& object) {
  KeyLister lister;
  visit(lister, object);  // KeyLister never writes to the object
  return lister.keys;
}

// --- Visitor 2: load and validate ------------------------------------------------------------

// Reads one YAML mapping (a section, a list element, or the whole file). On construction it
// rejects a non-mapping, duplicate keys and unknown keys, so a misspelt key is reported
// before the "missing key" it causes.
class Loader {
 public:
  // node: the mapping, or a null node when the section is absent (every key then takes its
  // default, and required keys are reported missing). where: the section's key in the file.
  Loader(Context& ctx, const YAML::Node& node, std::string path, const YAML::Mark& where,
         std::vector<std::string_view> allowed)
      : ctx_(ctx), path_(std::move(path)), where_(where), allowed_(std::move(allowed)) {
    if (!node.IsDefined() || node.IsNull()) return;
    if (!node.IsMap()) {
      if (path_.empty()) {
        ctx_.fail(node.Mark(), "a robot file is a mapping of sections (" + join(allowed_) +
                                   "), but this one holds " + kind_of(node));
      }
      ctx_.fail(where_, path_ + ": expected a mapping of keys (" + join(allowed_) + "), found " +
                            kind_of(node));
    }
    for (auto it = node.begin(); it != node.end(); ++it) add_entry(it->first, it->second);
  }

  // Whole numbers.
  template <std::integral Int>
  void field(std::string_view key, Int& out, const Whole& rule, Presence presence,
             std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    const std::string path = join_path(key);
    const std::string& text = plain_scalar(*entry, path, describe(rule));
    std::int64_t value = 0;
    const std::string_view digits = without_plus(text);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec == std::errc::result_out_of_range) reject(*entry, path, text, describe(rule));
    if (ec != std::errc() || end != digits.data() + digits.size()) {
      const char* what = looks_numeric(text) ? "is not a whole number" : "is not a number";
      ctx_.fail(entry->value.Mark(), path + ": " + quoted_unless_number(text) + " " + what +
                                         "; must be " + describe(rule));
    }
    if (!allows(rule, value)) reject(*entry, path, text, describe(rule));
    out = static_cast<Int>(value);
  }

  void field(std::string_view key, double& out, const Real& rule, Presence presence,
             std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    const std::string path = join_path(key);
    out = read_real(entry->value, path, plain_scalar(*entry, path, describe(rule)), rule);
  }

  void field(std::string_view key, bool& out, Flag rule, Presence presence, std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    const std::string path = join_path(key);
    const std::string& text = plain_scalar(*entry, path, describe(rule));
    // YAML 1.2 core schema booleans only: "yes", "on" and friends (YAML 1.1) read as text in
    // most other tools, so a file that relies on them would mean different things elsewhere.
    if (text == "true" || text == "True" || text == "TRUE") {
      out = true;
    } else if (text == "false" || text == "False" || text == "FALSE") {
      out = false;
    } else {
      reject(*entry, path, text, describe(rule));
    }
  }

  void field(std::string_view key, std::string& out, const OneOf& rule, Presence presence,
             std::string_view) {
    out = std::string(rule.names[choose(key, rule, presence, out)]);
  }

  // Enums: rule.names lists the enumerators' names in enumerator order (0, 1, ...).
  template <Enumeration Enum>
  void field(std::string_view key, Enum& out, const OneOf& rule, Presence presence,
             std::string_view) {
    const std::string current(rule.names[static_cast<std::size_t>(out)]);
    out = static_cast<Enum>(choose(key, rule, presence, current));
  }

  void field(std::string_view key, std::string& out, Identifier rule, Presence presence,
             std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    const std::string path = join_path(key);
    const std::string& text = any_scalar(*entry, path, describe(rule));
    if (!is_identifier(text)) reject(*entry, path, text, describe(rule));
    out = text;
  }

  void field(std::string_view key, std::string& out, Text rule, Presence presence,
             std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    out = any_scalar(*entry, join_path(key), describe(rule));
  }

  template <std::size_t N>
  void field(std::string_view key, std::array<double, N>& out, const RealList& rule,
             Presence presence, std::string_view) {
    const Entry* entry = find(key, presence, describe(rule));
    if (entry == nullptr) return;
    const std::string path = join_path(key);
    const YAML::Node& list = entry->value;
    if (!list.IsSequence() || list.size() != N) {
      const std::string found = list.IsSequence()
                                    ? "a list of " + std::to_string(list.size()) + " values"
                                    : kind_of(list);
      ctx_.fail(mark_of(*entry), path + ": expected " + describe(rule) + ", found " + found);
    }
    for (std::size_t i = 0; i < N; ++i) {
      const std::string element_path = path + "[" + std::to_string(i) + "]";
      const YAML::Node& element = list[i];
      if (!element.IsScalar() || element.Tag() != "?") {
        ctx_.fail(element.Mark(), element_path + ": expected " + describe(rule.each) + ", found " +
                                      kind_of(element));
      }
      out[i] = read_real(element, element_path, element.Scalar(), rule.each);
    }
  }

  template <class S, class Visit>
  void section(std::string_view key, S& object, Visit visit, std::string_view) {
    const Entry* entry = find(key, Presence::kOptional, {});
    Loader inner = open(entry, key, keys_of(visit, object));
    visit(inner, object);
  }

  // Present: every required key inside must be given. Absent: the optional stays empty.
  template <class S, class Visit>
  void optional_section(std::string_view key, std::optional<S>& object, Visit visit,
                        std::string_view) {
    const Entry* entry = find(key, Presence::kOptional, {});
    if (entry == nullptr) {
      object.reset();
      return;
    }
    S value{};
    Loader inner = open(entry, key, keys_of(visit, value));
    visit(inner, value);
    object = std::move(value);
  }

  template <class S, class Visit>
  void list(std::string_view key, std::vector<S>& items, std::size_t max_items, Visit visit,
            std::string_view) {
    const Entry* entry = find(key, Presence::kOptional, {});
    if (entry == nullptr || entry->value.IsNull()) return;
    const std::string path = join_path(key);
    S prototype{};
    const std::vector<std::string_view> allowed = keys_of(visit, prototype);
    if (!entry->value.IsSequence()) {
      ctx_.fail(mark_of(*entry), path + ": expected a list (each item a mapping of " +
                                     join(allowed) + "), found " + kind_of(entry->value));
    }
    if (entry->value.size() > max_items) {
      ctx_.fail(mark_of(*entry), path + ": " + std::to_string(entry->value.size()) +
                                     " items is not allowed: at most " + std::to_string(max_items));
    }
    items.clear();
    for (std::size_t i = 0; i < entry->value.size(); ++i) {
      const YAML::Node element = entry->value[i];
      const std::string element_path = path + "[" + std::to_string(i) + "]";
      ctx_.record(element_path, element.Mark());
      S item{};
      Loader inner(ctx_, element, element_path, element.Mark(), allowed);
      visit(inner, item);
      items.push_back(std::move(item));
    }
  }

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value;
  };

  void add_entry(const YAML::Node& key_node, const YAML::Node& value) {
    if (!key_node.IsScalar()) {
      ctx_.fail(key_node.Mark(), "a key must be a plain name, found " + kind_of(key_node) +
                                     where_text() + " (allowed: " + join(allowed_) + ")");
    }
    const std::string& key = key_node.Scalar();
    for (const Entry& earlier : entries_) {
      if (earlier.key == key) {
        ctx_.fail(key_node.Mark(), "key '" + join_path(key) + "' appears twice (first on line " +
                                       std::to_string(earlier.key_node.Mark().line + 1) +
                                       "); keep one");
      }
    }
    if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end()) {
      ctx_.fail(key_node.Mark(), "unknown key '" + key + "'" + where_text() + " (allowed: " +
                                     join(allowed_) + ")" + did_you_mean(key, allowed_));
    }
    entries_.push_back({key, key_node, value});
  }

  std::string where_text() const {
    return path_.empty() ? std::string(" at top level") : " in '" + path_ + "'";
  }

  std::string join_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }

  // The entry for key, or nullptr when absent (failing if it is required). Records where a
  // present key is, for cross-field messages.
  const Entry* find(std::string_view key, Presence presence, const std::string& allowed) {
    for (const Entry& entry : entries_) {
      if (entry.key == key) {
        ctx_.record(join_path(key), mark_of(entry));
        return &entry;
      }
    }
    if (presence == Presence::kRequired) {
      ctx_.fail(where_, "missing key '" + join_path(key) + "' (" + allowed + ")");
    }
    return nullptr;
  }

  // An empty value ("width:") has no position of its own; point at its key instead.
  static YAML::Mark mark_of(const Entry& entry) {
    return entry.value.IsNull() ? entry.key_node.Mark() : entry.value.Mark();
  }

  Loader open(const Entry* entry, std::string_view key, std::vector<std::string_view> allowed) {
    const YAML::Mark where = entry == nullptr ? YAML::Mark::null_mark() : entry->key_node.Mark();
    return Loader(ctx_, entry == nullptr ? YAML::Node() : entry->value, join_path(key), where,
                  std::move(allowed));
  }

  // The text of a scalar value of any style (for names and text).
  const std::string& any_scalar(const Entry& entry, const std::string& path,
                                const std::string& allowed) const {
    if (entry.value.IsNull()) {
      ctx_.fail(mark_of(entry), path + " has no value; must be " + allowed);
    }
    if (!entry.value.IsScalar()) {
      ctx_.fail(mark_of(entry), path + ": expected " + allowed + ", found " + kind_of(entry.value));
    }
    return entry.value.Scalar();
  }

  // The text of an unquoted, untagged scalar (numbers and booleans: "640" in quotes is text).
  const std::string& plain_scalar(const Entry& entry, const std::string& path,
                                  const std::string& allowed) const {
    const std::string& text = any_scalar(entry, path, allowed);
    if (entry.value.Tag() == "!") {
      const std::string why = "\" is quoted, which makes it text; remove the quotes (must be ";
      ctx_.fail(mark_of(entry), path + ": \"" + text + why + allowed + ")");
    }
    if (entry.value.Tag() != "?") {
      ctx_.fail(mark_of(entry), path + ": '" + text + "' carries the YAML tag '" +
                                    entry.value.Tag() + "'; write a plain value (" + allowed + ")");
    }
    return text;
  }

  static std::string_view without_plus(std::string_view text) {
    return text.size() > 1 && text.front() == '+' ? text.substr(1) : text;
  }

  static bool parse_real(std::string_view text, double& out) {
    const std::string_view digits = without_plus(text);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), out);
    return ec == std::errc() && end == digits.data() + digits.size() && std::isfinite(out);
  }

  static bool looks_numeric(std::string_view text) {
    double ignored = 0;
    return parse_real(text, ignored);
  }

  // Numbers are echoed as written; anything else in quotes, so "'fast' is not a number".
  static std::string quoted_unless_number(const std::string& text) {
    return looks_numeric(text) ? text : "'" + text + "'";
  }

  double read_real(const YAML::Node& node, const std::string& path, const std::string& text,
                   const Real& rule) const {
    double value = 0;
    const std::string_view digits = without_plus(text);
    const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
    if (ec != std::errc::result_out_of_range &&
        (ec != std::errc() || end != digits.data() + digits.size())) {
      ctx_.fail(node.Mark(), path + ": '" + text + "' is not a number; must be " + describe(rule));
    }
    if (ec == std::errc::result_out_of_range || !allows(rule, value)) {
      ctx_.fail(node.Mark(), path + ": " + text + " is not allowed: must be " + describe(rule));
    }
    return value;
  }

  [[noreturn]] void reject(const Entry& entry, const std::string& path, const std::string& text,
                           const std::string& allowed) const {
    ctx_.fail(mark_of(entry),
              path + ": " + quoted_unless_number(text) + " is not allowed: must be " + allowed);
  }

  // Index of the chosen name in rule.names; `current` (the default) when absent.
  std::size_t choose(std::string_view key, const OneOf& rule, Presence presence,
                     std::string_view current) {
    const Entry* entry = find(key, presence, describe(rule));
    const std::string text = entry == nullptr ? std::string(current)
                                              : any_scalar(*entry, join_path(key), describe(rule));
    const auto it = std::find(rule.names.begin(), rule.names.end(), text);
    if (it == rule.names.end()) {
      ctx_.fail(entry == nullptr ? where_ : mark_of(*entry),
                join_path(key) + ": '" + text + "' is not allowed: must be " + describe(rule) +
                    did_you_mean(text, rule.names));
    }
    return static_cast<std::size_t>(it - rule.names.begin());
  }

  Context& ctx_;
  std::string path_;
  YAML::Mark where_;
  std::vector<std::string_view> allowed_;
  std::vector<Entry> entries_;
};

// --- Visitor 3: the schema as text -----------------------------------------------------------

constexpr std::size_t kDescribeWidth = 96;

void append_wrapped(std::string& out, std::string_view text, std::string_view indent) {
  std::size_t column = 0;
  std::istringstream words{std::string(text)};
  std::string word;
  while (words >> word) {
    if (column > 0 && column + 1 + word.size() > kDescribeWidth) {
      out += "\n";
      column = 0;
    }
    if (column == 0) {
      out += indent;
      column = indent.size();
    } else {
      out += " ";
      ++column;
    }
    out += word;
    column += word.size();
  }
  out += "\n";
}

class Describer {
 public:
  Describer(std::string& out, std::string path) : out_(out), path_(std::move(path)) {}

  template <std::integral Int>
  void field(std::string_view key, Int& value, const Whole& rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, std::to_string(value), doc);
  }
  void field(std::string_view key, double& value, const Real& rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, format_number(value), doc);
  }
  void field(std::string_view key, bool& value, Flag rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, value ? "true" : "false", doc);
  }
  void field(std::string_view key, std::string& value, const OneOf& rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, value, doc);
  }
  template <Enumeration Enum>
  void field(std::string_view key, Enum& value, const OneOf& rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, std::string(rule.names[static_cast<std::size_t>(value)]),
         doc);
  }
  void field(std::string_view key, std::string& value, Identifier rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, "'" + value + "'", doc);
  }
  void field(std::string_view key, std::string& value, Text rule, Presence presence,
             std::string_view doc) {
    line(key, describe(rule), presence, "'" + value + "'", doc);
  }
  template <std::size_t N>
  void field(std::string_view key, std::array<double, N>& value, const RealList& rule,
             Presence presence, std::string_view doc) {
    std::string text = "[";
    for (std::size_t i = 0; i < N; ++i) text += (i ? ", " : "") + format_number(value[i]);
    line(key, describe(rule), presence, text + "]", doc);
  }

  template <class S, class Visit>
  void section(std::string_view key, S& object, Visit visit, std::string_view doc) {
    heading(key, "", doc);
    Describer inner(out_, join_path(key));
    visit(inner, object);
  }
  template <class S, class Visit>
  void optional_section(std::string_view key, std::optional<S>&, Visit visit,
                        std::string_view doc) {
    heading(key, " (optional section; when present, its required keys must be given)", doc);
    S value{};
    Describer inner(out_, join_path(key));
    visit(inner, value);
  }
  template <class S, class Visit>
  void list(std::string_view key, std::vector<S>&, std::size_t max_items, Visit visit,
            std::string_view doc) {
    heading(key, " (a list of up to " + std::to_string(max_items) + " mappings; default empty)",
            doc);
    S value{};
    Describer inner(out_, join_path(key) + "[]");
    visit(inner, value);
  }

 private:
  std::string join_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
  }
  void heading(std::string_view key, std::string_view kind, std::string_view doc) {
    out_ += "\n" + join_path(key) + ":" + std::string(kind) + "\n";
    append_wrapped(out_, doc, "    ");
  }
  void line(std::string_view key, const std::string& allowed, Presence presence,
            const std::string& default_text, std::string_view doc) {
    std::string head = "  " + join_path(key);
    switch (presence) {
      case Presence::kRequired: head += "  (required)"; break;
      case Presence::kOptional: head += "  (default " + default_text + ")"; break;
      case Presence::kDerived: head += "  (optional)"; break;
    }
    out_ += head + "\n";
    append_wrapped(out_, allowed + ". " + std::string(doc), "      ");
  }

  std::string& out_;
  std::string path_;
};

// --- The schema ------------------------------------------------------------------------------
// Ranges are wide enough for any small robot and narrow enough to catch unit mistakes
// (metres where millimetres are meant, radians where degrees are meant).

constexpr std::string_view kBaseKindNames[] = {"tracked", "differential"};  // BaseKind order
static_assert(static_cast<std::size_t>(BaseKind::kDifferential) == 1);

constexpr Real kPositionMm{-5000.0, 5000.0};
constexpr Real kYawDeg{-180.0, 180.0};

constexpr auto visit_identity = [](auto& v, RobotConfig& c) {
  v.field("name", c.name, Identifier{}, Presence::kRequired,
          "Names the robot in logs, telemetry and recordings.");
  v.field("description", c.description, Text{}, Presence::kOptional, "Free text for humans.");
};

constexpr auto visit_base = [](auto& v, BaseConfig& b) {
  v.field("kind", b.kind, OneOf{kBaseKindNames}, Presence::kOptional,
          "tracked: skid-steer tracks; differential: two driven wheels and casters.");
  v.field("track_width_mm", b.track_width_mm, Whole{50, 3000}, Presence::kOptional,
          "Distance between the left and right track (or wheel) centre lines. At most "
          "width_mm.");
  v.field("length_mm", b.length_mm, Whole{50, 5000}, Presence::kOptional,
          "Overall length of the footprint.");
  v.field("width_mm", b.width_mm, Whole{50, 5000}, Presence::kOptional,
          "Overall width of the footprint.");
};

constexpr auto visit_intrinsics = [](auto& v, CameraIntrinsics& k) {
  v.field("fx", k.fx, Real{0.0, 100000.0, true}, Presence::kRequired,
          "Focal length along x, pixels, at the capture resolution.");
  v.field("fy", k.fy, Real{0.0, 100000.0, true}, Presence::kRequired,
          "Focal length along y, pixels.");
  v.field("cx", k.cx, Real{0.0, 4096.0}, Presence::kRequired,
          "Principal point x, pixels from the left edge; at most camera.width.");
  v.field("cy", k.cy, Real{0.0, 4096.0}, Presence::kRequired,
          "Principal point y, pixels from the top edge; at most camera.height.");
  v.field("distortion", k.distortion, RealList{5, Real{-1000.0, 1000.0}, "[k1, k2, p1, p2, k3]"},
          Presence::kOptional, "plumb_bob distortion coefficients in OpenCV order.");
};

constexpr auto visit_mount = [](auto& v, CameraMount& m) {
  v.field("height_mm", m.height_mm, Real{0.0, 5000.0, true}, Presence::kOptional,
          "Height of the lens above the floor.");
  v.field("pitch_deg", m.pitch_deg, Real{-90.0, 90.0}, Presence::kOptional,
          "Angle of the optical axis below the horizon; down is positive, 90 looks straight "
          "down.");
  v.field("x_mm", m.x_mm, kPositionMm, Presence::kOptional,
          "Lens position ahead of the base centre.");
  v.field("y_mm", m.y_mm, kPositionMm, Presence::kOptional,
          "Lens position left of the base centre.");
  v.field("yaw_deg", m.yaw_deg, kYawDeg, Presence::kOptional,
          "Direction the camera faces, left of straight ahead.");
};

constexpr auto visit_exposure = [](auto& v, CameraExposure& e) {
  v.field("auto_exposure", e.auto_exposure, Flag{}, Presence::kOptional,
          "Let the camera choose the shutter. Off by default: changing exposure changes the "
          "floor's colour between frames.");
  v.field("exposure_100us", e.exposure_100us, Whole{1, 10000}, Presence::kOptional,
          "Fixed shutter time in units of 100 us (V4L2 exposure_absolute), used when "
          "auto_exposure is false.");
  v.field("auto_white_balance", e.auto_white_balance, Flag{}, Presence::kOptional,
          "Let the camera choose the white balance. Off by default, for the same reason.");
  v.field("white_balance_k", e.white_balance_k, Whole{2000, 10000}, Presence::kOptional,
          "Fixed colour temperature in kelvin, used when auto_white_balance is false.");
  v.field("gain", e.gain, Whole{-1, 65535, Whole::kAny, "-1: leave the device's gain alone"},
          Presence::kOptional, "Sensor gain in the device's own unit.");
};

constexpr auto visit_camera = [](auto& v, CameraConfig& c) {
  v.field("driver", c.driver, OneOf{kCameraDrivers}, Presence::kRequired,
          "Which camera implementation the program builds.");
  v.field("device", c.device, Text{}, Presence::kOptional,
          "Device the driver opens (a /dev/video node for device drivers); the mock "
          "ignores it.");
  v.field("width", c.width, Whole{16, 4096, Whole::kEven}, Presence::kRequired,
          "Capture width in pixels (even: YUYV packs two pixels in four bytes).");
  v.field("height", c.height, Whole{16, 4096}, Presence::kRequired, "Capture height in pixels.");
  v.field("fps", c.fps, Whole{1, 240}, Presence::kOptional, "Frame rate asked of the camera.");
  v.field("calibration", c.calibration, Text{}, Presence::kOptional,
          "A camera file (ROS camera_info YAML, as `groundeye calibrate intrinsics` or ROS "
          "camera_calibration writes it), relative to the robot file's folder; it gives "
          "camera.intrinsics. Its image size must be camera.width x camera.height. Give "
          "either this or intrinsics.");
  v.optional_section("intrinsics", c.intrinsics, visit_intrinsics,
                     "Calibration at the capture resolution. Absent: the image is used "
                     "uncorrected and the projection assumes an ideal pinhole.");
  v.section("mount", c.mount, visit_mount, "Where the camera sits on the robot.");
  v.section("exposure", c.exposure, visit_exposure,
            "Exposure and white balance, fixed by default (Gittoes & Green I.A).");
};

constexpr auto visit_ranger = [](auto& v, RangerConfig& r) {
  v.field("name", r.name, Identifier{}, Presence::kDerived,
          "Unique among the sensors. Default: ranger<index>, counting from 0.");
  v.field("x_mm", r.x_mm, kPositionMm, Presence::kOptional, "Position ahead of the base centre.");
  v.field("y_mm", r.y_mm, kPositionMm, Presence::kOptional, "Position left of the base centre.");
  v.field("yaw_deg", r.yaw_deg, kYawDeg, Presence::kOptional, "Beam axis, left of straight ahead.");
  v.field("beam_width_deg", r.beam_width_deg, Real{0.0, 180.0, true}, Presence::kOptional,
          "Full opening angle of the beam.");
  v.field("min_mm", r.min_mm, Whole{0, 10000}, Presence::kOptional,
          "Shortest range the sensor measures; less than max_mm.");
  v.field("max_mm", r.max_mm, Whole{1, 10000}, Presence::kOptional,
          "Longest range; no echo within it means free space up to it.");
  v.field("z_mm", r.z_mm, Real{0.0, 5000.0}, Presence::kOptional,
          "Height of the beam axis above the floor; 0: at camera.mount.height_mm (where the "
          "simulator mounts its rangers).");
  v.field("gpio_chip", r.gpio_chip, Text{}, Presence::kOptional,
          "hcsr04: the GPIO chip of the trigger and echo lines (name or /dev path).");
  v.field("trigger_line", r.trigger_line, Whole{-1, 1023, Whole::kAny, "-1: not wired"},
          Presence::kOptional, "hcsr04: line offset of the trigger pin on gpio_chip.");
  v.field("echo_line", r.echo_line, Whole{-1, 1023, Whole::kAny, "-1: not wired"},
          Presence::kOptional,
          "hcsr04: line offset of the echo pin (through a 5 V to 3.3 V divider).");
};

constexpr auto visit_rangers = [](auto& v, RangersConfig& r) {
  v.field("driver", r.driver, OneOf{kRangerDrivers}, Presence::kOptional,
          "Which range sensor implementation; none for a robot without rangers.");
  v.list("sensors", r.sensors, kMaxRangers, visit_ranger,
         "The rangers, in the order the driver reports them. Must be empty when driver is "
         "none and non-empty otherwise.");
};

constexpr auto visit_imu = [](auto& v, ImuConfig& i) {
  v.field("driver", i.driver, OneOf{kImuDrivers}, Presence::kOptional,
          "Which IMU implementation; none for a robot without an IMU.");
  v.field("serial_port", i.serial_port, Text{}, Presence::kOptional,
          "witmotion: the serial device (better a stable /dev/serial/by-id/ name).");
  v.field("baud", i.baud, Whole{1200, 4000000, Whole::kAny, "a standard rate"}, Presence::kOptional,
          "witmotion: the IMU's serial rate.");
};

constexpr auto visit_limits = [](auto& v, MotorLimits& l) {
  v.field("max_speed_mm_s", l.max_speed_mm_s, Whole{1, 5000}, Presence::kOptional,
          "Fastest track or wheel surface speed any command may ask for.");
  v.field("max_accel_mm_s2", l.max_accel_mm_s2, Whole{1, 50000}, Presence::kOptional,
          "Largest speed-up rate.");
  v.field("max_decel_mm_s2", l.max_decel_mm_s2, Whole{1, 50000}, Presence::kOptional,
          "Largest braking rate (an e-stop ignores it).");
};

constexpr auto visit_motors = [](auto& v, MotorsConfig& m) {
  v.field("driver", m.driver, OneOf{kMotorDrivers}, Presence::kRequired,
          "Which motor controller implementation the program builds.");
  v.section("limits", m.limits, visit_limits, "The motion envelope commands are clamped to.");
  v.field("wheel_radius_mm", m.wheel_radius_mm, Real{0.0, 1000.0, true}, Presence::kOptional,
          "odrive_can, zlac_modbus: drive wheel or track sprocket pitch radius.");
  v.field("gear_ratio", m.gear_ratio, Real{0.0, 1000.0, true}, Presence::kOptional,
          "odrive_can: motor turns per wheel turn.");
  v.field("can_interface", m.can_interface, Text{}, Presence::kOptional,
          "odrive_can: the SocketCAN interface (bring it up first: ip link set can0 up type "
          "can bitrate 250000).");
  v.field("left_node_id", m.left_node_id, Whole{0, 63}, Presence::kOptional,
          "odrive_can: CAN node id of the left side's axis.");
  v.field("right_node_id", m.right_node_id, Whole{0, 63}, Presence::kOptional,
          "odrive_can: CAN node id of the right side's axis; differs from left_node_id.");
  v.field("serial_port", m.serial_port, Text{}, Presence::kOptional,
          "zlac_modbus: the RS-485 adapter's serial device.");
  v.field("baud", m.baud, Whole{1200, 4000000, Whole::kAny, "a standard rate"}, Presence::kOptional,
          "zlac_modbus: the Modbus RTU rate.");
  v.field("slave_id", m.slave_id, Whole{1, 247}, Presence::kOptional,
          "zlac_modbus: the controller's Modbus address.");
};

constexpr auto visit_thread = [](auto& v, ThreadConfig& t) {
  v.field("cpu", t.cpu, Whole{-1, 1023, Whole::kAny, "-1: no pinning"}, Presence::kOptional,
          "Core to pin the thread to. The file may be checked on another machine, so the "
          "core is checked when the thread is pinned, at start-up.");
  v.field("priority", t.priority,
          Whole{0, 99, Whole::kAny, "0: normal scheduling; 1 to 99: SCHED_FIFO"},
          Presence::kOptional, "Real-time priority (needs CAP_SYS_NICE or an rtprio limit).");
};

constexpr auto visit_threads = [](auto& v, PipelineConfig& p) {
  v.section("capture", p.capture, visit_thread, "The capture thread.");
  v.section("process", p.process, visit_thread, "The thread running the per-frame stages.");
};

constexpr auto visit_pipeline = [](auto& v, PipelineConfig& p) {
  v.field("working_width", p.working_width, Whole{16, 4096, Whole::kEven}, Presence::kDerived,
          "Width the per-frame stages work at: camera.width divided by 1, 2 or 4 (the same "
          "factor as the height). Give both working keys or neither. Default: camera.width / "
          "2.");
  v.field("working_height", p.working_height, Whole{16, 4096}, Presence::kDerived,
          "Height the per-frame stages work at. Default: camera.height / 2.");
  v.field("frame_pool", p.frame_pool, Whole{4, 64}, Presence::kOptional,
          "Capture buffers allocated at start-up.");
  v.field("ring_capacity", p.ring_capacity, Whole{2, 1024, Whole::kPowerOfTwo}, Presence::kOptional,
          "Slots in each ring between pipeline stages.");
  v.section("threads", p, visit_threads, "CPU pinning and scheduling of the pipeline threads.");
};

constexpr auto visit_grid = [](auto& v, GridSettings& g) {
  v.field("size_mm", g.size_mm, Whole{500, 50000}, Presence::kOptional,
          "Side of the square, robot-centred occupancy grid. A whole number of cells.");
  v.field("cell_mm", g.cell_mm, Whole{10, 1000}, Presence::kOptional,
          "Side of one grid cell; must divide size_mm, at most 1024 cells per side.");
  v.field("occupied_probability", g.occupied_probability, Real{0.5, 0.999, true},
          Presence::kOptional,
          "The planner reads a cell as occupied above this probability (Gittoes & Green "
          "III.E: 0.9).");
  v.field("obstacle_fraction", g.obstacle_fraction, Real{0.0, 0.99, true}, Presence::kOptional,
          "A seen cell counts as an obstacle when more than this fraction of its pixels are "
          "not floor (Gittoes & Green III.E: 0.25).");
  v.field("trusted_range_mm", g.trusted_range_mm, Whole{100, 50000}, Presence::kOptional,
          "Cells farther from the camera than this stay unknown (the projection blurs with "
          "distance; Lin et al. report 3% error within 5 m).");
  v.field("occlusion_band_mm", g.occlusion_band_mm, Whole{0, 5000}, Presence::kOptional,
          "In each image column, pixels above an obstacle's base count as obstacle while their "
          "floor projection lies within this far beyond the base; what is above is unseen. "
          "Deeper obstacles than this are drawn only as deep as it.");
};

constexpr auto visit_joystick = [](auto& v, JoystickConfig& j) {
  v.field("driver", j.driver, OneOf{kJoystickDrivers}, Presence::kOptional,
          "Which joystick implementation; none drives without an operator stick.");
  v.field("device", j.device, Text{}, Presence::kOptional,
          "linux: the joystick device node (/dev/input/jsN).");
};

constexpr auto visit_navigation = [](auto& v, NavigationSettings& n) {
  v.field("goal_tolerance_mm", n.goal_tolerance_mm, Whole{10, 5000}, Presence::kOptional,
          "A goal this close to the robot counts as reached.");
  v.field("replan_hz", n.replan_hz, Whole{1, 100}, Presence::kOptional,
          "How often the planner replans, per second.");
  v.field("stale_perception_ms", n.stale_perception_ms, Whole{10, 10000}, Presence::kOptional,
          "Perception older than this stops the robot.");
  v.field("joystick_scale_mm", n.joystick_scale_mm, Whole{100, 20000}, Presence::kOptional,
          "HMMR eq. 8 scale s: a full stick deflection puts the goal this far from the robot.");
  v.field("inflation_margin_mm", n.inflation_margin_mm, Whole{0, 2000}, Presence::kOptional,
          "Clearance added around the base footprint when obstacles are inflated.");
  v.field("slip_left", n.slip_left, Real{-0.5, 0.9}, Presence::kOptional,
          "HMMR eq. 11: initial slip coefficient i_l of the left track (0: no slip); updated "
          "at run time from the IMU.");
  v.field("slip_right", n.slip_right, Real{-0.5, 0.9}, Presence::kOptional,
          "HMMR eq. 11: initial slip coefficient i_r of the right track.");
  v.field("latency_ms", n.latency_ms, Whole{1, 2000}, Presence::kOptional,
          "Pipeline latency budget from capture to motor command; the speed governor slows "
          "down so the robot can stop within what it saw that long ago.");
  v.section("joystick", n.joystick, visit_joystick, "The operator's control stick (HMMR eq. 8).");
};

constexpr auto visit_robot = [](auto& v, RobotConfig& c) {
  v.section("robot", c, visit_identity, "Who this robot is.");
  v.section("base", c.base, visit_base, "The chassis.");
  v.section("camera", c.camera, visit_camera, "The camera and where it is mounted.");
  v.section("rangers", c.rangers, visit_rangers, "Ultrasonic (or other) range sensors.");
  v.section("imu", c.imu, visit_imu, "The inertial measurement unit.");
  v.section("motors", c.motors, visit_motors, "The motor controller and motion limits.");
  v.section("pipeline", c.pipeline, visit_pipeline, "Sizes and threads of the frame pipeline.");
  v.section("grid", c.grid, visit_grid, "The robot-centred occupancy grid.");
  v.section("navigation", c.navigation, visit_navigation,
            "Goal following, replanning and the operator's joystick.");
};

// --- Cross-field checks ----------------------------------------------------------------------

std::string resolution(std::uint32_t width, std::uint32_t height) {
  return std::to_string(width) + " x " + std::to_string(height);
}

// The working resolutions the preprocess stage can make from this capture resolution.
std::string working_choices(std::uint32_t width, std::uint32_t height) {
  std::string text;
  for (std::uint32_t factor : {1u, 2u, 4u}) {
    const std::uint32_t w = width / factor;
    const std::uint32_t h = height / factor;
    if (width % factor != 0 || height % factor != 0 || w % 2 != 0 || w < 16 || h < 16) continue;
    if (!text.empty()) text += ", ";
    text += resolution(w, h);
  }
  return text;
}

// "350" when the file gave it, "350, the default" when it did not.
std::string value_note(const Context& ctx, const std::string& path, std::uint32_t value) {
  return std::to_string(value) + (ctx.given(path) ? "" : ", the default");
}

void check_working_resolution(const Context& ctx, RobotConfig& c) {
  const std::uint32_t width = c.camera.width;
  const std::uint32_t height = c.camera.height;
  const std::string choices = working_choices(width, height);
  const bool width_given = ctx.given("pipeline.working_width");
  const bool height_given = ctx.given("pipeline.working_height");
  if (width_given != height_given) {
    ctx.fail_at(width_given ? "pipeline.working_width" : "pipeline.working_height",
                std::string("pipeline.") + (width_given ? "working_width" : "working_height") +
                    " is set but pipeline." + (width_given ? "working_height" : "working_width") +
                    " is not: set both (the camera resolution divided by 1, 2 or 4: " + choices +
                    ") or neither (default: camera resolution / 2)");
  }
  if (!width_given) {
    c.pipeline.working_width = width / 2;
    c.pipeline.working_height = height / 2;
    std::string_view reason;
    if (c.pipeline.working_width % 2 != 0) {
      reason = "the working width must be even";
    } else if (height % 2 != 0) {
      reason = "camera.height is odd, so it does not halve exactly";
    } else if (c.pipeline.working_height < 16) {
      reason = "the working height must be at least 16";
    }
    if (!reason.empty()) {
      ctx.fail_at(
          "camera.width",
          "pipeline: the default working resolution, camera resolution / 2 = " +
              resolution(c.pipeline.working_width, c.pipeline.working_height) +
              ", is not allowed: " + std::string(reason) +
              "; set pipeline.working_width and pipeline.working_height to one of: " + choices);
    }
    return;
  }
  const std::uint32_t ww = c.pipeline.working_width;
  const std::uint32_t wh = c.pipeline.working_height;
  const auto factor_of = [](std::uint32_t full, std::uint32_t part) -> std::uint32_t {
    return full % part == 0 && (full / part == 1 || full / part == 2 || full / part == 4)
               ? full / part
               : 0;
  };
  const std::uint32_t fx = factor_of(width, ww);
  const std::uint32_t fy = factor_of(height, wh);
  if (fx != 0 && fx == fy) return;
  // Blame the axis that does not fit (the height when the width alone would be fine).
  const bool blame_height = fx != 0;
  ctx.fail_at(blame_height ? "pipeline.working_height" : "pipeline.working_width",
              std::string("pipeline.") + (blame_height ? "working_height: " : "working_width: ") +
                  std::to_string(blame_height ? wh : ww) +
                  " is not allowed: the working resolution (" + resolution(ww, wh) +
                  ") must be the camera resolution (" + resolution(width, height) +
                  ") divided by 1, 2 or 4, the same factor in both axes, because the "
                  "preprocess stage decimates by one integer factor; use one of: " +
                  choices);
}

// camera.calibration: loads the camera file into camera.intrinsics.
void load_calibration(const Context& ctx, std::string_view source, CameraConfig& camera) {
  if (camera.calibration.empty()) return;
  if (camera.intrinsics) {
    ctx.fail_at("camera.calibration",
                "camera.calibration: '" + camera.calibration +
                    "' and camera.intrinsics are both given; keep one (the camera file holds "
                    "the intrinsics)");
  }
  std::filesystem::path path(camera.calibration);
  if (path.is_relative() && source != kBuiltInSource) {
    path = std::filesystem::path(source).parent_path() / path;
  }
  camera.calibration = path.lexically_normal().string();
  CameraFile file;
  try {
    file = read_camera_file(camera.calibration);
  } catch (const ConfigError& e) {
    ctx.fail_at("camera.calibration", std::string("camera.calibration: ") + e.what());
  }
  if (const auto mismatch = resolution_mismatch(file, camera.calibration, camera.width,
                                                camera.height, "camera.width x camera.height")) {
    ctx.fail_at("camera.calibration", "camera.calibration: " + *mismatch);
  }
  camera.intrinsics = file.intrinsics;
}

void check_intrinsics(const Context& ctx, const CameraConfig& camera) {
  if (!camera.intrinsics) return;
  const auto check = [&](const char* key, double value, std::uint32_t limit, const char* axis) {
    if (value <= limit) return;
    ctx.fail_at(std::string("camera.intrinsics.") + key,
                std::string("camera.intrinsics.") + key + ": " + format_number(value) +
                    " is not allowed: the principal point must lie in the image, from 0 to " +
                    std::to_string(limit) + " (camera." + axis +
                    "); intrinsics are given at the capture resolution");
  };
  check("cx", camera.intrinsics->cx, camera.width, "width");
  check("cy", camera.intrinsics->cy, camera.height, "height");
}

void check_rangers(const Context& ctx, RangersConfig& rangers) {
  const bool has_driver = rangers.driver != "none";
  if (!has_driver && !rangers.sensors.empty()) {
    ctx.fail_at("rangers.sensors",
                "rangers.sensors: " + std::to_string(rangers.sensors.size()) +
                    " sensors are listed but rangers.driver is 'none'; set rangers.driver (" +
                    join(kRangerDrivers) + ") or remove the list");
  }
  if (has_driver && rangers.sensors.empty()) {
    ctx.fail_at("rangers.driver", "rangers.driver: '" + rangers.driver +
                                      "' needs at least one entry in rangers.sensors; list the "
                                      "sensors or set rangers.driver: none");
  }
  for (std::size_t i = 0; i < rangers.sensors.size(); ++i) {
    RangerConfig& sensor = rangers.sensors[i];
    const std::string path = "rangers.sensors[" + std::to_string(i) + "]";
    if (sensor.name.empty()) sensor.name = "ranger" + std::to_string(i);
    for (std::size_t j = 0; j < i; ++j) {
      if (rangers.sensors[j].name != sensor.name) continue;
      ctx.fail_at(ctx.given(path + ".name") ? path + ".name" : path,
                  path + ".name: '" + sensor.name + "' is not allowed: rangers.sensors[" +
                      std::to_string(j) + "] already has that name; give each sensor its own");
    }
    if (sensor.min_mm < sensor.max_mm) continue;
    if (ctx.given(path + ".min_mm")) {
      ctx.fail_at(path + ".min_mm", path + ".min_mm: " + std::to_string(sensor.min_mm) +
                                        " is not allowed: must be less than " + path + ".max_mm (" +
                                        value_note(ctx, path + ".max_mm", sensor.max_mm) + ")");
    }
    ctx.fail_at(path + ".max_mm", path + ".max_mm: " + std::to_string(sensor.max_mm) +
                                      " is not allowed: must be greater than " + path +
                                      ".min_mm (" +
                                      value_note(ctx, path + ".min_mm", sensor.min_mm) + ")");
  }
}

// The rates termios can set (hal/linux/termios_serial_port.cpp).
constexpr std::uint32_t kStandardBauds[] = {1200,   2400,    4800,    9600,   19200,
                                            38400,  57600,   115200,  230400, 460800,
                                            921600, 1000000, 2000000, 4000000};

void check_baud(const Context& ctx, const std::string& path, std::uint32_t baud) {
  if (std::find(std::begin(kStandardBauds), std::end(kStandardBauds), baud) !=
      std::end(kStandardBauds)) {
    return;
  }
  std::string rates;
  for (std::uint32_t b : kStandardBauds) rates += (rates.empty() ? "" : ", ") + std::to_string(b);
  ctx.fail_at(path, path + ": " + std::to_string(baud) +
                        " is not allowed: must be a standard serial rate (" + rates + ")");
}

void check_device_keys(const Context& ctx, const RobotConfig& c) {
  check_baud(ctx, "imu.baud", c.imu.baud);
  check_baud(ctx, "motors.baud", c.motors.baud);
  if (c.motors.driver == "odrive_can" && c.motors.left_node_id == c.motors.right_node_id) {
    ctx.fail_at(ctx.given("motors.right_node_id") ? "motors.right_node_id" : "motors.left_node_id",
                "motors.right_node_id: " + std::to_string(c.motors.right_node_id) +
                    " is not allowed: it equals motors.left_node_id; each ODrive axis needs its "
                    "own CAN node id");
  }
  if (c.rangers.driver != "hcsr04") return;
  for (std::size_t i = 0; i < c.rangers.sensors.size(); ++i) {
    const RangerConfig& r = c.rangers.sensors[i];
    const std::string path = "rangers.sensors[" + std::to_string(i) + "]";
    for (const auto& [key, line] :
         {std::pair{"trigger_line", r.trigger_line}, std::pair{"echo_line", r.echo_line}}) {
      if (line >= 0) continue;
      ctx.fail_at(ctx.given(path + "." + key) ? path + "." + key : path,
                  path + "." + key + ": the hcsr04 driver needs the line offset of the " +
                      (std::string(key) == "echo_line" ? "echo" : "trigger") +
                      " pin (0 to 1023); `gpioinfo` lists the lines");
    }
    if (r.trigger_line == r.echo_line) {
      ctx.fail_at(path + ".echo_line", path + ".echo_line: " + std::to_string(r.echo_line) +
                                           " is not allowed: it is also the trigger_line");
    }
  }
}

void check_base(const Context& ctx, const BaseConfig& base) {
  if (base.track_width_mm <= base.width_mm) return;
  if (ctx.given("base.track_width_mm")) {
    ctx.fail_at("base.track_width_mm",
                "base.track_width_mm: " + std::to_string(base.track_width_mm) +
                    " is not allowed: must be at most base.width_mm (" +
                    value_note(ctx, "base.width_mm", base.width_mm) +
                    "), the robot's overall width");
  }
  ctx.fail_at("base.width_mm", "base.width_mm: " + std::to_string(base.width_mm) +
                                   " is not allowed: must be at least base.track_width_mm (" +
                                   value_note(ctx, "base.track_width_mm", base.track_width_mm) +
                                   ")");
}

constexpr std::uint32_t kMaxGridCellsPerSide = 1024;

void check_grid(const Context& ctx, const GridSettings& grid) {
  if (grid.cells_per_side() < 4) {
    ctx.fail_at(ctx.given("grid.cell_mm") ? "grid.cell_mm" : "grid.size_mm",
                "grid: size_mm " + value_note(ctx, "grid.size_mm", grid.size_mm) + " / cell_mm " +
                    value_note(ctx, "grid.cell_mm", grid.cell_mm) +
                    " gives fewer than 4 cells per side, which is not allowed: at least 4; use "
                    "smaller cells");
  }
  if (grid.size_mm % grid.cell_mm != 0) {
    const std::uint32_t lower = grid.size_mm / grid.cell_mm * grid.cell_mm;
    const std::string key = ctx.given("grid.cell_mm") ? "grid.cell_mm" : "grid.size_mm";
    ctx.fail_at(key, "grid.cell_mm: " + value_note(ctx, "grid.cell_mm", grid.cell_mm) +
                         " does not divide grid.size_mm (" +
                         value_note(ctx, "grid.size_mm", grid.size_mm) +
                         "); the grid holds a whole number of cells: use a size_mm of " +
                         std::to_string(lower) + " or " + std::to_string(lower + grid.cell_mm) +
                         ", or a cell_mm that divides it");
  }
  if (grid.cells_per_side() > kMaxGridCellsPerSide) {
    const std::string key = ctx.given("grid.cell_mm") ? "grid.cell_mm" : "grid.size_mm";
    ctx.fail_at(key, "grid: " + std::to_string(grid.cells_per_side()) +
                         " cells per side (size_mm " + std::to_string(grid.size_mm) +
                         " / cell_mm " + std::to_string(grid.cell_mm) +
                         ") is not allowed: at most " + std::to_string(kMaxGridCellsPerSide) +
                         "; use larger cells or a smaller grid");
  }
}

// Adds to a YAML syntax error what a newcomer most likely got wrong.
std::string syntax_hint(std::string_view yaml, const YAML::Mark& mark) {
  if (!mark.is_null()) {
    std::size_t start = 0;
    for (int line = 0; line < mark.line && start != std::string_view::npos; ++line) {
      start = yaml.find('\n', start);
      if (start != std::string_view::npos) ++start;
    }
    if (start != std::string_view::npos) {
      const std::string_view text = yaml.substr(start, yaml.find('\n', start) - start);
      const std::size_t indent_end = text.find_first_not_of(" \t");
      if (text.substr(0, indent_end).find('\t') != std::string_view::npos) {
        return " (this line is indented with a tab; YAML allows only spaces)";
      }
    }
  }
  return " (check the indentation, and that a space follows each ':')";
}

}  // namespace

std::string_view to_string(BaseKind kind) noexcept {
  return kBaseKindNames[static_cast<std::size_t>(kind)];
}

RobotConfig load_robot_config_string(std::string_view yaml, std::string_view source_name) {
  Context ctx(source_name);
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(std::string(yaml));
  } catch (const YAML::ParserException& e) {
    ctx.fail(e.mark, "YAML syntax error: " + e.msg + syntax_hint(yaml, e.mark));
  } catch (const YAML::Exception& e) {
    ctx.fail(e.mark, "cannot read the YAML: " + e.msg);
  }
  if (documents.size() > 1) {
    ctx.fail(documents[1].Mark(), "holds " + std::to_string(documents.size()) +
                                      " YAML documents (separated by '---'); a robot file "
                                      "describes one robot");
  }
  if (documents.empty() || documents[0].IsNull()) {
    ctx.fail(YAML::Mark::null_mark(),
             "the robot file is empty; it needs at least robot.name, camera.driver, "
             "camera.width, camera.height and motors.driver (copy host/app/robots/demo.yaml "
             "to start)");
  }
  RobotConfig config;
  Loader top(ctx, documents[0], "", documents[0].Mark(), keys_of(visit_robot, config));
  visit_robot(top, config);
  check_base(ctx, config.base);
  load_calibration(ctx, source_name, config.camera);
  check_intrinsics(ctx, config.camera);
  check_rangers(ctx, config.rangers);
  check_device_keys(ctx, config);
  check_working_resolution(ctx, config);
  check_grid(ctx, config.grid);
  config.source = source_name;
  return config;
}

RobotConfig load_robot_config_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw ConfigError(path +
                      ": is a directory; give the path of a robot file (.yaml), e.g. "
                      "host/app/robots/demo.yaml");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw ConfigError(path + ": cannot open the robot file: " +
                      (err != 0 ? std::strerror(err) : "unknown error") +
                      " (check the path; example robot files are in host/app/robots/)");
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) {
    throw ConfigError(path + ": cannot read the robot file: " + std::strerror(errno));
  }
  return load_robot_config_string(text.str(), path);
}

std::string_view default_robot_yaml() noexcept {
  return generated::kDemoRobotYaml;
}

RobotConfig default_robot_config() {
  return load_robot_config_string(default_robot_yaml(), kBuiltInSource);
}

std::string describe_schema() {
  std::string out =
      "A robot file is one YAML mapping with the sections below. Keys not listed are errors.\n"
      "Lengths in millimetres (_mm), angles in degrees (_deg), speeds in mm/s (_mm_s).\n"
      "Robot frame: x forward, y left, z up, origin at the base centre on the floor; yaw is\n"
      "positive to the left.\n";
  RobotConfig defaults;
  Describer describer(out, "");
  visit_robot(describer, defaults);
  return out;
}

std::string summary(const RobotConfig& c) {
  std::string text =
      c.name + " (" + c.source + "): " + std::string(to_string(c.base.kind)) + " base; camera " +
      c.camera.driver + " " + resolution(c.camera.width, c.camera.height) + " @ " +
      std::to_string(c.camera.fps) + " fps -> " +
      resolution(c.pipeline.working_width, c.pipeline.working_height) +
      (c.camera.intrinsics ? ", calibrated" : ", uncalibrated") + "; rangers " + c.rangers.driver;
  if (!c.rangers.sensors.empty()) text += " x" + std::to_string(c.rangers.sensors.size());
  text += "; imu " + c.imu.driver + "; motors " + c.motors.driver + ", max " +
          std::to_string(c.motors.limits.max_speed_mm_s) + " mm/s";
  return text;
}

}  // namespace ge::app
