#include "server/json/json_document.hpp"

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "server/json/value_excerpt.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

// A SAX handler that builds the document as nlohmann's own DOM parser does (no recursion: the
// open arrays and objects are a stack), and stops the parse at the first limit crossed.
class DocumentBuilder {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  explicit DocumentBuilder(std::string_view subject) : subject_(subject) {}

  bool null() { return add(nullptr); }
  bool boolean(bool v) { return add(v); }
  bool number_integer(number_integer_t v) { return add(v); }
  bool number_unsigned(number_unsigned_t v) { return add(v); }
  bool number_float(number_float_t v, const string_t& /*text*/) { return add(v); }
  bool string(string_t& v) { return add(std::move(v)); }
  bool binary(binary_t& v) { return add(json::binary(std::move(v))); }

  bool start_object(std::size_t /*size*/) { return open(json::value_t::object); }
  bool start_array(std::size_t /*size*/) { return open(json::value_t::array); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }

  bool key(string_t& k) {
    const json& object = *open_.back();
    if (object.contains(k)) {
      const std::string at = path();
      const std::string shown = excerpt(k);
      error_ =
          engine::Error{engine::ErrorCode::malformed_json,
                        std::string(subject_) + " has a duplicate key \"" + shown + "\"" +
                            (at.empty() ? "" : " in " + at) + ": an object names each key once",
                        at.empty() ? shown : at + "." + shown};
      return false;
    }
    key_ = std::move(k);
    return true;
  }

  bool parse_error(std::size_t /*position*/, const std::string& last_token,
                   const json::exception& e) {
    // "[json.exception.parse_error.101] parse error at line 1, column 3: ..." without the tag,
    // and the token read last (which can be a whole unterminated string) cut short.
    std::string why = e.what();
    if (const auto tag_end = why.find("] "); why.starts_with("[json.") && tag_end != why.npos)
      why.erase(0, tag_end + 2);
    if (const std::string shown = excerpt(last_token); shown.size() < last_token.size()) {
      for (auto at = why.find(last_token); at != why.npos; at = why.find(last_token, at))
        why.replace(at, last_token.size(), shown);
    }
    error_ = engine::Error{engine::ErrorCode::malformed_json,
                           std::string(subject_) + " is not valid JSON: " + why, ""};
    return false;
  }

  engine::Result<json> result(bool parsed) && {
    if (error_) return *error_;
    if (!parsed)
      return engine::Error{engine::ErrorCode::malformed_json,
                           std::string(subject_) + " is not valid JSON", ""};
    return std::move(root_);
  }

 private:
  // Puts a value where the parse is: the root, the next entry of an array, or the field of
  // the key just read. Returns where it is, to keep a container open.
  json* put(json value) {
    if (open_.empty()) {
      root_ = std::move(value);
      return &root_;
    }
    json& parent = *open_.back();
    if (parent.is_array()) {
      parent.push_back(std::move(value));
      return &parent.back();
    }
    return &parent.emplace(std::move(key_), std::move(value)).first.value();
  }

  bool add(json value) {
    put(std::move(value));
    return true;
  }

  bool open(json::value_t type) {
    if (open_.size() >= kMaxJsonDepth) {
      error_ = engine::Error{engine::ErrorCode::malformed_json,
                             std::string(subject_) + " is nested deeper than the limit of " +
                                 std::to_string(kMaxJsonDepth) + " levels of arrays and objects",
                             ""};
      return false;
    }
    // A container's place stays put while it is open: its parent grows only after it closes.
    open_.push_back(put(json(type)));
    return true;
  }

  bool close() {
    open_.pop_back();
    return true;
  }

  // The path of the innermost open object, as errors name fields: "plan.exercises[0]".
  std::string path() const {
    std::string out;
    for (std::size_t i = 1; i < open_.size(); ++i) {
      const json& parent = *open_[i - 1];
      if (parent.is_array()) {
        out += "[" + std::to_string(parent.size() - 1) + "]";
        continue;
      }
      for (auto it = parent.begin(); it != parent.end(); ++it) {
        if (&*it != open_[i]) continue;
        out += (out.empty() ? "" : ".") + excerpt(it.key());
        break;
      }
    }
    return out;
  }

  std::string_view subject_;
  json root_;
  std::vector<json*> open_;
  string_t key_;
  std::optional<engine::Error> error_;
};

}  // namespace

engine::Result<json> parse_json_document(std::string_view text) {
  return parse_json_document(text, "the document");
}

engine::Result<json> parse_json_document(std::string_view text, std::string_view subject) {
  DocumentBuilder builder(subject);
  const bool parsed = json::sax_parse(text.begin(), text.end(), &builder);
  return std::move(builder).result(parsed);
}

}  // namespace bead::server
